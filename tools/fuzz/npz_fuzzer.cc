// libFuzzer target: ParseNpz on arbitrary bytes (the motion files `wavefit replay` reads) must
// never crash and, on bad input, give a one-line error; what it accepts must convert to numbers
// or strings without a crash. Seeded with small stored and deflated .npz files.

#include <cstddef>
#include <cstdint>
#include <string>
#include <vector>

#include "core/io/npz_reader.h"

extern "C" int LLVMFuzzerTestOneInput(const uint8_t* bytes, size_t size) {
  const std::string input(reinterpret_cast<const char*>(bytes), size);
  std::vector<wavefit::io::NpyArray> arrays;
  std::string error;
  if (!wavefit::io::ParseNpz(input, "fuzz.npz", &arrays, &error)) {
    if (error.empty() || error.find('\n') != std::string::npos) __builtin_trap();
    return 0;
  }
  for (const wavefit::io::NpyArray& array : arrays) {
    if (wavefit::io::NpyNumElements(array) < 0) __builtin_trap();
    std::vector<double> values;
    std::vector<std::string> strings;
    error.clear();
    if (!wavefit::io::NpyToDoubles(array, &values, &error) && error.find('\n') != std::string::npos) __builtin_trap();
    error.clear();
    if (!wavefit::io::NpyToStrings(array, &strings, &error) && error.find('\n') != std::string::npos) __builtin_trap();
  }
  return 0;
}
