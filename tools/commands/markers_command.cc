// wavefit markers: summarises a C3D or TRC capture and converts it to TRC.

#include <gflags/gflags.h>

#include <cstdio>
#include <map>
#include <string>
#include <vector>

#include "core/io/c3d_reader.h"
#include "core/io/marker_data.h"
#include "core/io/marker_matching.h"
#include "core/io/trc.h"
#include "tools/command.h"
#include "tools/flags.h"

namespace wavefit::tools {
namespace {

bool EndsWithC3d(const std::string& path) {
  if (path.size() < 4) return false;
  std::string ext = path.substr(path.size() - 4);
  for (char& c : ext) c = static_cast<char>(std::tolower(static_cast<unsigned char>(c)));
  return ext == ".c3d";
}

int RunMarkers(const std::vector<std::string>& args) {
  const std::string kName = "markers";
  if (!args.empty()) return Fail(kName, "unexpected argument '" + args[0] + "'");
  if (FLAGS_markers.empty()) return Fail(kName, "--markers=FILE.c3d|FILE.trc is required");
  io::MarkerData data;
  std::string error;
  std::vector<std::string> warnings;
  const bool ok = EndsWithC3d(FLAGS_markers) ? io::ReadC3d(FLAGS_markers, &data, &error, &warnings)
                                             : io::ReadMarkers(FLAGS_markers, &data, &error);
  if (!ok) return Fail(kName, error);
  for (const std::string& warning : warnings) std::fprintf(stderr, "wavefit markers: warning: %s\n", warning.c_str());
  if (FLAGS_start != 0.0 || FLAGS_end >= 0.0) {
    if (!io::SelectTimeWindow(FLAGS_start, FLAGS_end, &data, &error)) return Fail(kName, error);
  }
  if (!FLAGS_marker_map.empty()) {
    std::map<std::string, std::string> file_to_model;
    if (!io::ReadMarkerMap(FLAGS_marker_map, &file_to_model, &error)) return Fail(kName, error);
    std::map<std::string, int> seen;
    for (std::string& name : data.names) {
      auto it = file_to_model.find(name);
      if (it == file_to_model.end()) it = file_to_model.find(io::StripSubjectPrefix(name));
      if (it != file_to_model.end()) name = it->second;
    }
    for (size_t i = 0; i < data.names.size(); ++i) {
      if (!seen.emplace(data.names[i], static_cast<int>(i)).second) {
        return Fail(kName, FLAGS_marker_map + ": renaming gives two markers the name '" + data.names[i] + "'");
      }
    }
  }
  const int frames = data.num_frames();
  const int m = data.num_markers();
  std::printf("file: %s\n", data.source.c_str());
  std::printf("markers: %d\nframes: %d\nrate: %g Hz\nunits: %s (positions in m)\n", m, frames, data.rate,
              data.source_units.c_str());
  std::printf("time: %.6f to %.6f s\n", data.time(0), data.time(frames - 1));
  std::printf("%-24s %10s %12s %6s\n", "marker", "missing", "longest_gap", "gaps");
  long long missing_total = 0;
  for (int k = 0; k < m; ++k) {
    const io::MarkerGapStats stats = io::ComputeGapStats(data, k);
    missing_total += stats.missing_frames;
    std::printf("%-24s %9.1f%% %7d (%5.3f s) %4d\n", data.names[k].c_str(),
                100.0 * stats.missing_frames / frames, stats.longest_gap, stats.longest_gap / data.rate,
                stats.num_gaps);
  }
  std::printf("missing overall: %.1f%%\n", 100.0 * missing_total / (static_cast<double>(frames) * m));
  if (!FLAGS_out.empty()) {
    if (!io::WriteTrc(FLAGS_out, data, &error)) return Fail(kName, error);
    std::printf("wrote %s\n", FLAGS_out.c_str());
  }
  return 0;
}

}  // namespace

WAVEFIT_REGISTER_COMMAND(markers,
                         Command{"markers",
                                 "Summarise a C3D or TRC capture (per-marker gaps) and convert it to TRC.",
                                 "--markers=IN.c3d|IN.trc [--out=OUT.trc] [--start=S --end=S] [--marker_map=CSV]",
                                 __FILE__,
                                 {"markers", "out", "marker_map", "start", "end"},
                                 &RunMarkers});

}  // namespace wavefit::tools
