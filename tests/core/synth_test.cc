#include "core/synth/synth.h"

#include <gtest/gtest.h>
#include <unistd.h>

#include <cmath>
#include <cstdio>
#include <fstream>
#include <nlohmann/json.hpp>
#include <set>
#include <sstream>

#include "core/fit/model_files.h"
#include "core/fit/trajectory.h"
#include "core/io/trc.h"
#include "kinematics/forward_kinematics.h"
#include "kinematics/limbs.h"
#include "kinematics/urdf_loader.h"
#include "tests/run_command.h"
#include "tests/test_paths.h"

namespace wavefit::core {
namespace {

using testing::RunWavefit;
using testing::SourcePath;

const char kUrdf[] = "configs/models/performer.urdf";
const char kMarkerSet[] = "configs/markersets/performer_cmu41.csv";

const kinematics::Model& Performer() {
  static const kinematics::Model* model = [] {
    auto* m = new kinematics::Model;
    std::string error;
    if (!kinematics::LoadUrdf(SourcePath(kUrdf), m, &error) ||
        !core::LoadMarkerSet(SourcePath(kMarkerSet), m, &error)) {
      ADD_FAILURE() << error;
    }
    return m;
  }();
  return *model;
}

SynthCapture Synthesize(const SynthOptions& options) {
  SynthCapture capture;
  std::string error;
  EXPECT_TRUE(SynthesizeCapture(Performer(), options, &capture, &error)) << error;
  return capture;
}

// Max |p - FK(truth)| over visible samples.
double MaxFkError(const kinematics::Model& model, const SynthCapture& capture) {
  double worst = 0;
  std::vector<Eigen::Vector3d> p_WM;
  for (int f = 0; f < capture.markers.num_frames(); ++f) {
    kinematics::MarkerPositions(model, capture.truth.row(f).transpose(), &p_WM);
    for (int m = 0; m < model.num_markers(); ++m) {
      if (!capture.markers.is_visible(f, m)) return 1e9;
      worst = std::max(worst, (capture.markers.position(f, m) - p_WM[m]).norm());
    }
  }
  return worst;
}

std::string TempDir(const std::string& name) {
  std::string dir =
      ::testing::TempDir() + "wavefit_synth_" + name + "_" + std::to_string(::getpid());
  std::system(("rm -rf '" + dir + "'").c_str());
  return dir;
}

std::string ReadText(const std::string& path) {
  std::ifstream in(path);
  std::stringstream buffer;
  buffer << in.rdbuf();
  return buffer.str();
}

TEST(Synth, OptionsValidateEachField) {
  std::string error;
  EXPECT_TRUE(SynthOptions().IsValid(&error)) << error;
  SynthOptions o;
  o.duration_s = -1;
  EXPECT_FALSE(o.IsValid(&error));
  EXPECT_EQ(error.rfind("duration_s", 0), 0u) << error;
  o = SynthOptions();
  o.rate_hz = 0;
  EXPECT_FALSE(o.IsValid(&error));
  EXPECT_EQ(error.rfind("rate_hz", 0), 0u) << error;
  o = SynthOptions();
  o.noise_mm = std::nan("");
  EXPECT_FALSE(o.IsValid(&error));
  EXPECT_EQ(error.rfind("noise_mm", 0), 0u) << error;
  o = SynthOptions();
  o.outlier_fraction = 1.5;
  EXPECT_FALSE(o.IsValid(&error));
  o = SynthOptions();
  o.label_swaps = -1;
  EXPECT_FALSE(o.IsValid(&error));
}

TEST(Synth, SameSeedIsBitIdenticalAndOtherSeedDiffers) {
  SynthOptions options;
  options.noise_mm = 2;
  options.occlusion_rate = 0.5;
  options.limb_dropouts = 1;
  options.outlier_fraction = 0.01;
  options.label_swaps = 2;
  const SynthCapture a = Synthesize(options), b = Synthesize(options);
  ASSERT_EQ(a.markers.positions.size(), b.markers.positions.size());
  EXPECT_EQ(0, std::memcmp(a.truth.data(), b.truth.data(), sizeof(double) * a.truth.size()));
  EXPECT_EQ(0,
            std::memcmp(
                a.truth_velocity.data(), b.truth_velocity.data(), sizeof(double) * a.truth.size()));
  for (size_t i = 0; i < a.markers.positions.size(); ++i) {
    ASSERT_EQ(
        0,
        std::memcmp(
            a.markers.positions[i].data(), b.markers.positions[i].data(), 3 * sizeof(double)));
  }
  EXPECT_EQ(a.markers.visible, b.markers.visible);
  EXPECT_EQ(a.description_json, b.description_json);

  options.seed = 2;
  const SynthCapture c = Synthesize(options);
  EXPECT_GT((a.truth - c.truth).cwiseAbs().maxCoeff(), 0.05);
  EXPECT_NE(a.markers.visible, c.markers.visible);
}

TEST(Synth, NoiseDoesNotChangeMotionOrGaps) {
  SynthOptions options;
  options.occlusion_rate = 1;
  const SynthCapture clean = Synthesize(options);
  options.noise_mm = 3;
  const SynthCapture noisy = Synthesize(options);
  EXPECT_EQ(clean.truth, noisy.truth);
  EXPECT_EQ(clean.markers.visible, noisy.markers.visible);
}

TEST(Synth, TruthStaysInsideLimitsAndBaseIsPlausible) {
  const kinematics::Model& model = Performer();
  for (uint32_t seed = 1; seed <= 5; ++seed) {
    SynthOptions options;
    options.seed = seed;
    options.duration_s = 60;
    options.amplitude = 1.0;  // hardest case: full range
    options.fast_movements = 10;
    const SynthCapture capture = Synthesize(options);
    ASSERT_EQ(capture.truth.cols(), model.num_dofs());
    ASSERT_EQ(capture.truth.rows(), 60 * 60 + 1);
    for (int f = 0; f < capture.truth.rows(); ++f) {
      for (int d = 6; d < model.num_dofs(); ++d) {
        const auto& limits = model.dof_limits(d);
        ASSERT_TRUE(limits.has_position);
        ASSERT_GT(capture.truth(f, d), limits.lower) << model.dof_names()[d] << " frame " << f;
        ASSERT_LT(capture.truth(f, d), limits.upper) << model.dof_names()[d] << " frame " << f;
      }
      const Eigen::Vector3d r = capture.truth.row(f).head<3>().transpose();
      ASSERT_LT(r.norm(), 63 * M_PI / 180);
      ASSERT_LT(std::abs(r.x()), 10 * M_PI / 180);
      ASSERT_LT(std::abs(r.y()), 10 * M_PI / 180);
      ASSERT_NEAR(capture.truth(f, 5), 0.93, 0.06);
      ASSERT_LT(capture.truth.row(f).segment<2>(3).norm(), 6.0);  // walks stay in a capture volume
    }
  }
}

TEST(Synth, DefaultMotionIsSmoothAndKneesElbowsFlexPositive) {
  const kinematics::Model& model = Performer();
  SynthOptions options;
  options.duration_s = 30;
  options.fast_movements = 0;
  const SynthCapture capture = Synthesize(options);
  for (const char* name :
       {"l_knee_flexion", "r_knee_flexion", "l_elbow_flexion", "r_elbow_flexion"}) {
    const int d = model.FindDof(name);
    EXPECT_GT(capture.truth.col(d).mean(), 0.1) << name;
  }
  // Bandwidth 1 Hz: no joint moves faster than amplitude * half-range * 2 pi * 1 Hz * sqrt(5).
  for (int d = 6; d < model.num_dofs(); ++d) {
    const auto& limits = model.dof_limits(d);
    const double bound = 0.35 * 0.5 * (limits.upper - limits.lower) * 2 * M_PI * std::sqrt(5.0);
    EXPECT_LE(capture.truth_velocity.col(d).cwiseAbs().maxCoeff(), bound) << model.dof_names()[d];
  }
}

TEST(Synth, VelocityIsTheDerivativeOfTheTruth) {
  SynthOptions options;
  options.rate_hz = 10000;
  options.duration_s = 3;
  options.fast_movements = 3;
  const SynthCapture capture = Synthesize(options);
  const double h = 1e-4;
  double worst = 0;
  int worst_dof = 0, worst_frame = 0;
  for (int f = 1; f + 1 < capture.truth.rows(); ++f) {
    const Eigen::RowVectorXd central =
        (capture.truth.row(f + 1) - capture.truth.row(f - 1)) / (2 * h);
    Eigen::Index dof;
    const double e = (central - capture.truth_velocity.row(f)).cwiseAbs().maxCoeff(&dof);
    if (e > worst) {
      worst = e;
      worst_dof = static_cast<int>(dof);
      worst_frame = f;
    }
  }
  SCOPED_TRACE(Performer().dof_names()[worst_dof] + " frame " + std::to_string(worst_frame) +
               " velocity " + std::to_string(capture.truth_velocity(worst_frame, worst_dof)));
  // O(h^2 q'''): q''' reaches ~1e5 rad/s^3 where a 12 rad/s knee bump crosses into the tight
  // squashing near the knee's lower limit.
  EXPECT_LT(worst, 1e-3);
}

TEST(Synth, MarkersEqualForwardKinematicsWithoutCorruption) {
  SynthOptions options;
  options.fast_movements = 3;
  const SynthCapture capture = Synthesize(options);
  EXPECT_EQ(capture.markers.names.size(), 41u);
  EXPECT_EQ(capture.markers.names[0], Performer().markers()[0].name);
  EXPECT_EQ(capture.markers.rate, 60);
  EXPECT_EQ(capture.markers.num_frames(), 301);
  EXPECT_LT(MaxFkError(Performer(), capture), 1e-12);
}

TEST(Synth, NoiseStandardDeviationMatches) {
  SynthOptions options;
  options.duration_s = 60;
  options.noise_mm = 2;
  const SynthCapture noisy = Synthesize(options);
  options.noise_mm = 0;
  const SynthCapture clean = Synthesize(options);
  double sum = 0, sum_squares = 0;
  size_t n = 0;
  for (size_t i = 0; i < clean.markers.positions.size(); ++i) {
    const Eigen::Vector3d e = (noisy.markers.positions[i] - clean.markers.positions[i]) * 1e3;
    for (int c = 0; c < 3; ++c) sum += e[c], sum_squares += e[c] * e[c], ++n;
  }
  const double mean = sum / n, sd = std::sqrt(sum_squares / n - mean * mean);
  EXPECT_NEAR(sd, 2.0, 0.2);
  EXPECT_NEAR(sd, 2.0, 0.02);  // 445k samples: sampling error ~0.1 %
  EXPECT_NEAR(mean, 0.0, 0.02);
  const auto json = nlohmann::json::parse(noisy.description_json);
  EXPECT_NEAR(json["noise"]["measured_rms_mm"].get<double>(), sd, 1e-3);
}

TEST(Synth, OcclusionGapsAreWhereTheJsonSaysAndNearTheExpectedFraction) {
  SynthOptions options;
  options.duration_s = 120;
  options.occlusion_rate = 0.5;
  options.gap_mean_s = 0.2;
  const SynthCapture capture = Synthesize(options);
  const auto json = nlohmann::json::parse(capture.description_json);
  const io::MarkerData& data = capture.markers;
  std::vector<uint8_t> expected(data.visible.size(), 1);
  int gaps = 0;
  for (int m = 0; m < data.num_markers(); ++m) {
    for (const auto& gap : json["gaps"][data.names[m]]) {
      const int start = gap[0], end = gap[1];
      ASSERT_LT(start, end);
      for (int f = start; f < end; ++f)
        expected[static_cast<size_t>(f) * data.num_markers() + m] = 0;
      ++gaps;
    }
  }
  EXPECT_EQ(data.visible, expected);
  const double fraction = std::count(data.visible.begin(), data.visible.end(), 1) /
                          static_cast<double>(data.visible.size());
  EXPECT_NEAR(fraction, 1.0 / (1.0 + 0.5 * 0.2), 0.01);
  EXPECT_NEAR(json["visible_fraction"].get<double>(), fraction, 1e-12);
  // 41 markers x 120 s x ~0.5 gaps per visible second.
  EXPECT_NEAR(gaps, 41 * 120 * 0.5 / 1.1, 0.1 * 41 * 120 * 0.5 / 1.1);
  // Missing samples are zero; visible ones are FK.
  for (size_t i = 0; i < data.visible.size(); ++i) {
    if (!data.visible[i]) {
      ASSERT_EQ(data.positions[i], Eigen::Vector3d::Zero());
    }
  }
}

TEST(Synth, LimbsOfThePerformerAreTheArmsAndLegs) {
  const std::vector<kinematics::Limb> limbs = kinematics::FindLimbs(Performer());
  std::set<std::string> names;
  for (const auto& limb : limbs) names.insert(limb.name);
  EXPECT_EQ(names, (std::set<std::string>{"l_shoulder_1", "r_shoulder_1", "l_hip_1", "r_hip_1"}));
  for (const auto& limb : limbs) {
    EXPECT_EQ(limb.dofs.size(), limb.name.find("shoulder") != std::string::npos ? 7u : 6u)
        << limb.name;
    for (int m : limb.markers) {
      const std::string& marker = Performer().markers()[m].name;
      EXPECT_EQ(marker[0], limb.name[0] == 'l' ? 'L' : 'R') << marker;
    }
  }
}

TEST(Synth, LimbDropoutRemovesExactlyThatLimbsMarkers) {
  SynthOptions options;
  options.limb_dropouts = 1;
  options.dropout_s = 0.5;
  const SynthCapture capture = Synthesize(options);
  const auto json = nlohmann::json::parse(capture.description_json);
  ASSERT_EQ(json["dropouts"].size(), 1u);
  const auto& dropout = json["dropouts"][0];
  const int start = dropout["start"], end = dropout["end"];
  EXPECT_EQ(end - start, 30);
  std::set<std::string> limb_markers;
  for (const auto& name : dropout["markers"]) limb_markers.insert(name.get<std::string>());
  bool found = false;
  for (const auto& limb : kinematics::FindLimbs(Performer())) {
    if (limb.name != dropout["limb"]) continue;
    found = true;
    std::set<std::string> expected;
    for (int m : limb.markers) expected.insert(Performer().markers()[m].name);
    EXPECT_EQ(limb_markers, expected);
  }
  EXPECT_TRUE(found);
  EXPECT_GE(limb_markers.size(), 5u);
  const io::MarkerData& data = capture.markers;
  for (int f = 0; f < data.num_frames(); ++f) {
    for (int m = 0; m < data.num_markers(); ++m) {
      const bool dropped = f >= start && f < end && limb_markers.count(data.names[m]);
      ASSERT_EQ(data.is_visible(f, m), !dropped) << data.names[m] << " frame " << f;
    }
  }
}

TEST(Synth, OutliersAndSwapsAreRecorded) {
  SynthOptions options;
  options.outlier_fraction = 0.01;
  options.outlier_mm = 50;
  options.label_swaps = 2;
  const SynthCapture corrupted = Synthesize(options);
  options.outlier_fraction = 0;
  options.label_swaps = 0;
  const SynthCapture clean = Synthesize(options);
  const auto json = nlohmann::json::parse(corrupted.description_json);
  const io::MarkerData& data = corrupted.markers;
  const int outliers = json["outliers"].size();
  EXPECT_EQ(outliers, std::lround(0.01 * 301 * 41));
  std::vector<uint8_t> changed(data.positions.size(), 0);
  for (const auto& swap : json["swaps"]) {
    const int a = data.MarkerIndex(swap["markers"][0]), b = data.MarkerIndex(swap["markers"][1]);
    EXPECT_LT(swap["distance_m"].get<double>(), 0.25);
    for (int f = swap["start"]; f < swap["end"].get<int>(); ++f) {
      changed[f * 41 + a] = changed[f * 41 + b] = 1;
    }
  }
  for (const auto& outlier : json["outliers"]) {
    const size_t i = outlier["frame"].get<int>() * 41 + data.MarkerIndex(outlier["marker"]);
    const Eigen::Vector3d offset(
        outlier["offset_m"][0], outlier["offset_m"][1], outlier["offset_m"][2]);
    EXPECT_NEAR(offset.norm(), 0.05, 1e-12);
    if (!changed[i]) {
      EXPECT_LT((data.positions[i] - clean.markers.positions[i] - offset).norm(), 1e-12);
    }
    changed[i] = 1;
  }
  for (size_t i = 0; i < data.positions.size(); ++i) {
    if (!changed[i]) {
      ASSERT_EQ(data.positions[i], clean.markers.positions[i]) << i;
    }
  }
  EXPECT_EQ(json["swaps"].size(), 2u);
}

TEST(Synth, FromTrajectoryRoundTripsThroughTheTruthCsv) {
  const kinematics::Model& model = Performer();
  SynthOptions options;
  const SynthCapture original = Synthesize(options);
  const std::string dir = TempDir("roundtrip");
  std::string error;
  ASSERT_TRUE(WriteSynthCapture(dir, model, original, &error)) << error;
  std::vector<std::string> names;
  std::vector<double> times;
  Eigen::MatrixXd values;
  ASSERT_TRUE(ReadTrajectoryCsv(dir + "/truth.csv", &names, &times, &values, &error)) << error;
  EXPECT_EQ(names, model.dof_names());
  SynthCapture again;
  ASSERT_TRUE(SynthesizeFromTrajectory(model, times, values, options, &again, &error)) << error;
  EXPECT_EQ(again.markers.rate, original.markers.rate);
  EXPECT_LT(MaxFkError(model, again), 1e-12);
  EXPECT_LT((again.truth - original.truth).cwiseAbs().maxCoeff(), 1e-8);  // %.9g
  double worst = 0;
  for (size_t i = 0; i < original.markers.positions.size(); ++i) {
    worst = std::max(worst, (again.markers.positions[i] - original.markers.positions[i]).norm());
  }
  EXPECT_LT(worst, 1e-7);
  // Spline derivative of the samples against the analytic velocity (60 Hz, 1 Hz motion).
  const int inner = original.truth.rows() - 20;
  EXPECT_LT(
      (again.truth_velocity.middleRows(10, inner) - original.truth_velocity.middleRows(10, inner))
          .cwiseAbs()
          .maxCoeff(),
      0.05);
  // The TRC reads back to 1e-6 m (mm with 6 decimals).
  io::MarkerData trc;
  ASSERT_TRUE(io::ReadTrc(dir + "/markers.trc", &trc, &error)) << error;
  ASSERT_EQ(trc.num_frames(), original.markers.num_frames());
  EXPECT_EQ(trc.names, original.markers.names);
  for (size_t i = 0; i < trc.positions.size(); ++i) {
    ASSERT_LT((trc.positions[i] - original.markers.positions[i]).norm(), 1e-8);
  }
  EXPECT_NO_THROW(nlohmann::json::parse(ReadText(dir + "/synth.json")));
}

TEST(Synth, FromTrajectoryRejectsBadInput) {
  const kinematics::Model& model = Performer();
  SynthCapture capture;
  std::string error;
  EXPECT_FALSE(
      SynthesizeFromTrajectory(model, {0.0}, Eigen::MatrixXd::Zero(1, 38), {}, &capture, &error));
  EXPECT_FALSE(SynthesizeFromTrajectory(
      model, {0.0, 0.1}, Eigen::MatrixXd::Zero(2, 37), {}, &capture, &error));
  EXPECT_FALSE(SynthesizeFromTrajectory(
      model, {0.0, 0.1, 0.3}, Eigen::MatrixXd::Zero(3, 38), {}, &capture, &error));
  EXPECT_NE(error.find("evenly spaced"), std::string::npos) << error;
  Eigen::MatrixXd nan = Eigen::MatrixXd::Zero(2, 38);
  nan(1, 3) = std::nan("");
  EXPECT_FALSE(SynthesizeFromTrajectory(model, {0.0, 0.1}, nan, {}, &capture, &error));
  kinematics::Model bare;
  ASSERT_TRUE(kinematics::LoadUrdf(SourcePath(kUrdf), &bare, &error)) << error;
  EXPECT_FALSE(SynthesizeCapture(bare, {}, &capture, &error));
  EXPECT_NE(error.find("no markers"), std::string::npos);
}

std::string ModelFlags() {
  return "--model=" + SourcePath(kUrdf) + " --markerset=" + SourcePath(kMarkerSet);
}

TEST(SynthCommand, WritesTheThreeFilesAndASummaryLine) {
  const std::string dir = TempDir("cli");
  const auto result = RunWavefit(
      "synth " + ModelFlags() + " --out=" + dir +
      " --duration=2 --synth_rate=100 --noise_mm=1 --occlusion_rate=0.5 --limb_dropouts=1 "
      "--seed=7");
  ASSERT_EQ(result.exit_code, 0) << result.output;
  EXPECT_EQ(testing::CountLines(result.output), 1) << result.output;
  EXPECT_NE(result.output.find("201 frames"), std::string::npos) << result.output;
  for (const char* file : {"/markers.trc", "/truth.csv", "/synth.json"}) {
    EXPECT_TRUE(testing::FileExists(dir + file)) << file;
  }
  // Same seed through the library: identical truth file.
  SynthOptions options;
  options.duration_s = 2;
  options.rate_hz = 100;
  options.noise_mm = 1;
  options.occlusion_rate = 0.5;
  options.limb_dropouts = 1;
  options.seed = 7;
  const SynthCapture capture = Synthesize(options);
  const std::string lib_dir = TempDir("cli_lib");
  std::string error;
  ASSERT_TRUE(WriteSynthCapture(lib_dir, Performer(), capture, &error)) << error;
  EXPECT_EQ(ReadText(dir + "/truth.csv"), ReadText(lib_dir + "/truth.csv"));
  const std::string cli_trc = ReadText(dir + "/markers.trc"),
                    lib_trc = ReadText(lib_dir + "/markers.trc");
  EXPECT_EQ(cli_trc.substr(cli_trc.find('\n')),
            lib_trc.substr(lib_trc.find('\n')));  // line 1 names the file

  // --truth: the written truth back in gives the noise-free markers of that truth.
  const std::string again = TempDir("cli_truth");
  const auto from_truth =
      RunWavefit("synth " + ModelFlags() + " --out=" + again + " --truth=" + dir + "/truth.csv");
  ASSERT_EQ(from_truth.exit_code, 0) << from_truth.output;
  EXPECT_EQ(ReadText(again + "/truth.csv"), ReadText(dir + "/truth.csv"));
  io::MarkerData trc;
  ASSERT_TRUE(io::ReadTrc(again + "/markers.trc", &trc, &error)) << error;
  EXPECT_EQ(trc.num_frames(), 201);
  EXPECT_EQ(std::count(trc.visible.begin(), trc.visible.end(), 1),
            static_cast<long>(trc.visible.size()));
}

TEST(SynthCommand, BadFlagsFailWithOneLineNamingTheFlagAndWriteNothing) {
  const std::string dir = TempDir("bad");
  const std::vector<std::pair<std::string, std::string>> cases = {
      {"--duration=-1", "--duration"},
      {"--synth_rate=0", "--synth_rate"},
      {"--noise_mm=nan", "--noise_mm"},
      {"--occlusion_rate=-0.5", "--occlusion_rate"},
      {"--outlier_fraction=2", "--outlier_fraction"},
      {"--seed=-3", "--seed"},
      {"--truth=/nonexistent/truth.csv", "/nonexistent/truth.csv"},
  };
  for (const auto& [flag, named] : cases) {
    const auto result = RunWavefit("synth " + ModelFlags() + " --out=" + dir + " " + flag);
    EXPECT_NE(result.exit_code, 0) << flag;
    EXPECT_EQ(testing::CountLines(result.output), 1) << flag << ": " << result.output;
    EXPECT_NE(result.output.find(named), std::string::npos) << flag << ": " << result.output;
    EXPECT_FALSE(testing::FileExists(dir)) << flag;
  }
  const auto missing = RunWavefit("synth --model=" + SourcePath(kUrdf) + " --out=" + dir);
  EXPECT_NE(missing.exit_code, 0);
  EXPECT_NE(missing.output.find("--markerset"), std::string::npos) << missing.output;
  const auto wrong = RunWavefit("synth " + ModelFlags() + " --out=" + dir + " --method=wavelet");
  EXPECT_NE(wrong.exit_code, 0);
  EXPECT_FALSE(testing::FileExists(dir));
}

TEST(Synth, LimbsOfTheShippedRobotsAreTwoArmsAndTwoLegs) {
  for (const char* path : {"configs/robots/unitree_g1/g1_29dof.urdf",
                           "configs/robots/unitree_h1/h1.urdf",
                           "configs/robots/pal_talos/talos_reduced.urdf",
                           "configs/robots/bd_atlas/atlas_minimal_contact.urdf"}) {
    kinematics::Model model;
    std::string error;
    ASSERT_TRUE(kinematics::LoadUrdf(testing::SourcePath(path), &model, &error)) << error;
    const std::vector<kinematics::Limb> limbs = kinematics::FindLimbs(model);
    ASSERT_EQ(limbs.size(), 4u) << path;
    for (const auto& limb : limbs) EXPECT_GE(limb.dofs.size(), 4u) << path << " " << limb.name;
    // A marker on each limb's top link and the root: synthesis works on any model.
    for (const auto& limb : limbs) {
      ASSERT_TRUE(kinematics::AddMarker(
          limb.name + "_M", limb.name, Eigen::Vector3d(0.05, 0, -0.1), 1.0, &model, &error))
          << error;
    }
    ASSERT_TRUE(kinematics::AddMarker(
        "ROOT_M", model.body(0).name, Eigen::Vector3d(0.1, 0, 0), 1.0, &model, &error))
        << error;
    SynthOptions options;
    options.fast_movements = 4;
    options.limb_dropouts = 2;
    SynthCapture capture;
    ASSERT_TRUE(SynthesizeCapture(model, options, &capture, &error)) << error;
    for (int f = 0; f < capture.truth.rows(); ++f) {
      for (int d = 6; d < model.num_dofs(); ++d) {
        const auto& limits = model.dof_limits(d);
        if (!limits.has_position) continue;
        ASSERT_GE(capture.truth(f, d), limits.lower) << path << " " << model.dof_names()[d];
        ASSERT_LE(capture.truth(f, d), limits.upper) << path << " " << model.dof_names()[d];
      }
    }
    EXPECT_EQ(nlohmann::json::parse(capture.description_json)["dropouts"].size(), 2u);
  }
}

}  // namespace
}  // namespace wavefit::core
