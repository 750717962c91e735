// libFuzzer target: ParseTrc on arbitrary text must never crash; whatever it accepts must survive
// FormatTrc -> ParseTrc with the same shape and gaps. Seeded with the shared TRC files.

#include <cmath>
#include <cstddef>
#include <cstdint>
#include <string>

#include "core/io/marker_data.h"
#include "core/io/trc.h"

extern "C" int LLVMFuzzerTestOneInput(const uint8_t* bytes, size_t size) {
  const std::string input(reinterpret_cast<const char*>(bytes), size);
  wavefit::io::MarkerData data;
  std::string error;
  if (!wavefit::io::ParseTrc(input, "fuzz.trc", &data, &error)) {
    if (error.empty() || error.find('\n') != std::string::npos) __builtin_trap();
    return 0;
  }
  const size_t n = static_cast<size_t>(data.num_frames()) * data.num_markers();
  if (data.positions.size() != n || data.visible.size() != n) __builtin_trap();
  bool moderate = true;  // values whose mm rendering stays finite
  for (size_t i = 0; i < n; ++i) {
    if (data.visible[i] && !data.positions[i].allFinite()) __builtin_trap();
    if (data.visible[i] && data.positions[i].cwiseAbs().maxCoeff() > 1e12) moderate = false;
  }
  if (!moderate) return 0;
  wavefit::io::MarkerData back;
  if (!wavefit::io::ParseTrc(wavefit::io::FormatTrc(data, "again.trc"), "again.trc", &back, &error)) __builtin_trap();
  if (back.num_markers() != data.num_markers() || back.num_frames() != data.num_frames()) __builtin_trap();
  if (back.visible != data.visible) __builtin_trap();
  return 0;
}
