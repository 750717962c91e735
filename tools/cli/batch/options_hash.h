#pragma once

#include <string>
#include <vector>

namespace wavefit::tools {

/// A hash of what a command's result depends on: every flag the command owns (its own and its
/// shared flags, see tools/cli/command.h) with its current value, except `excluded` (output paths),
/// where a flag naming an existing regular file contributes the file's contents instead of its
/// path, so a library moved elsewhere keeps its hashes and an edited file changes them.
/// Defaults count like explicit values, so a changed default changes the hash too. 16 hex digits
/// (FNV-1a, 64 bits: detects changes, not tampering).
/// @pre the command `command_name` is registered and flags are parsed.
std::string CommandOptionsHash(const std::string& command_name, const std::vector<std::string>& excluded);

/// FNV-1a 64-bit hash of `data`, continuing from `hash`.
unsigned long long Fnv1a64(const std::string& data, unsigned long long hash = 0xcbf29ce484222325ULL);

}  // namespace wavefit::tools
