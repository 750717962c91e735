// libFuzzer target: the marker-map CSV reader (ReadCsv underneath) and MatchMarkers. Whatever
// map is accepted must rename every one of its file labels onto its model marker.

#include <unistd.h>

#include <cstddef>
#include <cstdint>
#include <cstdio>
#include <map>
#include <string>
#include <vector>

#include "core/io/marker_data.h"
#include "core/io/marker_matching.h"

extern "C" int LLVMFuzzerTestOneInput(const uint8_t* bytes, size_t size) {
  // ReadMarkerMap takes a path: write the input to a per-process scratch file.
  static const std::string path = "/tmp/wavefit_marker_map_fuzz_" + std::to_string(::getpid()) + ".csv";
  FILE* file = std::fopen(path.c_str(), "wb");
  if (file == nullptr) return 0;
  std::fwrite(bytes, 1, size, file);
  std::fclose(file);
  std::map<std::string, std::string> map;
  std::string error;
  const bool ok = wavefit::io::ReadMarkerMap(path, &map, &error);
  std::remove(path.c_str());
  if (!ok) {
    if (error.empty() || error.find('\n') != std::string::npos) __builtin_trap();
    return 0;
  }
  if (map.empty()) return 0;
  wavefit::io::MarkerData data;
  data.source = "fuzz";
  data.rate = 1;
  std::vector<std::string> model;
  for (const auto& [label, marker] : map) {
    data.names.push_back(label);
    model.push_back(marker);
  }
  data.Resize(1);
  wavefit::io::MarkerMatch match;
  if (!wavefit::io::MatchMarkers(data, model, map, &match, &error)) __builtin_trap();
  if (match.num_matched() != static_cast<int>(map.size())) __builtin_trap();
  return 0;
}
