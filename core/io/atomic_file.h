#pragma once

#include <sstream>
#include <string>

namespace wavefit::io {

/// Writes a file all at once or not at all: the text goes to a temporary file beside `path`
/// (same directory, so the rename cannot cross file systems), which is renamed over `path` only
/// when everything was written and flushed. A failed write leaves no half-written output.
///
///   AtomicFile file("out/trajectory.csv");
///   file.stream() << "time,base_rx\n";
///   if (!file.Commit(&error)) return Fail(...);
class AtomicFile {
 public:
  explicit AtomicFile(std::string path) : path_(std::move(path)) {}
  std::ostringstream& stream() { return buffer_; }
  /// Writes the buffered text and renames it into place. @returns false with `error` naming
  /// the path when the directory is missing or not writable, or the disk is full.
  bool Commit(std::string* error);

 private:
  std::string path_;
  std::ostringstream buffer_;
};

/// Writes `contents` to `path` atomically (see AtomicFile).
bool WriteFileAtomically(const std::string& path, const std::string& contents, std::string* error);

/// Creates directory `path` (and missing parents) if needed. @returns false with `error` naming it.
bool MakeDirectories(const std::string& path, std::string* error);

}  // namespace wavefit::io
