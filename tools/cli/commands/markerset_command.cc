// wavefit markerset: a marker set ready for `fit` from a moving trial, when only each marker's
// link is known (core/setup/marker_placement.h).

#include <gflags/gflags.h>

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <map>

#include "core/io/atomic_file.h"
#include "core/io/marker_data.h"
#include "core/io/marker_matching.h"
#include "core/setup/link_guess.h"
#include "core/setup/marker_placement.h"
#include "core/setup/osim_markers.h"
#include "tools/cli/command.h"
#include "tools/cli/flags.h"

DEFINE_string(links, "", "Marker set CSV whose rows may leave x,y,z empty (marker,link,,,), or a marker,link map: the offsets to estimate.");
DEFINE_bool(guess_links, false, "markerset: without --links, guess each marker's link from its name (Plug-in Gait/CMU, OpenSim/Hamner), rigid clusters and the nearest body; prints the assignment and writes it next to --out (_links.csv).");
DEFINE_string(from_osim, "", "markerset: convert the <MarkerSet> of an OpenSim model (.osim, 3.x or 4.x) or MarkerSet.xml onto --model instead of estimating offsets (needs --body_map).");
DEFINE_string(body_map, "", "markerset --from_osim: CSV osim_body,link mapping OpenSim bodies to the model's links (e.g. configs/marker_maps/opensim_to_performer.csv).");
DEFINE_string(osim_joints, "", "markerset --from_osim: the .osim whose bodies and joints a bare MarkerSet.xml refers to.");
DEFINE_string(report, "", "markerset: report JSON (default: --out with .csv replaced by _report.json).");
DEFINE_int32(placement_frames, 150, "markerset: frames of the trial used (evenly spread).");
DEFINE_int32(placement_alternations, 1, "markerset: passes of per-frame IK and offset re-estimate before the joint solve.");
DEFINE_int32(placement_rounds, 6, "markerset: joint solves of poses and offsets, each from a fresh per-frame IK (stops early when the RMS settles).");
DEFINE_double(placement_pose_stiffness, 3e-3, "markerset: without --neutral, weak prior of the joint angles towards a standing pose in the joint solve, m/rad (decides the offsets the motion cannot, towards the trial's mean pose).");
DEFINE_string(neutral, "", "markerset: a standing static trial of the subject in the model's neutral pose (.c3d/.trc), solved with the moving trial: it decides the offsets the motion cannot (head band about the neck, wrist bar about the forearm), as OpenSim's Scale tool; --placement_pose_stiffness is then not used.");
DEFINE_double(estimated_stiffness, 0.01, "markerset: stiffness of the weak prior on the estimated offsets in the joint solve (see --offset_stiffness).");

