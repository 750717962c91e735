#include "core/io/read_file.h"

#include <fstream>
#include <sstream>

namespace wavefit::io {

bool ReadTextFile(const std::string& path, std::string* text, std::string* error, const std::string& what) {
  std::ifstream in(path, std::ios::binary);
  if (!in) {
    *error = path + ": cannot open " + what;
    return false;
  }
  std::ostringstream buffer;
  buffer << in.rdbuf();
  if (in.bad()) {
    *error = path + ": cannot read " + what;
    return false;
  }
  *text = buffer.str();
  return true;
}

bool ReadFileBytes(const std::string& path, std::string* bytes, std::string* error, size_t max_bytes) {
  std::ifstream in(path, std::ios::binary);
  if (!in) {
    *error = path + ": cannot open file";
    return false;
  }
  in.seekg(0, std::ios::end);
  const std::streamoff size = in.tellg();
  if (size < 0) {
    *error = path + ": cannot read file";
    return false;
  }
  if (static_cast<unsigned long long>(size) > max_bytes) {
    *error = path + ": file too large (" + std::to_string(size) + " bytes)";
    return false;
  }
  in.seekg(0, std::ios::beg);
  bytes->resize(static_cast<size_t>(size));
  if (size > 0 && !in.read(&(*bytes)[0], size)) {
    *error = path + ": cannot read file";
    return false;
  }
  return true;
}

}  // namespace wavefit::io
