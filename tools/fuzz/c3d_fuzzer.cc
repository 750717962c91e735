// libFuzzer target: ParseC3d on arbitrary bytes must never crash, read out of bounds or return
// inconsistent data. Seeded with the shared C3D files (see .ci/run).

#include <cmath>
#include <cstddef>
#include <cstdint>
#include <string>
#include <vector>

#include "core/io/c3d_reader.h"
#include "core/io/marker_data.h"

extern "C" int LLVMFuzzerTestOneInput(const uint8_t* bytes, size_t size) {
  const std::string input(reinterpret_cast<const char*>(bytes), size);
  wavefit::io::MarkerData data;
  std::string error;
  std::vector<std::string> warnings;
  wavefit::io::C3dInfo info;
  if (!wavefit::io::ParseC3d(input, "fuzz.c3d", &data, &error, &warnings, &info)) {
    if (error.empty() || error.find('\n') != std::string::npos) __builtin_trap();
    return 0;
  }
  const size_t n = static_cast<size_t>(data.num_frames()) * data.num_markers();
  if (data.positions.size() != n || data.visible.size() != n) __builtin_trap();
  if (!(data.rate > 0) || !std::isfinite(data.rate)) __builtin_trap();
  for (size_t i = 0; i < n; ++i) {
    if (data.visible[i] && !data.positions[i].allFinite()) __builtin_trap();
  }
  for (int k = 0; k < data.num_markers(); ++k) wavefit::io::ComputeGapStats(data, k);
  if (data.num_frames() > 2) {
    wavefit::io::SelectTimeWindow(data.time(1), data.time(data.num_frames() - 2), &data, &error);
  }
  return 0;
}
