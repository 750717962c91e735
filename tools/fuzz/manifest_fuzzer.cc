// libFuzzer target: ParseManifest (the `wavefit batch` manifest CSV) on arbitrary text. A
// rejected text gets a one-line error and no rows; an accepted one has rows in order, each with a
// marker file and a unique, well-formed clip id.

#include <cstddef>
#include <cstdint>
#include <set>
#include <string>

#include "tools/cli/batch/manifest.h"

extern "C" int LLVMFuzzerTestOneInput(const uint8_t* bytes, size_t size) {
  const std::string input(reinterpret_cast<const char*>(bytes), size);
  wavefit::tools::batch::Manifest manifest;
  std::string error;
  if (!wavefit::tools::batch::ParseManifest(input, "fuzz.csv", "/base", &manifest, &error)) {
    if (error.empty() || error.find('\n') != std::string::npos) __builtin_trap();
    return 0;
  }
  if (manifest.rows.empty()) __builtin_trap();
  std::set<std::string> clips;
  for (size_t i = 0; i < manifest.rows.size(); ++i) {
    const auto& row = manifest.rows[i];
    if (row.index != static_cast<int>(i) || row.markers.empty() || row.clip.empty() || row.clip[0] == '.') {
      __builtin_trap();
    }
    if (!clips.insert(row.clip).second) __builtin_trap();
    for (char c : row.clip) {
      const bool allowed = (c >= 'a' && c <= 'z') || (c >= 'A' && c <= 'Z') || (c >= '0' && c <= '9') ||
                           c == '.' || c == '_' || c == '-';
      if (!allowed) __builtin_trap();
    }
    for (const std::string& flag : row.flags) {
      if (flag.rfind("--", 0) != 0) __builtin_trap();
    }
  }
  return 0;
}
