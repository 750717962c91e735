#pragma once

// NumPy's .npz and .npy files read back: a zip (stored, or deflate-compressed as
// numpy.savez_compressed writes it; Zip64 extra fields as numpy.savez writes them) of NAME.npy
// members, each .npy of format version 1, 2 or 3 with a numeric, bool, byte-string or unicode
// dtype. Every member's CRC-32 is checked, so a truncated or corrupted file is an error, never
// garbage. The arrays come back as NpyArray (core/io/npz_writer.h): raw bytes in the file's
// byte order and C order, with the typed accessors below to convert them.

#include <string>
#include <vector>

#include "core/io/npz_writer.h"

namespace wavefit::io {

/// Parses one .npy file. `source` names it in errors ("motion.npz: joint_pos.npy"); the array's
/// name is left empty. Fortran-ordered data is reordered to C order. @returns false with a
/// one-line `error` starting with `source`.
bool ParseNpy(const std::string& bytes,
              const std::string& source,
              NpyArray* array,
              std::string* error);

/// Parses a whole .npz file held in memory; each array is named by its member without ".npy".
/// Members not ending in ".npy" are skipped. @returns false with a one-line `error` starting with
/// `source` when the zip or a member is malformed, truncated, fails its CRC, uses a compression
/// method other than stored or deflate, or two members share a name.
bool ParseNpz(const std::string& bytes,
              const std::string& source,
              std::vector<NpyArray>* arrays,
              std::string* error);

/// Reads and parses the .npz file at `path`. @returns false with a one-line error naming `path`.
bool ReadNpz(const std::string& path, std::vector<NpyArray>* arrays, std::string* error);

/// The array named `name`, or nullptr.
const NpyArray* FindNpyArray(const std::vector<NpyArray>& arrays, const std::string& name);

/// Number of elements (product of the shape; 1 for a 0-d array).
std::int64_t NpyNumElements(const NpyArray& array);

/// The elements of a numeric or bool array as doubles, in C order. @returns false with `error`
/// ("joint_pos: dtype '<U4' is not numeric") for another dtype.
bool NpyToDoubles(const NpyArray& array, std::vector<double>* values, std::string* error);

/// The elements of a unicode ("<U", UTF-32) or byte-string ("|S") array as UTF-8 strings,
/// trailing NULs removed. @returns false with `error` for another dtype or an invalid code point.
bool NpyToStrings(const NpyArray& array, std::vector<std::string>* values, std::string* error);

}  // namespace wavefit::io
