#pragma once

// Reading a whole file into memory, for every reader of the project (URDF, collision shapes,
// contact schedules, marker data, manifests, fit folders). core/io is the ground floor: kinematics
// and residuals read their files with it too.

#include <cstddef>
#include <string>

namespace wavefit::io {

/// Reads the whole file `path` into `*text` (bytes as stored: no newline translation). Reads
/// what a stream gives, so pipes and other unseekable files work. `what` names the file in
/// errors: "PATH: cannot open WHAT" (absent, unreadable) or "PATH: cannot read WHAT" (an I/O
/// error while reading).
bool ReadTextFile(const std::string& path,
                  std::string* text,
                  std::string* error,
                  const std::string& what = "file");

/// Reads a whole regular file into `bytes` in one read of its size, refusing files above
/// `max_bytes` (binary formats whose size bounds what their headers may claim, such as C3D).
/// @returns false with `error` "PATH: cannot open file", "PATH: cannot read file" or
/// "PATH: file too large (N bytes)".
bool ReadFileBytes(const std::string& path,
                   std::string* bytes,
                   std::string* error,
                   size_t max_bytes = size_t{1} << 32);

}  // namespace wavefit::io
