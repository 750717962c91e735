#include "core/pipeline/field_names.h"

#include <cctype>

namespace wavefit::core {

std::string RenameFields(const std::string& message, const std::function<std::string(const std::string&)>& rename) {
  auto in_name = [&](size_t k) {
    const unsigned char c = message[k];
    return std::isalnum(c) || c == '_' || c == '.';
  };
  std::string out;
  for (size_t i = 0; i < message.size();) {
    if (!in_name(i)) {
      out += message[i++];
      continue;
    }
    size_t end = i;
    while (end < message.size() && in_name(end)) ++end;
    out += rename(message.substr(i, end - i));
    i = end;
  }
  return out;
}

}  // namespace wavefit::core
