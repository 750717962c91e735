#include "tools/cli/batch/options_hash.h"

#include <gflags/gflags.h>
#include <glog/logging.h>
#include <sys/stat.h>

#include <algorithm>
#include <cstdio>
#include <fstream>

#include "tools/cli/command.h"

namespace wavefit::tools {
namespace {

// The contents of a regular file, hashed in pieces; false when `path` is not one.
bool HashFile(const std::string& path, unsigned long long* hash) {
  struct stat st;
  if (path.empty() || ::stat(path.c_str(), &st) != 0 || !S_ISREG(st.st_mode)) return false;
  std::ifstream file(path, std::ios::binary);
  if (!file) return false;
  unsigned long long h = 0xcbf29ce484222325ULL;
  std::string buffer(1 << 20, '\0');
  while (file) {
    file.read(buffer.data(), static_cast<std::streamsize>(buffer.size()));
    h = Fnv1a64(buffer.substr(0, static_cast<size_t>(file.gcount())), h);
  }
  *hash = h;
  return true;
}

}  // namespace

unsigned long long Fnv1a64(const std::string& data, unsigned long long hash) {
  for (unsigned char c : data) {
    hash ^= c;
    hash *= 0x100000001b3ULL;
  }
  return hash;
}

std::string CommandOptionsHash(const std::string& command_name, const std::vector<std::string>& excluded) {
  const Command* command = nullptr;
  for (const Command& registered : RegisteredCommands()) {
    if (registered.name == command_name) command = &registered;
  }
  CHECK(command != nullptr) << "no command '" << command_name << "'";
  std::vector<gflags::CommandLineFlagInfo> flags;
  gflags::GetAllFlags(&flags);
  std::sort(flags.begin(), flags.end(), [](const auto& a, const auto& b) { return a.name < b.name; });
  unsigned long long hash = Fnv1a64(command_name + "\n");
  for (const auto& flag : flags) {
    const bool owned = flag.filename == command->file ||
                       std::find(command->shared_flags.begin(), command->shared_flags.end(), flag.name) !=
                           command->shared_flags.end();
    if (!owned || std::find(excluded.begin(), excluded.end(), flag.name) != excluded.end()) continue;
    unsigned long long contents = 0;
    char line[64];
    if (flag.type == "string" && HashFile(flag.current_value, &contents)) {
      std::snprintf(line, sizeof(line), "file:%016llx", contents);
      hash = Fnv1a64(flag.name + "=" + line + "\n", hash);
    } else {
      hash = Fnv1a64(flag.name + "=" + flag.current_value + "\n", hash);
    }
  }
  char text[17];
  std::snprintf(text, sizeof(text), "%016llx", hash);
  return text;
}

}  // namespace wavefit::tools
