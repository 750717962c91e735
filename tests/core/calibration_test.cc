#include "core/setup/calibration.h"

#include <gtest/gtest.h>

#include <cmath>
#include <cstdio>
#include <fstream>
#include <map>
#include <random>
#include <sstream>

#include "core/fit/frame_ik.h"
#include "core/fit/model_files.h"
#include "core/synth/synth.h"
#include "kinematics/model_writer.h"
#include "kinematics/scaling.h"
#include "kinematics/urdf_loader.h"
#include "tests/core/fit_test_support.h"
#include "tests/test_paths.h"

namespace wavefit::core {
namespace {

// The performer with marker set `markerset_path`, its stiffness column into `stiffness` (may be null).
kinematics::Model LoadPerformer(const std::string& markerset_path, std::map<std::string, double>* stiffness = nullptr) {
  kinematics::Model model;
  std::string error;
  EXPECT_TRUE(kinematics::LoadUrdf(testing::SourcePath("configs/models/performer.urdf"), kinematics::UrdfOptions(),
                                   &model, &error, nullptr))
      << error;
  EXPECT_TRUE(core::LoadMarkerSet(markerset_path, &model, &error, nullptr, stiffness)) << error;
  return model;
}

// The side-free name of a body ("l_femur" and "r_femur" -> "_femur"), for symmetric truths.
std::string Unsided(const std::string& name) {
  if (name.rfind("l_", 0) == 0 || name.rfind("r_", 0) == 0) return name.substr(1);
  return name;
}

// Joint RMS (rad) of a sequential fit against the truth, over the joint DOFs of every frame.
double JointRms(const kinematics::Model& model, const io::MarkerData& markers, const SynthCapture& capture) {
  const Observations observations = testing::ObservationsOf(model, markers);
  FitOptions options;
  options.method = Method::kSequential;
  FitResult fit;
  std::string error;
  EXPECT_TRUE(FitTrajectory(model, observations, options, &fit, &error)) << error;
  const Eigen::MatrixXd q = fit.trajectory->Evaluate(observations.times, 0);
  const int joints = model.num_dofs() - 6;

  return std::sqrt((q.rightCols(joints) - capture.truth.rightCols(joints)).squaredNorm() /
                   (static_cast<double>(q.rows()) * joints));
}

// Soft-tissue (wand and cluster) markers of the CMU set; the others sit on bony landmarks.
bool IsLooseCmuMarker(const std::string& name) {
  for (const char* loose : {"THI", "SHN", "UPA", "FRM", "RBAC"}) {
    if (name.find(loose) != std::string::npos) return true;
  }
  return false;
}

// performer_cmu41.csv with a stiffness column: `bony` on bony landmarks, empty (the default)
// on soft-tissue markers.
std::string StiffMarkerSet(double bony) {
  std::ifstream in(testing::SourcePath("configs/markersets/performer_cmu41.csv"));
  std::ostringstream out;
  bool header = true;
  for (std::string line; std::getline(in, line);) {
    if (line.empty() || line[0] == '#') continue;
    if (header) {
      out << line << ",stiffness\n";
      header = false;
      continue;
    }
    const std::string name = line.substr(0, line.find(','));
    out << line << "," << (IsLooseCmuMarker(name) ? std::string() : std::to_string(bony)) << "\n";
  }
  const std::string path = ::testing::TempDir() + "/performer_cmu41_stiffness.csv";
  std::ofstream(path) << out.str();
  return path;
}

struct SyntheticCase {
  kinematics::Model start, truth;
  std::vector<double> true_scales;
  std::vector<Eigen::Vector3d> true_offsets;
  SynthCapture capture;
};

// Data from a true performer: symmetric body scales 1 +- 10 % (what --symmetric_scales assumes)
// and every marker displaced from `start` uniformly in a cube of half-diagonal `loose_m`
// (soft-tissue markers) or `bony_m` (bony landmarks).
void MakeSyntheticCase(kinematics::Model start, double loose_m, double bony_m, SyntheticCase* c) {
  std::mt19937 rng(20261213);
  std::uniform_real_distribution<double> u(-1.0, 1.0);
  std::map<std::string, double> side_free_scale;
  c->true_scales.assign(start.num_bodies(), 1.0);
  for (int b = 0; b < start.num_bodies(); ++b) {
    const std::string key = Unsided(start.body(b).name);
    if (!side_free_scale.count(key)) side_free_scale[key] = 1 + 0.1 * u(rng);
    c->true_scales[b] = side_free_scale[key];
  }
  c->truth = start;
  std::string error;
  ASSERT_TRUE(kinematics::SetBodyScales(c->true_scales, &c->truth, &error)) << error;
  c->true_offsets.clear();
  for (const auto& marker : start.markers()) {
    const double size = IsLooseCmuMarker(marker.name) ? loose_m : bony_m;
    c->true_offsets.push_back(marker.p_BM + size / std::sqrt(3.0) * Eigen::Vector3d(u(rng), u(rng), u(rng)));
  }
  ASSERT_TRUE(kinematics::SetMarkerOffsets(c->true_offsets, &c->truth, &error)) << error;
  c->start = std::move(start);
  SynthOptions synth;
  synth.duration_s = 4;
  synth.rate_hz = 30;
  synth.amplitude = 0.5;
  synth.noise_mm = 1;
  synth.seed = 8;
  ASSERT_TRUE(SynthesizeCapture(c->truth, synth, &c->capture, &error)) << error;
}

struct Recovery {
  double worst_length = 0, worst_start_length = 0;  // m, over joints with an offset
  double worst_offset = 0, worst_start_offset = 0;  // m, over markers
  double rms_true = 0, rms_calibrated = 0, rms_start = 0;  // joint RMS of sequential fits, rad
  CalibrationResult result;
};

void CalibrateAndCompare(const SyntheticCase& c, const std::map<std::string, double>& marker_stiffness, Recovery* r) {
  const Observations observations = testing::ObservationsOf(c.start, c.capture.markers);
  CalibrationOptions options;
  options.marker_stiffness = marker_stiffness;
  std::string error;
  ASSERT_TRUE(Calibrate(c.start, observations, options, &r->result, &error)) << error;
  kinematics::Model calibrated = c.start;
  ASSERT_TRUE(ApplyCalibration(r->result, &calibrated, &error)) << error;
  for (const auto& joint : c.start.joints()) {
    const double length = joint.X_PC.translation().norm();
    if (length == 0) continue;
    const double truth_length = c.true_scales[joint.parent_body] * length;
    const double found = calibrated.joint(c.start.FindJoint(joint.name)).X_PC.translation().norm();
    r->worst_length = std::max(r->worst_length, std::abs(found - truth_length));
    r->worst_start_length = std::max(r->worst_start_length, std::abs(length - truth_length));
  }
  for (int j = 0; j < c.start.num_markers(); ++j) {
    r->worst_offset = std::max(r->worst_offset, (calibrated.markers()[j].p_BM - c.true_offsets[j]).norm());
    r->worst_start_offset = std::max(r->worst_start_offset, (c.start.markers()[j].p_BM - c.true_offsets[j]).norm());
  }
  r->rms_true = JointRms(c.truth, c.capture.markers, c.capture);
  r->rms_calibrated = JointRms(calibrated, c.capture.markers, c.capture);
  r->rms_start = JointRms(c.start, c.capture.markers, c.capture);
  std::printf("lengths: worst error %.2f cm (start %.2f cm); offsets: worst %.2f mm (start %.2f mm)\n",
              r->worst_length * 1e2, r->worst_start_length * 1e2, r->worst_offset * 1e3, r->worst_start_offset * 1e3);
  std::printf("joint RMS: true model %.3f deg, calibrated %.3f deg, uncalibrated %.3f deg\n",
              r->rms_true * 180 / M_PI, r->rms_calibrated * 180 / M_PI, r->rms_start * 180 / M_PI);
  std::printf("marker RMS %.2f -> %.2f mm, %d iterations, %s, %.1f s\n", r->result.rms_before_m * 1e3,
              r->result.rms_after_m * 1e3, r->result.iterations, r->result.termination.c_str(), r->result.seconds);
}

// The synthetic recovery test: data from a true performer, calibration started from a model whose
// segment lengths are off by up to +-10 % and marker offsets by up to 2 cm (soft-tissue markers)
// or 5 mm (bony landmarks, stiffness 0.3 in the marker set; the others get the default 0.1).
TEST(Calibrate, RecoversSegmentLengthsAndMarkerOffsetsOfASyntheticPerformer) {
  SyntheticCase c;
  std::map<std::string, double> stiffness;
  MakeSyntheticCase(LoadPerformer(StiffMarkerSet(0.3), &stiffness), 0.02, 0.005, &c);
  ASSERT_FALSE(stiffness.empty());
  Recovery r;
  CalibrateAndCompare(c, stiffness, &r);
  EXPECT_GT(r.worst_start_length, 0.02);  // the start really is off
  EXPECT_GT(r.worst_start_offset, 0.012);
  EXPECT_LT(r.worst_length, 0.01);
  EXPECT_LT(r.worst_offset, 0.005);
  EXPECT_LT(r.rms_calibrated - r.rms_true, 0.5 * M_PI / 180);
  EXPECT_LT(r.result.rms_after_m, 0.5 * r.result.rms_before_m);
}

// Every marker (bony or not) off by up to 2 cm, no stiffness given: the segment lengths are
// still recovered, but a leaf body's markers (head, hands, feet) can turn about its last joint
// axis with the joint angle turning back (an exact gauge freedom of the data), so only the
// priors place them: offsets and the angles of those joints are not recovered to the tolerances
// above. The numbers are printed; the lengths and the marker fit are checked.
TEST(Calibrate, RecoversSegmentLengthsWhenEveryOffsetIsOff) {
  SyntheticCase c;
  MakeSyntheticCase(LoadPerformer(testing::SourcePath("configs/markersets/performer_cmu41.csv")), 0.02, 0.02, &c);
  Recovery r;
  CalibrateAndCompare(c, {}, &r);
  EXPECT_LT(r.worst_length, 0.01);
  EXPECT_LT(r.rms_calibrated, 0.6 * r.rms_start);
  EXPECT_LT(r.result.rms_after_m, 0.2 * r.result.rms_before_m);
}

TEST(Calibrate, RejectsInvalidOptionsAndForeignObservations) {
  const kinematics::Model model = LoadPerformer(testing::SourcePath("configs/markersets/performer_cmu41.csv"));
  SynthOptions synth;
  synth.duration_s = 0.5;
  SynthCapture capture;
  std::string error;
  ASSERT_TRUE(SynthesizeCapture(model, synth, &capture, &error)) << error;
  Observations observations = testing::ObservationsOf(model, capture.markers);
  CalibrationResult result;
  CalibrationOptions options;
  options.offset_stiffness = -1;
  EXPECT_FALSE(Calibrate(model, observations, options, &result, &error));
  EXPECT_NE(error.find("offset_stiffness"), std::string::npos) << error;
  for (double bad : {-1.0, static_cast<double>(NAN), static_cast<double>(INFINITY)}) {
    options = CalibrationOptions();
    options.marker_stiffness = {{"LFWT", 0.3}, {"RFWT", bad}};
    EXPECT_FALSE(Calibrate(model, observations, options, &result, &error)) << bad;
    EXPECT_EQ(error, "marker_stiffness of marker 'RFWT' must be >= 0");
  }
  options = CalibrationOptions();
  options.max_frames = 0;
  EXPECT_FALSE(Calibrate(model, observations, options, &result, &error));
  options = CalibrationOptions();
  Observations foreign = observations;
  foreign.num_model_markers = 3;
  EXPECT_FALSE(Calibrate(model, foreign, options, &result, &error));
  EXPECT_NE(error.find("do not belong"), std::string::npos) << error;
  Observations nan = observations;
  nan.list[5].y_W.x() = std::nan("");
  EXPECT_FALSE(Calibrate(model, nan, options, &result, &error));
  EXPECT_NE(error.find("non-finite"), std::string::npos) << error;
  // One frame is enough to run (a static trial).
  options.max_frames = 1;
  ASSERT_TRUE(Calibrate(model, observations, options, &result, &error)) << error;
  EXPECT_EQ(result.frames.size(), 1u);
  EXPECT_LT(result.rms_after_m, result.rms_before_m + 1e-9);
}

// A standing trial (synth with the motion off) cannot tell offsets from bone lengths; detected
// as static, it is scaled from its marker distances with the offsets held, and calibrates a
// model 6 % too large about as well as the walk itself does.
TEST(Calibrate, StaticTrialIsDetectedAndCalibratesAlmostAsWellAsTheMovingOne) {
  const kinematics::Model truth = LoadPerformer(testing::SourcePath("configs/markersets/performer_cmu41.csv"));
  kinematics::Model given = truth;
  std::string error;
  ASSERT_TRUE(kinematics::ApplyScales(1.06, {}, &given, &error)) << error;
  SynthOptions options;
  options.rate_hz = 30;
  options.noise_mm = 1;
  options.duration_s = 3;
  options.amplitude = 0;
  options.fast_movements = 0;
  options.seed = 21;
  SynthCapture standing, walk;
  ASSERT_TRUE(SynthesizeCapture(truth, options, &standing, &error)) << error;
  options.duration_s = 5;
  options.amplitude = 0.35;
  options.fast_movements = 1;
  options.seed = 22;
  ASSERT_TRUE(SynthesizeCapture(truth, options, &walk, &error)) << error;
  const Observations standing_obs = testing::ObservationsOf(given, standing.markers);
  const Observations walk_obs = testing::ObservationsOf(given, walk.markers);

  // The walk's marker RMS with the model calibrated on `observations`.
  auto walk_rms = [&](const Observations& observations, bool detect_static, CalibrationResult* result) {
    CalibrationOptions calibration;
    calibration.detect_static = detect_static;
    EXPECT_TRUE(Calibrate(given, observations, calibration, result, &error)) << error;
    kinematics::Model calibrated = given;
    EXPECT_TRUE(ApplyCalibration(*result, &calibrated, &error)) << error;
    FrameIkResult ik;
    EXPECT_TRUE(SolveFrameIk(calibrated, walk_obs, FrameIkOptions(), &ik, &error)) << error;
    return ik.errors.marker_rms_m;
  };
  CalibrationResult on_walk, on_standing, on_standing_as_moving;
  const double walk_calibrated = walk_rms(walk_obs, true, &on_walk);
  const double standing_calibrated = walk_rms(standing_obs, true, &on_standing);
  const double overfit = walk_rms(standing_obs, false, &on_standing_as_moving);
  EXPECT_FALSE(on_walk.static_trial);
  EXPECT_GT(on_walk.joint_range_rad, 0.5);
  EXPECT_TRUE(on_standing.static_trial);
  EXPECT_LT(on_standing.joint_range_rad, 0.1);
  EXPECT_FALSE(on_standing_as_moving.static_trial);
  EXPECT_LT(walk_calibrated, 0.002);
  EXPECT_LT(standing_calibrated, 1.3 * walk_calibrated);
  // Solved like a moving trial, the standing one leaves the walk at about twice the error.
  EXPECT_GT(overfit, 1.5 * walk_calibrated);
}

}  // namespace
}  // namespace wavefit::core