namespace wavefit::tools {
namespace {

std::string Stem(const std::string& out) {
  return out.size() > 4 && out.compare(out.size() - 4, 4, ".csv") == 0 ? out.substr(0, out.size() - 4) : out;
}

// Guesses the links of the markers of `markers` on the model of the flags, prints the assignment
// and writes it as a marker,link map to `path`. @returns false with a one-line error.
bool GuessLinksToFile(const std::string& markers, const std::string& path, std::string* error) {
  kinematics::Model model;
  if (!LoadModelFromFlags("markerset", /*require_markerset=*/false, &model, error)) return false;
  io::MarkerData data;
  if (!io::ReadMarkers(markers, &data, error)) return false;
  const std::vector<core::LinkGuess> guesses = core::GuessLinks(model, data);
  std::string text = "# Links guessed by wavefit markerset --guess_links from " + markers + "; check them.\nmarker,link\n";
  std::string unplaced;
  int placed = 0;
  for (const core::LinkGuess& guess : guesses) {
    const std::string name = io::StripSubjectPrefix(guess.marker);
    std::fprintf(stderr, "%-20s %-16s %s%s\n", name.c_str(), guess.link.empty() ? "?" : guess.link.c_str(),
                 guess.rule.empty() ? "no rule applies" : guess.rule.c_str(),
                 guess.segment.empty() ? "" : (" (" + guess.segment + ")").c_str());
    if (guess.link.empty()) {
      unplaced += (unplaced.empty() ? "" : ", ") + name;
      continue;
    }
    text += name + "," + guess.link + "\n";
    ++placed;
  }
  if (placed == 0) {
    *error = markers + ": no marker's link could be guessed";
    return false;
  }
  if (!unplaced.empty()) std::fprintf(stderr, "wavefit markerset: warning: no link guessed for %s (left out)\n", unplaced.c_str());
  std::printf("markerset: links of %d of %zu markers guessed -> %s\n", placed, guesses.size(), path.c_str());
  return io::WriteFileAtomically(path, text, error);
}

// --from_osim: the OpenSim marker set converted onto the model, written as a marker set.
int FromOsim(const std::string& name) {
  if (FLAGS_body_map.empty()) return Fail(name, "--from_osim needs --body_map=CSV (osim_body,link)");
  if (FLAGS_out.empty()) return Fail(name, "--out=FILE.csv is required");
  std::string error;
  kinematics::Model model;
  if (!LoadModelFromFlags(name, /*require_markerset=*/false, &model, &error)) return Fail(name, error);
  std::map<std::string, std::string> body_map;
  if (!core::ReadOsimBodyMap(FLAGS_body_map, &body_map, &error)) return Fail(name, error);
  std::vector<core::OsimMarkerRow> rows;
  if (!core::ConvertOsimMarkers(FLAGS_from_osim, FLAGS_osim_joints, body_map, model, &rows, &error)) {
    return Fail(name, error);
  }
  std::string text = "# Converted by wavefit markerset --from_osim from " + FLAGS_from_osim + " onto " + FLAGS_model +
                     " (bodies by " + FLAGS_body_map + "). Metres, body frames of the links; calibrate per subject.\n"
                     "marker,link,x,y,z\n";
  for (const core::OsimMarkerRow& row : rows) {
    const double scale = model.body_scales()[model.FindBody(row.link)];
    char line[256];
    std::snprintf(line, sizeof(line), "%s,%s,%.6f,%.6f,%.6f\n", row.marker.c_str(), row.link.c_str(),
                  row.p_BM.x() / scale, row.p_BM.y() / scale, row.p_BM.z() / scale);
    text += line;
  }
  if (!io::WriteFileAtomically(FLAGS_out, text, &error)) return Fail(name, error);
  std::printf("markerset: %zu markers of %s converted -> %s\n", rows.size(), FLAGS_from_osim.c_str(), FLAGS_out.c_str());
  return 0;
}

int RunMarkerset(const std::vector<std::string>& args) {
  const std::string kName = "markerset";
  if (!args.empty()) return Fail(kName, "unexpected argument '" + args[0] + "'");
  if (!FLAGS_from_osim.empty()) return FromOsim(kName);
  if (FLAGS_markers.empty()) return Fail(kName, "--markers=FILE.c3d|FILE.trc is required (a moving trial)");
  if (FLAGS_links.empty() && !FLAGS_guess_links) {
    return Fail(kName, "--links=FILE.csv (marker,link[,x,y,z] with the offsets to estimate left empty) or --guess_links is required");
  }
  if (!FLAGS_links.empty() && FLAGS_guess_links) return Fail(kName, "--links and --guess_links exclude each other");
  if (FLAGS_out.empty()) return Fail(kName, "--out=FILE.csv is required");
  if (!FLAGS_markerset.empty()) return Fail(kName, "--markerset is not used here: give the set to complete as --links");
  if (FLAGS_seed < 0) return Fail(kName, "--seed must be >= 0, got " + std::to_string(FLAGS_seed));
  core::MarkerPlacementOptions options;
  options.max_frames = FLAGS_placement_frames;
  options.estimated_stiffness = FLAGS_estimated_stiffness;
  options.alternations = FLAGS_placement_alternations;
  options.rounds = FLAGS_placement_rounds;
  options.calibration.pose_stiffness = FLAGS_placement_pose_stiffness;
  options.calibration.ik.seed = static_cast<uint32_t>(FLAGS_seed);
  std::string error;
  if (!options.IsValid(&error)) {
    if (error.rfind("max_frames", 0) == 0) error = "--placement_frames" + error.substr(10);
    if (error.rfind("estimated_stiffness", 0) == 0) error = "--" + error;
    if (error.rfind("alternations", 0) == 0 || error.rfind("rounds", 0) == 0) error = "--placement_" + error;
    if (error.rfind("calibration.pose_stiffness", 0) == 0) error = "--placement_" + error.substr(12);
    return Fail(kName, error);
  }

  std::string links = FLAGS_links;
  if (FLAGS_guess_links) {
    links = Stem(FLAGS_out) + "_links.csv";
    if (!GuessLinksToFile(FLAGS_markers, links, &error)) return Fail(kName, error);
  }
  FLAGS_markerset = links;
  kinematics::Model model;
  std::vector<std::string> estimated;
  const bool loaded = LoadModelFromFlags(kName, /*require_markerset=*/true, &model, &error, &estimated,
                                         &options.calibration.marker_stiffness);
  FLAGS_markerset.clear();
  if (!loaded) return Fail(kName, error);
  core::Observations observations;
  if (!LoadObservationsFromFlags(kName, FLAGS_markers, FLAGS_start, FLAGS_end, model, &observations, &error)) {
    return Fail(kName, error);
  }
  core::Observations neutral;
  if (!FLAGS_neutral.empty() &&
      !LoadObservationsFromFlags(kName, FLAGS_neutral, 0, -1, model, &neutral, &error)) {
    return Fail(kName, error);
  }
  kinematics::Model placed;
  core::MarkerPlacementResult result;
  if (!core::PlaceMarkers(model, estimated, observations, neutral, options, &placed, &result, &error)) {
    const bool neutral_error = error.find("neutral") != std::string::npos;
    return Fail(kName, (neutral_error ? FLAGS_neutral : FLAGS_markers) + ": " + error);
  }
  for (const core::PlacedMarker& m : result.markers) {
    if (m.estimated && m.observations == 0) {
      std::fprintf(stderr, "wavefit markerset: warning: marker %s is never visible in %s: left at its segment centre\n",
                   m.name.c_str(), FLAGS_markers.c_str());
    }
  }
  const std::string report = FLAGS_report.empty() ? Stem(FLAGS_out) + "_report.json" : FLAGS_report;
  char comment[512];
  std::snprintf(comment, sizeof(comment),
                "Marker set for %s: %zu of %d offsets estimated by wavefit markerset from %s (%d frames, marker RMS "
                "%.2f mm)%s%s.\nMetres, in the frame of the body of each link, at the file geometry of the model.",
                FLAGS_model.c_str(), estimated.size(), placed.num_markers(), FLAGS_markers.c_str(), result.frames,
                result.rms_m * 1e3, FLAGS_neutral.empty() ? "" : " with the neutral pose of ", FLAGS_neutral.c_str());
  if (!core::WriteMarkerPlacement(placed, options.calibration.marker_stiffness, result, FLAGS_out, report, comment,
                                  &error)) {
    return Fail(kName, error);
  }

  std::fprintf(stderr, "%-16s %-14s %8s %8s %8s %10s %8s\n", "marker", "link", "x", "y", "z", "bone_mm", "rms_mm");
  for (const core::PlacedMarker& m : result.markers) {
    std::fprintf(stderr, "%-16s %-14s %8.4f %8.4f %8.4f %10.1f %8.2f%s\n", m.name.c_str(), m.link.c_str(), m.p_BM.x(),
                 m.p_BM.y(), m.p_BM.z(), m.distance_from_bone_m * 1e3, m.rms_m * 1e3, m.estimated ? "" : "  (given)");
  }
  std::printf("markerset: %zu of %d offsets estimated on %d frames in %d rounds, marker RMS %.2f -> %.2f mm (%s) -> %s, %s\n",
              estimated.size(), placed.num_markers(), result.frames, result.rounds, result.rms_start_m * 1e3, result.rms_m * 1e3,
              result.calibration.termination.c_str(), FLAGS_out.c_str(), report.c_str());
  return 0;
}

}  // namespace

WAVEFIT_REGISTER_COMMAND(markerset, Command{
    "markerset",
    "Estimate the marker offsets a marker set leaves empty (only the link known) from a moving trial; writes a marker set and a report.",
    "--markers=FILE.c3d|FILE.trc --model=FILE.urdf --links=FILE.csv|--guess_links [--neutral=STATIC.trc] --out=SET.csv [--report=FILE.json] [flags]",
    __FILE__,
    {"markers", "model", "markerset", "out", "scale", "link_scales", "marker_map", "start", "end", "seed"},
    &RunMarkerset,
    nullptr});

}  // namespace wavefit::tools
