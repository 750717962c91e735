#include "core/setup/marker_placement.h"

#include <algorithm>
#include <Eigen/Geometry>
#include <Eigen/SVD>
#include <cmath>
#include <cstdio>
#include <limits>
#include <nlohmann/json.hpp>
#include <sstream>

#include "core/fit/frame_ik.h"
#include "core/io/atomic_file.h"
#include "core/setup/internal/calibration_frames.h"
#include "kinematics/forward_kinematics.h"
#include "kinematics/marker_set.h"
#include "kinematics/scaling.h"

namespace wavefit::core {
namespace {

constexpr double kNaN = std::numeric_limits<double>::quiet_NaN();
// Marker RMS below which no marker counts as misplaced, m (a few times skin and noise errors).
constexpr double kBadMarkerRms = 0.005;

// Frames with at least 3 observations, evenly thinned to `max_frames`, as their own observations.
Observations ThinnedFrames(const Observations& observations, int max_frames) {
  return internal::SubsetOfFrames(observations, internal::CalibrationFrames(observations, max_frames));
}

// Per model marker: the mean of its observations in its body's frame at the given poses, or its
// current offset when never observed.
std::vector<Eigen::Vector3d> MeanLocalPositions(const kinematics::Model& model,
                                                const Observations& sub,
                                                const Eigen::MatrixXd& poses) {
  std::vector<Eigen::Vector3d> sum(model.num_markers(), Eigen::Vector3d::Zero());
  std::vector<int> count(model.num_markers(), 0);
  kinematics::ModelData data(model);
  for (int k = 0; k < sub.num_frames(); ++k) {
    if (sub.frame_begin[k] == sub.frame_begin[k + 1]) continue;
    kinematics::ForwardKinematics(model, poses.row(k).transpose(), &data);
    for (int o = sub.frame_begin[k]; o < sub.frame_begin[k + 1]; ++o) {
      const Observation& obs = sub.list[o];
      sum[obs.marker] += data.X_WB[model.markers()[obs.marker].body].inverse() * obs.y_W;
      count[obs.marker]++;
    }
  }
  std::vector<Eigen::Vector3d> mean(model.num_markers());
  for (int j = 0; j < model.num_markers(); ++j) {
    mean[j] = count[j] > 0 ? Eigen::Vector3d(sum[j] / count[j]) : model.markers()[j].p_BM;
  }
  return mean;
}

// Per frame: the base pose (r, d) rigidly fitting the whole model at q = 0 to the frame's markers
// (Kabsch over all of them). With the unknown offsets at their segment centres, one body's markers
// coincide and cannot orient it; the whole body standing still faces the right way.
Eigen::MatrixXd WholeBodyBasePoses(const kinematics::Model& model, const Observations& sub) {
  Eigen::MatrixXd poses = Eigen::MatrixXd::Zero(sub.num_frames(), 6);
  std::vector<Eigen::Vector3d> p_RM;
  kinematics::MarkerPositions(model, Eigen::VectorXd::Zero(model.num_dofs()), &p_RM);
  Eigen::Vector3d previous_r = Eigen::Vector3d::Zero();
  for (int k = 0; k < sub.num_frames(); ++k) {
    const int begin = sub.frame_begin[k], end = sub.frame_begin[k + 1];
    if (end - begin < 3) {
      if (k > 0) poses.row(k) = poses.row(k - 1);
      continue;
    }
    Eigen::Vector3d mean_model = Eigen::Vector3d::Zero(), mean_world = Eigen::Vector3d::Zero();
    for (int o = begin; o < end; ++o) {
      mean_model += p_RM[sub.list[o].marker];
      mean_world += sub.list[o].y_W;
    }
    mean_model /= end - begin;
    mean_world /= end - begin;
    Eigen::Matrix3d H = Eigen::Matrix3d::Zero();
    for (int o = begin; o < end; ++o) {
      H += (p_RM[sub.list[o].marker] - mean_model) * (sub.list[o].y_W - mean_world).transpose();
    }
    Eigen::JacobiSVD<Eigen::Matrix3d> svd(H, Eigen::ComputeFullU | Eigen::ComputeFullV);
    Eigen::Matrix3d D = Eigen::Matrix3d::Identity();
    D(2, 2) = (svd.matrixV() * svd.matrixU().transpose()).determinant() < 0 ? -1 : 1;
    const Eigen::Matrix3d R = svd.matrixV() * D * svd.matrixU().transpose();
    const Eigen::AngleAxisd angle_axis(R);
    Eigen::Vector3d r = angle_axis.angle() * angle_axis.axis();
    // The same rotation nearest the previous frame's vector (r + 2 pi n axis), so poses stay continuous.
    if (angle_axis.angle() > 1e-9) {
      const Eigen::Vector3d axis = angle_axis.axis();
      const double n = std::round((previous_r.dot(axis) - angle_axis.angle()) / (2 * M_PI));
      r = (angle_axis.angle() + 2 * M_PI * n) * axis;
    }
    previous_r = r;
    poses.row(k).head<3>() = r.transpose();
    poses.row(k).tail<3>() = (mean_world - R * mean_model).transpose();
  }
  return poses;
}

std::string Number(double value) {
  char text[32];
  std::snprintf(text, sizeof(text), "%.9g", value);
  return text;
}

// Which markers' offsets are unknown, by name. False when options or observations do not fit
// the model.
bool CheckPlacementInputs(const kinematics::Model& model,
                          const std::vector<std::string>& estimated,
                          const Observations& observations,
                          const Observations& neutral,
                          const MarkerPlacementOptions& options,
                          std::vector<bool>* unknown,
                          std::string* error) {
  if (!options.IsValid(error)) return false;
  if (observations.num_model_markers != model.num_markers() ||
      static_cast<int>(observations.frame_begin.size()) != observations.num_frames() + 1) {
    *error = "observations do not belong to this model's marker set";
    return false;
  }
  if (neutral.num_frames() > 0 &&
      (neutral.num_model_markers != model.num_markers() ||
       static_cast<int>(neutral.frame_begin.size()) != neutral.num_frames() + 1)) {
    *error = "neutral-trial observations do not belong to this model's marker set";
    return false;
  }
  unknown->assign(model.num_markers(), false);
  for (const std::string& name : estimated) {
    const int j = model.FindMarker(name);
    if (j < 0) {
      *error = "no marker '" + name + "' in the model";
      return false;
    }
    (*unknown)[j] = true;
  }
  return true;
}

// The unknown offsets start where the neutral trial puts them at q = 0: each marker's mean in
// the frame of the whole body rigidly fitted to each frame, then in its body's frame. The rigid
// fit of the segment centres leaves the body a few centimetres off inside the markers; the
// moving trial then finds the joint centres.
bool StartFromNeutral(const Observations& neutral,
                      int max_frames,
                      const std::vector<bool>& unknown,
                      kinematics::Model* current,
                      std::string* error) {
  const Observations neutral_sub = ThinnedFrames(neutral, max_frames);
  if (neutral_sub.num_frames() == 0) {
    *error = "no neutral-trial frame has 3 visible markers";
    return false;
  }
  const Eigen::MatrixXd base = WholeBodyBasePoses(*current, neutral_sub);
  std::vector<Eigen::Vector3d> sum(current->num_markers(), Eigen::Vector3d::Zero());
  std::vector<int> count(current->num_markers(), 0);
  for (const Observation& o : neutral_sub.list) {
    const Eigen::Vector3d r = base.row(o.frame).head<3>().transpose(), d = base.row(o.frame).tail<3>().transpose();
    sum[o.marker] += kinematics::BasePose(r, d).inverse() * o.y_W;
    count[o.marker]++;
  }
  kinematics::ModelData data(*current);
  kinematics::ForwardKinematics(*current, Eigen::VectorXd::Zero(current->num_dofs()), &data);
  std::vector<Eigen::Vector3d> p_BM;
  for (int j = 0; j < current->num_markers(); ++j) {
    const kinematics::Marker& marker = current->markers()[j];
    const bool from_neutral = unknown[j] && count[j] > 0;
    p_BM.push_back(from_neutral ? Eigen::Vector3d(data.X_WB[marker.body].inverse() * (sum[j] / count[j]))
                                : marker.p_BM);
  }
  return kinematics::SetMarkerOffsets(p_BM, current, error);
}

// Alternates per-frame IK (base started from the whole-body fit) with moving each unknown
// offset to its mean in its body's frame.
bool AlternateIkAndMeans(const Observations& sub,
                         const MarkerPlacementOptions& options,
                         const std::vector<bool>& unknown,
                         kinematics::Model* current,
                         MarkerPlacementResult* result,
                         std::string* error) {
  for (int pass = 0; pass < options.alternations; ++pass) {
    FrameIkResult ik;
    if (!SolveFrameIk(*current, sub, options.calibration.ik, WholeBodyBasePoses(*current, sub), &ik, error)) {
      return false;
    }
    if (pass == 0) result->rms_start_m = ik.errors.marker_rms_m;
    const std::vector<Eigen::Vector3d> mean = MeanLocalPositions(*current, sub, ik.poses);
    std::vector<Eigen::Vector3d> p_BM;
    for (int j = 0; j < current->num_markers(); ++j) {
      p_BM.push_back(unknown[j] ? mean[j] : current->markers()[j].p_BM);
    }
    if (!kinematics::SetMarkerOffsets(p_BM, current, error)) return false;
  }
  return true;
}

// The joint solve (Calibrate) in rounds, the unknown offsets held only weakly; keeps the best
// round's model in `*current` and its calibration in result->calibration.
bool CalibrationRounds(const Observations& sub,
                       const Observations& neutral,
                       const MarkerPlacementOptions& options,
                       const std::vector<bool>& unknown,
                       const std::vector<Eigen::Vector3d>& start,
                       kinematics::Model* model,
                       MarkerPlacementResult* result,
                       std::string* error) {
  kinematics::Model& current = *model;
  CalibrationOptions calibration = options.calibration;
  for (int j = 0; j < current.num_markers(); ++j) {
    if (unknown[j]) calibration.marker_stiffness[current.markers()[j].name] = options.estimated_stiffness;
  }
  calibration.max_frames = sub.num_frames();
  // The neutral trial decides the turns the motion leaves open; a pose prior on the moving frames
  // as well would pull them towards the moving trial's mean pose instead.
  if (neutral.num_frames() > 0) calibration.pose_stiffness = 0;
  // Each round starts from a fresh per-frame IK (restarts with a new seed) on the offsets so far:
  // a pose branch picked while the offsets were far off is left for a better one. A marker that
  // still fits far worse than the others is taken back to its start, so its limb is found again
  // from the rest of the body. The best round is kept.
  kinematics::Model best = current;
  double best_rms = std::numeric_limits<double>::infinity();
  for (int round = 0; round < options.rounds; ++round) {
    calibration.ik.seed = options.calibration.ik.seed + static_cast<uint32_t>(round);
    CalibrationResult calibrated;
    if (!Calibrate(current, sub, neutral, calibration, &calibrated, error)) return false;
    if (!ApplyCalibration(calibrated, &current, error)) return false;
    ++result->rounds;
    const bool improved = calibrated.rms_after_m < best_rms;
    const bool settled = improved && round > 0 && calibrated.rms_after_m > 0.99 * best_rms;
    std::vector<double> rms;
    for (const MarkerCalibration& m : calibrated.markers) {
      if (std::isfinite(m.rms_after_m)) rms.push_back(m.rms_after_m);
    }
    std::nth_element(rms.begin(), rms.begin() + rms.size() / 2, rms.end());
    const double limit = std::max(4 * rms[rms.size() / 2], kBadMarkerRms);
    std::vector<Eigen::Vector3d> p_BM;
    bool reset = false;
    for (int j = 0; j < current.num_markers(); ++j) {
      const bool bad = unknown[j] && calibrated.markers[j].rms_after_m > limit;
      p_BM.push_back(bad ? start[j] : current.markers()[j].p_BM);
      reset = reset || bad;
    }
    if (improved) {
      best = current;
      best_rms = calibrated.rms_after_m;
      result->calibration = std::move(calibrated);
    }
    if (settled && !reset) break;
    if (reset && !kinematics::SetMarkerOffsets(p_BM, &current, error)) return false;
  }
  current = std::move(best);
  return true;
}

// Per marker of the placed model: where it started and ended, its distance from the bone, RMS.
void DescribePlacedMarkers(const kinematics::Model& model,
                           const kinematics::Model& placed,
                           const std::vector<bool>& unknown,
                           const std::vector<int>& seen,
                           MarkerPlacementResult* result) {
  for (int j = 0; j < placed.num_markers(); ++j) {
    const kinematics::Marker& marker = placed.markers()[j];
    PlacedMarker m;
    m.name = marker.name;
    m.link = placed.body(marker.body).name;
    m.estimated = unknown[j];
    m.p_BM_start = model.markers()[j].p_BM;
    m.p_BM = marker.p_BM;
    m.distance_from_bone_m = kinematics::DistanceFromBone(placed, marker.body, marker.p_BM);
    m.rms_m = j < static_cast<int>(result->calibration.markers.size()) ? result->calibration.markers[j].rms_after_m
                                                                        : kNaN;
    m.observations = seen[j];
    result->markers.push_back(m);
  }
}

}  // namespace


bool MarkerPlacementOptions::IsValid(std::string* error) const {
  if (max_frames < 2) {
    *error = "max_frames must be >= 2, got " + std::to_string(max_frames);
    return false;
  }
  if (alternations < 1) {
    *error = "alternations must be >= 1, got " + std::to_string(alternations);
    return false;
  }
  if (rounds < 1) {
    *error = "rounds must be >= 1, got " + std::to_string(rounds);
    return false;
  }
  if (!(estimated_stiffness >= 0) || !std::isfinite(estimated_stiffness)) {
    *error = "estimated_stiffness must be >= 0";
    return false;
  }
  if (!calibration.IsValid(error)) {
    *error = "calibration." + *error;
    return false;
  }
  return true;
}

bool PlaceMarkers(const kinematics::Model& model,
                  const std::vector<std::string>& estimated,
                  const Observations& observations,
                  const MarkerPlacementOptions& options,
                  kinematics::Model* placed,
                  MarkerPlacementResult* result,
                  std::string* error) {
  return PlaceMarkers(model, estimated, observations, Observations(), options, placed, result, error);
}

bool PlaceMarkers(const kinematics::Model& model,
                  const std::vector<std::string>& estimated,
                  const Observations& observations,
                  const Observations& neutral,
                  const MarkerPlacementOptions& options,
                  kinematics::Model* placed,
                  MarkerPlacementResult* result,
                  std::string* error) {
  std::vector<bool> unknown;
  if (!CheckPlacementInputs(model, estimated, observations, neutral, options, &unknown, error)) return false;
  const Observations sub = ThinnedFrames(observations, options.max_frames);
  if (sub.num_frames() == 0) {
    *error = "no frame has 3 visible markers";
    return false;
  }
  std::vector<int> seen(model.num_markers(), 0);
  for (const Observation& o : sub.list) seen[o.marker]++;
  *result = MarkerPlacementResult();
  result->frames = sub.num_frames();

  kinematics::Model current = model;
  if (neutral.num_frames() > 0 && !StartFromNeutral(neutral, options.max_frames, unknown, &current, error)) {
    return false;
  }
  std::vector<Eigen::Vector3d> start;
  for (const kinematics::Marker& marker : current.markers()) start.push_back(marker.p_BM);
  if (!AlternateIkAndMeans(sub, options, unknown, &current, result, error)) return false;
  if (!CalibrationRounds(sub, neutral, options, unknown, start, &current, result, error)) return false;
  result->rms_m = result->calibration.rms_after_m;
  DescribePlacedMarkers(model, current, unknown, seen, result);
  *placed = std::move(current);
  return true;
}

std::string PlacedMarkerSetText(const kinematics::Model& placed,
                                const std::map<std::string, double>& stiffness,
                                const std::string& comment) {
  std::ostringstream out;
  std::istringstream lines(comment);
  for (std::string line; std::getline(lines, line);) out << "# " << line << "\n";
  out << "marker,link,x,y,z,weight,stiffness\n";
  for (const kinematics::Marker& marker : placed.markers()) {
    const double scale = placed.body_scales()[marker.body];
    const Eigen::Vector3d p = marker.p_BM / scale;
    const auto k = stiffness.find(marker.name);
    out << marker.name << "," << placed.body(marker.body).name << "," << Number(p.x()) << "," << Number(p.y())
        << "," << Number(p.z()) << "," << Number(marker.weight) << ","
        << (k != stiffness.end() ? Number(k->second) : std::string()) << "\n";
  }
  return out.str();
}

bool WriteMarkerPlacement(const kinematics::Model& placed,
                          const std::map<std::string, double>& stiffness,
                          const MarkerPlacementResult& result,
                          const std::string& csv_path,
                          const std::string& report_path,
                          const std::string& comment,
                          std::string* error) {
  auto mm = [](double m) { return std::isfinite(m) ? nlohmann::json(m * 1e3) : nlohmann::json(nullptr); };
  auto vec = [](const Eigen::Vector3d& v) { return nlohmann::json::array({v.x(), v.y(), v.z()}); };
  nlohmann::json report;
  report["frames"] = result.frames;
  report["marker_rms_start_mm"] = mm(result.rms_start_m);
  report["marker_rms_mm"] = mm(result.rms_m);
  report["termination"] = result.calibration.termination;
  nlohmann::json markers = nlohmann::json::array();
  for (const PlacedMarker& m : result.markers) {
    markers.push_back({{"name", m.name},
                       {"link", m.link},
                       {"estimated", m.estimated},
                       {"offset_m", vec(m.p_BM)},
                       {"start_m", vec(m.p_BM_start)},
                       {"distance_from_bone_mm", m.distance_from_bone_m * 1e3},
                       {"rms_mm", mm(m.rms_m)},
                       {"observations", m.observations}});
  }
  report["markers"] = markers;
  if (!io::WriteFileAtomically(csv_path, PlacedMarkerSetText(placed, stiffness, comment), error)) return false;
  return io::WriteFileAtomically(report_path, report.dump(2) + "\n", error);
}

}  // namespace wavefit::core
