#include "core/setup/marker_placement.h"

#include <gtest/gtest.h>

#include <cmath>
#include <cstdio>
#include <fstream>
#include <map>
#include <algorithm>
#include <nlohmann/json.hpp>
#include <sstream>

#include "core/fit/model_files.h"
#include "core/io/marker_set_table.h"
#include "core/synth/synth.h"
#include "kinematics/urdf_loader.h"
#include "tests/core/fit_test_support.h"
#include "tests/test_paths.h"

namespace wavefit::core {
namespace {

const std::string kSet = "configs/markersets/performer_cmu41.csv";

kinematics::Model LoadPerformer(const std::string& markerset,
                                std::vector<std::string>* links_only,
                                std::map<std::string, double>* stiffness = nullptr) {
  kinematics::Model model;
  std::string error;
  EXPECT_TRUE(kinematics::LoadUrdf(testing::SourcePath("configs/models/performer.urdf"), kinematics::UrdfOptions(),
                                   &model, &error, nullptr))
      << error;
  EXPECT_TRUE(LoadMarkerSet(markerset, &model, &error, links_only, stiffness)) << error;
  return model;
}

// The CMU set with only its link column: `marker,link`.
std::string LinksOnlyCmuSet() {
  std::vector<io::MarkerSetRow> rows;
  std::string error;
  EXPECT_TRUE(io::ReadMarkerSetTable(testing::SourcePath(kSet), &rows, &error)) << error;
  std::ostringstream text;
  text << "marker,link\n";
  for (const io::MarkerSetRow& row : rows) text << row.marker << "," << row.link << "\n";
  const std::string path = ::testing::TempDir() + "/cmu41_links_only.csv";
  std::ofstream(path) << text.str();
  return path;
}

struct Trial {
  kinematics::Model truth;
  SynthCapture capture;
  Observations observations;
};

Trial MovingTrial(uint32_t seed) {
  Trial trial;
  trial.truth = LoadPerformer(testing::SourcePath(kSet), nullptr);
  SynthOptions options;
  options.duration_s = 8;
  options.rate_hz = 30;
  options.noise_mm = 1;
  options.seed = seed;
  std::string error;
  EXPECT_TRUE(SynthesizeCapture(trial.truth, options, &trial.capture, &error)) << error;
  trial.observations = testing::ObservationsOf(trial.truth, trial.capture.markers);
  return trial;
}

TEST(PlaceMarkers, RecoversTheOffsetsOfALinksOnlySetFromAMovingTrial) {
  for (uint32_t seed : {5u, 12u}) {
    SCOPED_TRACE("seed " + std::to_string(seed));
    const Trial trial = MovingTrial(seed);
    std::vector<std::string> links_only;
    const kinematics::Model start = LoadPerformer(LinksOnlyCmuSet(), &links_only);
    ASSERT_EQ(links_only.size(), 41u);
    kinematics::Model placed;
    MarkerPlacementResult result;
    std::string error;
    ASSERT_TRUE(PlaceMarkers(start, links_only, trial.observations, MarkerPlacementOptions(), &placed, &result,
                             &error))
        << error;
    int within_1cm = 0;
    for (int j = 0; j < placed.num_markers(); ++j) {
      const double miss = (placed.markers()[j].p_BM - trial.truth.markers()[j].p_BM).norm();
      within_1cm += miss < 0.01;
      EXPECT_TRUE(result.markers[j].estimated);
      EXPECT_EQ(result.markers[j].p_BM, placed.markers()[j].p_BM);
    }
    EXPECT_GE(within_1cm, 37) << "of 41 within 1 cm";  // 90 %
    // The segment centres start far off; the placed set fits about as well as the truth (1 mm
    // noise per coordinate: about 1.5 mm over three).
    EXPECT_GT(result.rms_start_m, 0.05);
    EXPECT_LT(result.rms_m, 0.0017);
    // Scales were not estimated.
    for (double s : result.calibration.joint_scales) EXPECT_EQ(s, 1.0);
  }
}

// Sequential fit of `capture` with `model`: joint RMS over all joint DOFs (deg), and per DOF the
// mean error (deg), a constant offset left by a misplaced marker.
double FitJointRmsDeg(const kinematics::Model& model, const SynthCapture& capture, Eigen::VectorXd* mean_error_deg) {
  const Observations observations = testing::ObservationsOf(model, capture.markers);
  FitOptions options;
  options.method = Method::kSequential;
  FitResult fit;
  std::string error;
  EXPECT_TRUE(FitTrajectory(model, observations, options, &fit, &error)) << error;
  const Eigen::MatrixXd q = fit.trajectory->Evaluate(capture.times, 0);
  const Eigen::MatrixXd e = (q - capture.truth).rightCols(q.cols() - 6);
  if (mean_error_deg) *mean_error_deg = e.colwise().mean().transpose() * 180 / M_PI;
  return testing::JointRmsDeg(*fit.trajectory, capture);
}

// A 2 s standing trial at 30 Hz (1 mm noise) in the model's neutral pose (joint angles 0 clamped
// into the limits), facing another way than the moving trial.
Observations NeutralTrial(const kinematics::Model& truth, uint32_t seed) {
  Eigen::VectorXd q = Eigen::VectorXd::Zero(truth.num_dofs());
  q[2] = 0.4;
  q[5] = 0.93;
  for (int dof = 6; dof < truth.num_dofs(); ++dof) {
    const auto& limits = truth.dof_limits(dof);
    if (limits.has_position) q[dof] = std::clamp(0.0, limits.lower, limits.upper);
  }
  std::vector<double> times;
  for (int k = 0; k <= 60; ++k) times.push_back(k / 30.0);
  const Eigen::MatrixXd pose = q.transpose().replicate(static_cast<int>(times.size()), 1);
  SynthOptions options;
  options.noise_mm = 1;
  options.seed = seed;
  SynthCapture capture;
  std::string error;
  EXPECT_TRUE(SynthesizeFromTrajectory(truth, times, pose, options, &capture, &error)) << error;
  return testing::ObservationsOf(truth, capture.markers);
}

// Markers that can turn about a joint axis with the joint turned back in every frame (head band and
// neck, wrist bar and pronation, the one hand marker and the wrist) leave constant joint-angle
// errors that the moving trial cannot see; a standing trial in the neutral pose decides them.
TEST(PlaceMarkers, WithANeutralTrialTheFitIsWithin1Point2TimesTheTrueModel) {
  for (uint32_t seed : {5u, 12u}) {
    SCOPED_TRACE("seed " + std::to_string(seed));
    const Trial trial = MovingTrial(seed);
    const Observations neutral = NeutralTrial(trial.truth, seed + 1000);
    std::vector<std::string> links_only;
    const kinematics::Model start = LoadPerformer(LinksOnlyCmuSet(), &links_only);
    kinematics::Model placed;
    MarkerPlacementResult result;
    std::string error;
    ASSERT_TRUE(PlaceMarkers(start, links_only, trial.observations, neutral, MarkerPlacementOptions(), &placed, &result,
                             &error))
        << error;
    int within_1cm = 0;
    for (int j = 0; j < placed.num_markers(); ++j) {
      within_1cm += (placed.markers()[j].p_BM - trial.truth.markers()[j].p_BM).norm() < 0.01;
    }
    EXPECT_GE(within_1cm, 37) << "of 41 within 1 cm";
    Eigen::VectorXd mean_true, mean_placed;
    const double rms_true = FitJointRmsDeg(trial.truth, trial.capture, &mean_true);
    const double rms_placed = FitJointRmsDeg(placed, trial.capture, &mean_placed);
    std::printf("seed %u: %d of 41 offsets within 1 cm, joint RMS %.3f deg (true model %.3f deg, %.2f times)\n", seed,
                within_1cm, rms_placed, rms_true, rms_placed / rms_true);
    EXPECT_LT(rms_placed, 1.2 * rms_true);
    // No joint is left with a constant error of a degree (the neck and pronation were, without).
    EXPECT_LT(mean_placed.cwiseAbs().maxCoeff(), 1.0);
  }
}

TEST(PlaceMarkers, ANeutralTrialNotOfTheModelIsAnError) {
  const Trial trial = MovingTrial(5);
  std::vector<std::string> links_only;
  const kinematics::Model start = LoadPerformer(LinksOnlyCmuSet(), &links_only);
  Observations neutral = NeutralTrial(trial.truth, 1);
  neutral.num_model_markers = 3;
  kinematics::Model placed;
  MarkerPlacementResult result;
  std::string error;
  MarkerPlacementOptions quick;
  quick.rounds = 1;
  quick.max_frames = 20;
  EXPECT_FALSE(PlaceMarkers(start, links_only, trial.observations, neutral, quick, &placed, &result, &error));
  EXPECT_EQ(error, "neutral-trial observations do not belong to this model's marker set");
  neutral = NeutralTrial(trial.truth, 1);
  for (int k = 0; k < neutral.num_frames(); ++k) neutral.frame_begin[k + 1] = 0;
  neutral.list.clear();
  EXPECT_FALSE(PlaceMarkers(start, links_only, trial.observations, neutral, quick, &placed, &result, &error));
  EXPECT_EQ(error, "no neutral-trial frame has 3 visible markers");
}

TEST(PlaceMarkers, GivenOffsetsStayNearAndTheReportNamesEveryMarker) {
  const Trial trial = MovingTrial(5);
  std::vector<std::string> links_only;
  // Half the markers keep their offsets (the truth), half are links-only.
  std::vector<io::MarkerSetRow> rows;
  std::string error;
  ASSERT_TRUE(io::ReadMarkerSetTable(testing::SourcePath(kSet), &rows, &error)) << error;
  std::ostringstream text;
  text << "marker,link,x,y,z\n";
  for (size_t i = 0; i < rows.size(); ++i) {
    text << rows[i].marker << "," << rows[i].link << ",";
    if (i % 2 == 0) {
      text << (*rows[i].p_LM).x() << "," << (*rows[i].p_LM).y() << "," << (*rows[i].p_LM).z() << "\n";
    } else {
      text << ",,\n";
    }
  }
  const std::string path = ::testing::TempDir() + "/cmu41_half.csv";
  std::ofstream(path) << text.str();
  const kinematics::Model start = LoadPerformer(path, &links_only);
  ASSERT_EQ(links_only.size(), 20u);
  kinematics::Model placed;
  MarkerPlacementResult result;
  ASSERT_TRUE(PlaceMarkers(start, links_only, trial.observations, MarkerPlacementOptions(), &placed, &result, &error))
      << error;
  for (int j = 0; j < placed.num_markers(); ++j) {
    EXPECT_EQ(result.markers[j].estimated, j % 2 == 1);
    if (j % 2 == 0) {
      EXPECT_LT((placed.markers()[j].p_BM - trial.truth.markers()[j].p_BM).norm(), 0.003);
    }
  }
  const std::string csv = ::testing::TempDir() + "/placed.csv", report = ::testing::TempDir() + "/placed.json";
  // A known and an estimated marker with a stiffness of their own, the others without.
  const std::map<std::string, double> stiffness = {{placed.markers()[0].name, 0.3}, {placed.markers()[1].name, 2.5}};
  ASSERT_TRUE(WriteMarkerPlacement(placed, stiffness, result, csv, report, "test set\nsecond line", &error)) << error;
  // The written set loads back to the placed offsets and the stiffness given.
  std::map<std::string, double> stiffness_again;
  const kinematics::Model again = LoadPerformer(csv, nullptr, &stiffness_again);
  EXPECT_EQ(stiffness_again, stiffness);
  ASSERT_EQ(again.num_markers(), placed.num_markers());
  for (int j = 0; j < placed.num_markers(); ++j) {
    EXPECT_LT((again.markers()[j].p_BM - placed.markers()[j].p_BM).norm(), 1e-8);
  }
  std::ifstream in(report);
  const nlohmann::json json = nlohmann::json::parse(in);
  ASSERT_EQ(json["markers"].size(), 41u);
  EXPECT_EQ(json["markers"][1]["name"], placed.markers()[1].name);
  EXPECT_TRUE(json["markers"][1]["estimated"].get<bool>());
  EXPECT_GT(json["markers"][1]["distance_from_bone_mm"].get<double>(), 0);
  EXPECT_LT(json["marker_rms_mm"].get<double>(), 1.7);
}

TEST(PlaceMarkers, BadInputIsAnErrorNamingTheMarkerOrField) {
  const Trial trial = MovingTrial(5);
  std::vector<std::string> links_only;
  const kinematics::Model start = LoadPerformer(LinksOnlyCmuSet(), &links_only);
  kinematics::Model placed;
  MarkerPlacementResult result;
  std::string error;
  EXPECT_FALSE(PlaceMarkers(start, {"NOPE"}, trial.observations, MarkerPlacementOptions(), &placed, &result, &error));
  EXPECT_EQ(error, "no marker 'NOPE' in the model");
  MarkerPlacementOptions options;
  options.rounds = 0;
  EXPECT_FALSE(PlaceMarkers(start, links_only, trial.observations, options, &placed, &result, &error));
  EXPECT_EQ(error, "rounds must be >= 1, got 0");
  // A links-only marker that is never seen keeps its start.
  Observations hidden = trial.observations;
  Observations kept = hidden;
  kept.list.clear();
  kept.frame_begin = {0};
  for (int k = 0; k < hidden.num_frames(); ++k) {
    for (int o = hidden.frame_begin[k]; o < hidden.frame_begin[k + 1]; ++o) {
      if (hidden.list[o].marker != 3) kept.list.push_back(hidden.list[o]);
    }
    kept.frame_begin.push_back(static_cast<int>(kept.list.size()));
  }
  MarkerPlacementOptions quick;
  quick.rounds = 1;
  quick.max_frames = 40;
  ASSERT_TRUE(PlaceMarkers(start, links_only, kept, quick, &placed, &result, &error)) << error;
  EXPECT_EQ(result.markers[3].observations, 0);
  EXPECT_EQ(placed.markers()[3].p_BM, start.markers()[3].p_BM);
  EXPECT_GT(result.markers[4].observations, 0);
}

}  // namespace
}  // namespace wavefit::core
