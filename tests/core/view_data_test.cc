#include "core/export/view_data.h"

#include <gtest/gtest.h>

#include <cmath>
#include <memory>
#include <nlohmann/json.hpp>

#include "core/fit/model_files.h"
#include "kinematics/forward_kinematics.h"
#include "kinematics/urdf_loader.h"
#include "tests/test_paths.h"

namespace wavefit::core {
namespace {

using nlohmann::json;

class ViewDataTest : public ::testing::Test {
 protected:
  void SetUp() override {
    std::string error;
    ASSERT_TRUE(kinematics::LoadUrdf(testing::SourcePath("configs/models/performer.urdf"), &model_, &error)) << error;
    ASSERT_TRUE(LoadMarkerSet(testing::SourcePath("configs/markersets/performer_cmu41.csv"), &model_, &error))
        << error;
    knee_ = model_.FindDof("r_knee_flexion");
    ASSERT_GE(knee_, 6);
    // 10 frames at 100 Hz from 0.3 s: the base walks along x, the right knee bends past its
    // upper limit on frames 4..6.
    const int frames = 10;
    Eigen::MatrixXd q = Eigen::MatrixXd::Zero(frames, model_.num_dofs());
    for (int k = 0; k < frames; ++k) {
      times_.push_back(0.3 + 0.01 * k);
      q(k, 3) = 0.05 * k;
      q(k, 5) = 1.0;
      q(k, knee_) = (k >= 4 && k <= 6) ? model_.dof_limits(knee_).upper + 0.1 : 0.2;
    }
    trajectory_ = std::make_unique<SampledTrajectory>(times_, q, model_.dof_names());
    // Measurements: every marker 3 mm off along y of where the model puts it, except marker 2,
    // occluded on frames 1 and 2.
    observations_.times = times_;
    observations_.rate = 100;
    observations_.num_model_markers = model_.num_markers();
    const Eigen::MatrixXd q_at = trajectory_->Evaluate(times_, 0);
    for (int k = 0; k < frames; ++k) {
      observations_.frame_begin.push_back(static_cast<int>(observations_.list.size()));
      std::vector<Eigen::Vector3d> p_WM;
      kinematics::MarkerPositions(model_, q_at.row(k).transpose(), &p_WM);
      for (int j = 0; j < model_.num_markers(); ++j) {
        if (j == 2 && (k == 1 || k == 2)) continue;
        observations_.list.push_back({k, j, p_WM[j] + Eigen::Vector3d(0, 0.003, 0)});
      }
    }
    observations_.frame_begin.push_back(static_cast<int>(observations_.list.size()));
  }

  json Build(const ViewDataOptions& options, const std::string& report = "") {
    ViewFit fit;
    fit.label = "test";
    fit.model = &model_;
    fit.observations = &observations_;
    fit.trajectory = trajectory_.get();
    fit.report_json = report;
    std::string text, error;
    EXPECT_TRUE(BuildViewData({fit}, options, &text, &error)) << error;
    return json::parse(text);
  }

