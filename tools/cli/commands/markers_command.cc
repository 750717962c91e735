// wavefit markers: summarises a C3D or TRC capture and converts it to TRC.

#include <gflags/gflags.h>

#include <cstdio>
#include <map>
#include <string>
#include <vector>

#include "core/io/c3d_reader.h"
#include "core/io/marker_data.h"
#include "core/io/marker_matching.h"
#include "core/io/marker_quality.h"
#include "core/io/trc.h"
#include "tools/cli/command.h"
#include "tools/cli/flags.h"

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
  // The model-free part of the data-quality report: dropouts and jumps need no model.
  const io::MarkerQualityOptions quality_options;
  const io::MarkerQuality quality = io::AnalyseMarkerQuality(data, quality_options);
  std::vector<int> dropouts(m, 0), jumps(m, 0);
  for (const io::MarkerSpan& span : quality.dropouts) ++dropouts[span.marker];
  for (const io::MarkerJump& jump : quality.jumps) ++jumps[jump.marker];
  std::printf("%-24s %10s %12s %6s %9s %6s\n", "marker", "missing", "longest_gap", "gaps", "dropouts", "jumps");
  long long missing_total = 0;
  std::vector<std::string> never_seen;
  for (int k = 0; k < m; ++k) {
    const io::MarkerGapStats stats = io::ComputeGapStats(data, k);
    missing_total += stats.missing_frames;
    if (stats.missing_frames == frames) never_seen.push_back(data.names[k]);
    std::printf("%-24s %9.1f%% %7d (%5.3f s) %4d %9d %6d\n", data.names[k].c_str(),
                100.0 * stats.missing_frames / frames, stats.longest_gap, stats.longest_gap / data.rate,
                stats.num_gaps, dropouts[k], jumps[k]);
  }
  std::printf("dropouts (missing for %.2f s or more): %zu", quality_options.min_dropout_s, quality.dropouts.size());
  if (!never_seen.empty()) {
    std::string list;
    for (const std::string& name : never_seen) list += (list.empty() ? "" : ", ") + name;
    std::printf(", %zu over the whole clip (never seen): %s", never_seen.size(), list.c_str());
  }
  std::printf("\njumps (a sample more than %.0f mm and %g times the marker's typical distance from its neighbours' "
              "midpoint): %zu\n",
              quality_options.min_jump_m * 1e3, quality_options.jump_scale_factor, quality.jumps.size());
  constexpr size_t kListed = 20;
  for (size_t i = 0; i < quality.jumps.size() && i < kListed; ++i) {
    const io::MarkerJump& jump = quality.jumps[i];
    std::printf("  %-24s frame %6d (%.3f s) %6.1f mm\n", data.names[jump.marker].c_str(), jump.frame,
                data.time(jump.frame), jump.size_m * 1e3);
  }
  if (quality.jumps.size() > kListed) std::printf("  ... %zu more\n", quality.jumps.size() - kListed);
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
                                 "Summarise a C3D or TRC capture (per-marker gaps, dropouts, jumps) and convert it to TRC.",
                                 "--markers=IN.c3d|IN.trc [--out=OUT.trc] [--start=S --end=S] [--marker_map=CSV]",
                                 __FILE__,
                                 {"markers", "out", "marker_map", "start", "end"},
                                 &RunMarkers});

}  // namespace wavefit::tools
