#pragma once

// printf-style formatting into a std::string, for one-line messages with fixed-precision numbers
// (what the terminal and the one-line errors show).

#include <cstdio>
#include <string>

namespace wavefit::io {

template <typename... Args>
std::string PrintfText(const char* format, Args... args) {
  const int size = std::snprintf(nullptr, 0, format, args...);
  if (size <= 0) return std::string();
  std::string text(static_cast<size_t>(size), '\0');
  std::snprintf(text.data(), text.size() + 1, format, args...);
  return text;
}

}  // namespace wavefit::io