  kinematics::Model model_;
  int knee_ = -1;
  std::vector<double> times_;
  std::unique_ptr<Trajectory> trajectory_;
  Observations observations_;
};

TEST_F(ViewDataTest, PosesAreForwardKinematicsAndMarkersKeepTheirGaps) {
  const json data = Build(ViewDataOptions());
  const double step = data["length_step_m"], unit = data["unit_step"];
  const json& fit = data["fits"][0];
  const int bodies = model_.num_bodies(), markers = model_.num_markers();
  ASSERT_EQ(fit["times"].size(), 10u);
  ASSERT_EQ(fit["poses"].size(), 10u * bodies * 7);
  kinematics::ModelData model_data(model_);
  const Eigen::MatrixXd q = trajectory_->Evaluate(times_, 0);
  for (int k = 0; k < 10; ++k) {
    kinematics::ForwardKinematics(model_, q.row(k).transpose(), &model_data);
    for (int b = 0; b < bodies; ++b) {
      const json& p = fit["poses"];
      const size_t i = (static_cast<size_t>(k) * bodies + b) * 7;
      const Eigen::Vector3d position(p[i].get<double>() * step, p[i + 1].get<double>() * step, p[i + 2].get<double>() * step);
      EXPECT_LT((position - model_data.X_WB[b].translation()).norm(), step) << "frame " << k << " body " << b;
      const Eigen::Quaterniond rotation(p[i + 6].get<double>() * unit, p[i + 3].get<double>() * unit,
                                        p[i + 4].get<double>() * unit, p[i + 5].get<double>() * unit);
      EXPECT_LT(rotation.angularDistance(Eigen::Quaterniond(model_data.X_WB[b].linear())), 1e-4);
    }
  }
  for (int k = 0; k < 10; ++k) {
    for (int j = 0; j < markers; ++j) {
      const size_t i = static_cast<size_t>(k) * markers + j;
      const bool gap = j == 2 && (k == 1 || k == 2);
      EXPECT_EQ(fit["measured"][3 * i].is_null(), gap) << k << " " << j;
      EXPECT_EQ(fit["errors"][i].is_null(), gap);
      if (!gap) {
        EXPECT_NEAR(fit["errors"][i].get<double>() * step, 0.003, step);
      }
    }
    EXPECT_NEAR(fit["frame_rms"][k].get<double>() * step, 0.003, step);
  }
  // The knee's excursion past its upper limit is one event spanning frames 4..6.
  const json& events = fit["limit_events"];
  int knee_events = 0, knee_velocity_events = 0;
  for (const json& e : events) {
    if (e["label"] != "r_knee_flexion") continue;
    // Jumping there and back in a frame also exceeds its 10 rad/s.
    if (e["kind"] == "velocity_limit") {
      ++knee_velocity_events;
      EXPECT_GT(e["worst"].get<double>(), 50);
      continue;
    }
    ++knee_events;
    EXPECT_EQ(e["kind"], "position_limit");
    EXPECT_NEAR(e["start_s"].get<double>(), 0.34, 1e-12);
    EXPECT_NEAR(e["end_s"].get<double>(), 0.36, 1e-12);
    EXPECT_NEAR(e["worst"].get<double>(), 0.1, 1e-6);
  }
  EXPECT_EQ(knee_events, 1) << events.dump();
  EXPECT_EQ(knee_velocity_events, 2) << events.dump();
  // Nothing else moved: no other joint has an event.
  for (const json& e : events) EXPECT_EQ(e["label"], "r_knee_flexion") << e.dump();
  // A bone reaches every joint origin away from its parent's (the 3-DOF joints' intermediate
  // bodies sit at one point and have none), and every leaf body with markers has one.
  for (const kinematics::Joint& joint : model_.joints()) {
    const Eigen::Vector3d p = joint.X_PC.translation();
    if (p.norm() < 1e-6) continue;
    bool found = false;
    for (const json& bone : fit["bodies"][joint.parent_body]["bones"]) {
      const Eigen::Vector3d b(bone["b"][0].get<double>(), bone["b"][1].get<double>(), bone["b"][2].get<double>());
      found = found || (b - p).norm() < 1e-9;
    }
    EXPECT_TRUE(found) << joint.name;
  }
  for (int b = 0; b < bodies; ++b) {
    bool has_markers = false;
    for (const auto& marker : model_.markers()) has_markers = has_markers || marker.body == b;
    if (model_.body(b).child_joints.empty() && has_markers) {
      EXPECT_EQ(fit["bodies"][b]["bones"].size(), 1u) << b;
    }
  }
}

TEST_F(ViewDataTest, ARateKeepsEveryKthFrameAndTheReportsEventSections) {
  ViewDataOptions options;
  options.rate = 25;
  const json data = Build(options, R"({"method": "wavelet", "marker_rms_m": 0.01, "per_frame_rms_m": [1, 2],
      "contacts": [{"foot": "left", "start_s": 0.3, "end_s": 0.35}], "limits": {"joints": {}, "position_violations": 3}})");
  const json& fit = data["fits"][0];
  ASSERT_EQ(fit["times"].size(), 3u);  // frames 0, 4, 8
  EXPECT_NEAR(fit["times"][1].get<double>(), 0.34, 1e-12);
  EXPECT_NEAR(fit["rate_hz"].get<double>(), 25, 1e-12);
  EXPECT_EQ(fit["report"]["method"], "wavelet");
  EXPECT_EQ(fit["report"]["contacts"][0]["foot"], "left");
  EXPECT_EQ(fit["report"]["limits"]["position_violations"], 3);
  EXPECT_FALSE(fit["report"]["limits"].contains("joints"));
  EXPECT_FALSE(fit["report"].contains("per_frame_rms_m"));
}

TEST_F(ViewDataTest, RefusesAReportThatIsNotJsonAndBadOptions) {
  ViewFit fit;
  fit.label = "bad";
  fit.model = &model_;
  fit.observations = &observations_;
  fit.trajectory = trajectory_.get();
  fit.report_json = "{\"method\": ";
  std::string text, error;
  EXPECT_FALSE(BuildViewData({fit}, ViewDataOptions(), &text, &error));
  EXPECT_NE(error.find("report.json"), std::string::npos) << error;
  fit.report_json = "";
  ViewDataOptions options;
  options.rate = -1;
  EXPECT_FALSE(BuildViewData({fit}, options, &text, &error));
  EXPECT_NE(error.find("rate"), std::string::npos) << error;
}

TEST_F(ViewDataTest, CheckFitMatchesModelTellsAnotherModel) {
  io::MarkerData fitted;
  fitted.source = "fit/markers_fit.trc";
  fitted.rate = 100;
  for (const auto& marker : model_.markers()) fitted.names.push_back(marker.name);
  const Eigen::MatrixXd q = trajectory_->Evaluate(times_, 0);
  for (int k = 0; k < 10; ++k) {
    std::vector<Eigen::Vector3d> p_WM;
    kinematics::MarkerPositions(model_, q.row(k).transpose(), &p_WM);
    for (const auto& p : p_WM) {
      fitted.positions.push_back(p);
      fitted.visible.push_back(1);
    }
  }
  std::string error;
  EXPECT_TRUE(CheckFitMatchesModel(model_, *trajectory_, fitted, times_, 1e-3, &error)) << error;
  io::MarkerData moved = fitted;
  moved.positions[9 * model_.num_markers() + 5].x() += 0.01;
  EXPECT_FALSE(CheckFitMatchesModel(model_, *trajectory_, moved, times_, 1e-3, &error));
  EXPECT_NE(error.find("another model"), std::string::npos) << error;
  EXPECT_NE(error.find(model_.markers()[5].name), std::string::npos) << error;
  io::MarkerData renamed = fitted;
  renamed.names[0] = "XXXX";
  EXPECT_FALSE(CheckFitMatchesModel(model_, *trajectory_, renamed, times_, 1e-3, &error));
  EXPECT_NE(error.find("another marker set"), std::string::npos) << error;
  std::vector<std::string> names = model_.dof_names();
  names.pop_back();
  const SampledTrajectory fewer(times_, q.leftCols(names.size()), names);
  EXPECT_FALSE(CheckFitMatchesModel(model_, fewer, fitted, times_, 1e-3, &error));
  EXPECT_NE(error.find("another model"), std::string::npos) << error;
}

TEST(ViewPageHtml, DataCannotEndItsScriptElement) {
  const std::string html = ViewPageHtml("a <b> & c", R"({"label": "</script><script>alert(1)</script>"})", "run();");
  EXPECT_EQ(html.find("</script><script>alert"), std::string::npos);
  EXPECT_NE(html.find(R"(\u003c/script>\u003cscript>alert(1)\u003c/script>)"), std::string::npos);
  // Still the same JSON.
  const size_t begin = html.find("id=\"wavefit-data\">") + 18;
  const json parsed = json::parse(html.substr(begin, html.find("</script>", begin) - begin));
  EXPECT_EQ(parsed["label"], "</script><script>alert(1)</script>");
  EXPECT_NE(html.find("<title>a &lt;b&gt; &amp; c</title>"), std::string::npos);
  EXPECT_NE(html.find("<script>run();</script>"), std::string::npos);
}

}  // namespace
}  // namespace wavefit::core
