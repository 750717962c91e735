#include <cmath>
#include <sstream>

#include "core/pipeline/internal/option_builders.h"

namespace wavefit::core::internal {
namespace {

std::string LimitName(LimitMapping mapping) { return LimitMappingName(mapping); }
std::string QuatName(QuaternionOrder order) { return order == QuaternionOrder::kWxyz ? "wxyz" : "xyzw"; }
std::string BodyOrderName(BodyOrder order) { return order == BodyOrder::kBreadthFirst ? "breadth_first" : "depth_first"; }

std::string ExportName(ExportFormat format) {
  switch (format) {
    case ExportFormat::kUnitreeCsv: return "unitree_csv";
    case ExportFormat::kMjlabNpz: return "mjlab_npz";
    case ExportFormat::kOpensimMot: return "opensim_mot";
  }
  return "";
}

OptionSpec ExportList() {
  return Custom(
      "export", OptionType::kString,
      "Comma-separated files to write besides the trajectory, at --rate: unitree_csv (DIR/unitree.csv: root xyz, root quaternion, joint positions in URDF order; no header), mjlab_npz (DIR/motion.npz: BeyondMimic / mjlab motion with body poses and velocities), opensim_mot (DIR/coordinates.mot: OpenSim coordinates in degrees).",
      "",
      [](const std::string& text, FitRequest* r, std::string* error) {
        std::string bad;
        if (ParseExportList(text, &r->exports.formats, &bad)) return true;
        *error = "export takes unitree_csv, mjlab_npz, opensim_mot or none, got '" + bad + "' in '" + text + "'";
        return false;
      },
      [](const FitRequest& r) {
        std::string list;
        for (ExportFormat format : r.exports.formats) list += (list.empty() ? "" : ",") + ExportName(format);
        return list;
      });
}

OptionSpec CalibrationTrials() {
  return Custom(
      "calibration_markers", OptionType::kString,
      "With --calibrate: separate calibration trials (static or range of motion, .c3d/.trc, each used whole; several comma-separated, calibrated in turn: static.trc,rom.trc) instead of the fitted clip. Offsets a links-only --markerset leaves empty are placed on the last, with the first of several as the neutral standing pose (when it stands still).",
      "",
      [](const std::string& text, FitRequest* r, std::string* error) {
        r->calibration_markers.clear();
        std::stringstream list(text);
        for (std::string path; std::getline(list, path, ',');) {
          if (path.empty()) return *error = "calibration_markers: empty file name in '" + text + "'", false;
          r->calibration_markers.push_back(path);
        }
        return true;
      },
      [](const FitRequest& r) {
        std::string list;
        for (const std::string& path : r.calibration_markers) list += (list.empty() ? "" : ",") + path;
        return list;
      });
}

}  // namespace

std::vector<OptionSpec> CalibrationOptionsTable() {
  return {
      Bool("calibrate", "Calibrate the performer first (as wavefit calibrate: scales and marker offsets, on --calibration_markers or else the fitted clip), write model.urdf, markerset.csv and calibration.json into --out, then fit with the calibrated model.",
           "", [](FitRequest& r) -> bool& { return r.calibrate; }),
      CalibrationTrials(),
      Bool("symmetric_scales", "Calibration: left and right joint offsets (names differing in an l/r/left/right token) share one scale.",
           "symmetric_scales", [](FitRequest& r) -> bool& { return r.calibration.symmetric_scales; }),
      Int("calibration_frames", "Calibration: at most this many frames, spread evenly over the calibration data.",
          "max_frames", [](FitRequest& r) -> int& { return r.calibration.max_frames; }, 1),
      Double("offset_stiffness", "", "Calibration: stiffness of the prior holding a marker offset near the marker set's (markers without a 'stiffness' column value); moving a marker by d must lower its mean squared error by (stiffness d)^2.",
             "offset_stiffness", [](FitRequest& r) -> double& { return r.calibration.offset_stiffness; }, 0),
      Double("scale_stiffness", "", "Calibration: stiffness of the prior holding scales near 1; a bone length change D costs like one marker stiffness*D off in every frame.",
             "scale_stiffness", [](FitRequest& r) -> double& { return r.calibration.scale_stiffness; }, 0),
      Int("calibration_iterations", "Calibration: maximum Ceres iterations of the joint solve.", "max_iterations",
          [](FitRequest& r) -> int& { return r.calibration.max_iterations; }, 1),
      Bool("calibrate_scales", "Calibration: estimate segment scales.", "estimate_scales",
           [](FitRequest& r) -> bool& { return r.calibration.estimate_scales; }),
      Bool("calibrate_offsets", "Calibration: estimate marker offsets.", "estimate_offsets",
           [](FitRequest& r) -> bool& { return r.calibration.estimate_offsets; }),
  };
}

std::vector<OptionSpec> AnalysisAndOutputOptions() {
  return {
      Int("self_check", "Hide N seeded spans of one marker (0.2-1 s) plus one whole-limb span (0.5 s), refit a copy and report the fill error of the batch fit and of the per-frame IK in report.json self_check (the written fit stays the full-data one); 0: off.",
          "", [](FitRequest& r) -> int& { return r.self_check; }, 0, 1000),
      Bool("uncertainty", "Write trajectory_std.csv (per-DOF standard deviation from the Gauss-Newton covariance) and report.json uncertainty (batch methods).",
           "", [](FitRequest& r) -> bool& { return r.uncertainty; }),
      Double("sigma_threshold_deg", "deg", "With --uncertainty: list in report.json the samples of rotational DOFs whose standard deviation exceeds this.",
             "", [](FitRequest& r) -> double& { return r.sigma_threshold_rad; }, 1e-300,
             std::numeric_limits<double>::infinity(), M_PI / 180),
      Double("rate", "Hz", "Output rate of the trajectory files (e.g. a robot's control rate); 0: the marker frames.", "",
             [](FitRequest& r) -> double& { return r.rate; }, 0, 1e5),
      Choice<LimitMapping>("limit_mapping", "none | scale: after the fit, scale and translate each joint trajectory whose range exceeds its URDF limits into them (the paper's §4), in the written trajectory files and the export.",
                           "", [](FitRequest& r) -> LimitMapping& { return r.limit_mapping; }, ParseLimitMapping, LimitName,
                           "none or scale"),
      ExportList(),
      Choice<QuaternionOrder>("quat_order", "xyzw | wxyz: the root quaternion's order in unitree_csv (ProtoMotions reads wxyz).",
                              "", [](FitRequest& r) -> QuaternionOrder& { return r.exports.quat_order; }, ParseQuaternionOrder,
                              QuatName, "xyzw or wxyz"),
      Choice<BodyOrder>("body_order", "depth_first | breadth_first: the bodies' order in mjlab_npz (MuJoCo's or Isaac Lab's).",
                        "", [](FitRequest& r) -> BodyOrder& { return r.exports.body_order; }, ParseBodyOrder, BodyOrderName,
                        "depth_first or breadth_first"),
      String("clean_markers", "Also write the capture, all its markers, as TRC to FILE with the label swaps the data-quality report found undone and its outliers removed.",
             "", [](FitRequest& r) -> std::string& { return r.clean_markers; }),
      Custom("dump_jacobian", OptionType::kString,
             "Write Ceres' Jacobian at the batch solution to FILE as 'row col value' lines (paper Fig. 3-4).",
             "compute_jacobian",
             [](const std::string& text, FitRequest* r, std::string*) {
               r->dump_jacobian = text;
               r->fit.compute_jacobian = !text.empty();
               return true;
             },
             [](const FitRequest& r) { return r.dump_jacobian; }),
  };
}

}  // namespace wavefit::core::internal
