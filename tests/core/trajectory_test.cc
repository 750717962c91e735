#include "core/fit/trajectory.h"

#include "core/fit/trajectory_json.h"

#include <gtest/gtest.h>

#include <cmath>
#include <fstream>
#include <iterator>
#include <nlohmann/json.hpp>
#include <random>

#include "core/io/atomic_file.h"

namespace wavefit::core {
namespace {

// A random trajectory over three levels with wavelets at each, over [start, start + duration].
std::shared_ptr<const BasisTrajectory> RandomBasisTrajectory(std::mt19937* rng, double start = 1.5,
                                                             double duration = 4.0) {
  basis::MultiresolutionBasis basis(3, 3, 6);
  basis.AddWavelet(3, 2);
  basis.AddWavelet(4, 7);
  basis.AddWavelet(5, 20);
  std::uniform_real_distribution<double> u(-1, 1);
  Eigen::MatrixXd c(basis.num_active(), 2);
  for (int i = 0; i < c.size(); ++i) c.data()[i] = u(*rng);
  return std::make_shared<BasisTrajectory>(basis, c, std::vector<std::string>{"a", "b"}, start, duration);
}

TEST(Trajectory, BasisDerivativesAreTimeDerivatives) {
  std::mt19937 rng(5);
  const auto owner = RandomBasisTrajectory(&rng);
  const Trajectory& trajectory = *owner;
  const double h = 1e-5;
  for (double t : {1.7, 2.9, 4.2, 5.3}) {
    const Eigen::MatrixXd q = trajectory.Evaluate({t - h, t, t + h}, 0);
    const Eigen::MatrixXd v = trajectory.Evaluate({t - h, t, t + h}, 1);
    const Eigen::MatrixXd a = trajectory.Evaluate({t}, 2);
    for (int d = 0; d < 2; ++d) {
      EXPECT_NEAR(v(1, d), (q(2, d) - q(0, d)) / (2 * h), 1e-6);
      EXPECT_NEAR(a(0, d), (v(2, d) - v(0, d)) / (2 * h), 1e-5);
    }
  }
}

// A linear fit's acceleration is zero between knots; it used to abort (derivative above degree).
TEST(Trajectory, DerivativesAboveTheDegreeAreZero) {
  basis::MultiresolutionBasis basis(1, 2, 3);
  basis.AddWavelet(2, 1);
  Eigen::MatrixXd c(basis.num_active(), 1);
  for (int i = 0; i < c.rows(); ++i) c(i, 0) = 0.3 * i * i;
  const BasisTrajectory trajectory(basis, c, {"q"}, 0.0, 2.0);
  const std::vector<double> times = {0.1, 0.7, 1.3, 1.9};
  const Eigen::MatrixXd v = trajectory.Evaluate(times, 1);
  EXPECT_GT(v.cwiseAbs().maxCoeff(), 0.1);
  EXPECT_EQ(trajectory.Evaluate(times, 2), Eigen::MatrixXd::Zero(4, 1));
}

TEST(Trajectory, SamplesInterpolateWithContinuousDerivatives) {
  std::vector<double> times;
  Eigen::MatrixXd samples(30, 1);
  for (int i = 0; i < 30; ++i) {
    times.push_back(0.1 * i + 0.01 * (i % 3));  // non-uniform
    samples(i, 0) = std::sin(times.back());
  }
  const SampledTrajectory trajectory(times, samples, {"x"});
  const Eigen::MatrixXd at_samples = trajectory.Evaluate(times, 0);
  EXPECT_LT((at_samples - samples).cwiseAbs().maxCoeff(), 1e-12);
  // Velocity and acceleration are continuous at an interior knot.
  const double t = times[10], h = 1e-9;
  for (int derivative : {1, 2}) {
    const Eigen::MatrixXd sides = trajectory.Evaluate({t - h, t + h}, derivative);
    EXPECT_NEAR(sides(0, 0), sides(1, 0), 1e-6) << derivative;
  }
  // A smooth function is reproduced well between samples (natural spline of sin).
  EXPECT_NEAR(trajectory.Evaluate({1.234}, 0)(0, 0), std::sin(1.234), 1e-4);
  EXPECT_NEAR(trajectory.Evaluate({1.234}, 1)(0, 0), std::cos(1.234), 1e-3);
}

TEST(Trajectory, JsonRoundTripReproducesEvaluation) {
  std::mt19937 rng(9);
  const auto owner = RandomBasisTrajectory(&rng);
  const Trajectory& trajectory = *owner;
  const std::string path = ::testing::TempDir() + "coefficients.json";
  std::string error;
  ASSERT_TRUE(WriteTrajectoryJson(trajectory, path, &error)) << error;
  std::shared_ptr<const Trajectory> read;
  ASSERT_TRUE(ReadTrajectoryJson(path, &read, &error)) << error;
  ASSERT_NE(dynamic_cast<const BasisTrajectory*>(read.get()), nullptr);
  const std::vector<double> times = {1.5, 2.0, 3.3, 5.5};
  for (int d = 0; d <= 2; ++d) {
    EXPECT_LT((trajectory.Evaluate(times, d) - read->Evaluate(times, d)).cwiseAbs().maxCoeff(), 1e-12);
  }
  EXPECT_EQ(read->dof_names(), trajectory.dof_names());

  const SampledTrajectory sampled({0, 0.5, 1.0}, Eigen::MatrixXd::Identity(3, 3), {"a", "b", "c"});
  ASSERT_TRUE(WriteTrajectoryJson(sampled, path, &error)) << error;
  ASSERT_TRUE(ReadTrajectoryJson(path, &read, &error)) << error;
  ASSERT_NE(dynamic_cast<const SampledTrajectory*>(read.get()), nullptr);
  EXPECT_LT((sampled.Evaluate({0.25, 0.7}, 1) - read->Evaluate({0.25, 0.7}, 1)).cwiseAbs().maxCoeff(), 1e-15);
}

// Two random basis trajectories over [0, 4] and [3, 7], blended over [3.2, 3.9].
BlendedTrajectory TwoWindows(std::mt19937* rng) {
  auto a = RandomBasisTrajectory(rng, 0.0, 4.0);
  auto b = RandomBasisTrajectory(rng, 3.0, 4.0);
  return BlendedTrajectory({a, b}, {{3.2, 3.9}});
}

TEST(Trajectory, WindowsAreEachWindowOutsideTheBlendAndC2Across) {
  std::mt19937 rng(11);
  const BlendedTrajectory stitched = TwoWindows(&rng);
  const Trajectory& a = *stitched.windows()[0];
  const Trajectory& b = *stitched.windows()[1];
  EXPECT_DOUBLE_EQ(stitched.start_time(), 0.0);
  EXPECT_DOUBLE_EQ(stitched.duration(), 7.0);
  for (int d = 0; d <= 2; ++d) {
    const std::vector<double> before = {0.0, 1.3, 3.1, 3.2}, after = {3.9, 5.0, 7.0};
    EXPECT_LT((stitched.Evaluate(before, d) - a.Evaluate(before, d)).cwiseAbs().maxCoeff(), 1e-12) << d;
    EXPECT_LT((stitched.Evaluate(after, d) - b.Evaluate(after, d)).cwiseAbs().maxCoeff(), 1e-12) << d;
  }
  // At both ends of the blend q, q', q'' have no jump, although the windows themselves differ
  // there by O(1): a plain switch from one window to the other would jump.
  const double h = 1e-7;
  for (double seam : {3.2, 3.9}) {
    for (int d = 0; d <= 2; ++d) {
      const Eigen::MatrixXd sides = stitched.Evaluate({seam - h, seam + h}, d);
      const double windows_differ = (a.Evaluate({seam}, d) - b.Evaluate({seam}, d)).cwiseAbs().maxCoeff();
      EXPECT_GT(windows_differ, 0.05) << seam << " " << d;
      EXPECT_LT((sides.row(1) - sides.row(0)).cwiseAbs().maxCoeff(), 1e-4 * windows_differ) << seam << " " << d;
    }
  }
  // Inside the blend, the derivatives are the time derivatives of the blended value.
  for (double t : {3.3, 3.55, 3.8}) {
    const Eigen::MatrixXd q = stitched.Evaluate({t - 1e-5, t + 1e-5}, 0);
    const Eigen::MatrixXd v = stitched.Evaluate({t - 1e-5, t, t + 1e-5}, 1);
    const Eigen::MatrixXd acc = stitched.Evaluate({t}, 2);
    for (int d = 0; d < 2; ++d) {
      EXPECT_NEAR(v(1, d), (q(1, d) - q(0, d)) / 2e-5, 1e-5);
      EXPECT_NEAR(acc(0, d), (v(2, d) - v(0, d)) / 2e-5, 1e-4);
    }
  }
}

TEST(Trajectory, WindowsJsonRoundTripReproducesEvaluation) {
  std::mt19937 rng(12);
  const BlendedTrajectory stitched = TwoWindows(&rng);
  const std::string path = ::testing::TempDir() + "coefficients_windows.json";
  std::string error;
  ASSERT_TRUE(WriteTrajectoryJson(stitched, path, &error)) << error;
  std::shared_ptr<const Trajectory> read;
  ASSERT_TRUE(ReadTrajectoryJson(path, &read, &error)) << error;
  const auto* blended = dynamic_cast<const BlendedTrajectory*>(read.get());
  ASSERT_NE(blended, nullptr);
  ASSERT_EQ(blended->windows().size(), 2u);
  const std::vector<double> times = {0.5, 3.25, 3.5, 3.85, 6.0};
  for (int d = 0; d <= 2; ++d) {
    EXPECT_LT((stitched.Evaluate(times, d) - read->Evaluate(times, d)).cwiseAbs().maxCoeff(), 1e-12);
  }
  // A blend outside the windows' overlap is rejected with the file's name.
  nlohmann::json json = nlohmann::json::parse(std::ifstream(path));
  ASSERT_DOUBLE_EQ(json["blends_s"][0][1].get<double>(), 3.9);
  json["blends_s"][0][1] = 4.5;
  ASSERT_TRUE(io::WriteFileAtomically(path, json.dump(), &error)) << error;
  EXPECT_FALSE(ReadTrajectoryJson(path, &read, &error));
  EXPECT_NE(error.find(path), std::string::npos) << error;
  EXPECT_NE(error.find("blend"), std::string::npos) << error;
}

TEST(Trajectory, ReadJsonRejectsBadFilesWithTheirName) {
  const std::string path = ::testing::TempDir() + "bad.json";
  std::string error;
  std::shared_ptr<const Trajectory> read;
  ASSERT_TRUE(io::WriteFileAtomically(path, "{\"format\": 3", &error));
  EXPECT_FALSE(ReadTrajectoryJson(path, &read, &error));
  EXPECT_NE(error.find(path), std::string::npos) << error;
  ASSERT_TRUE(io::WriteFileAtomically(path, "{\"format\": \"other\"}", &error));
  EXPECT_FALSE(ReadTrajectoryJson(path, &read, &error));
  EXPECT_FALSE(ReadTrajectoryJson(path + ".missing", &read, &error));
}

// Integer fields must be JSON integers (converting 1e30 to int is undefined behaviour), and
// each function of the active set is listed once (a repeat would leave another row unset).
TEST(Trajectory, ParseJsonChecksIntegerFieldsAndRepeatedFunctions) {
  std::mt19937 rng(3);
  const std::string path = ::testing::TempDir() + "coefficients_parse.json";
  std::string error;
  ASSERT_TRUE(WriteTrajectoryJson(*RandomBasisTrajectory(&rng), path, &error)) << error;
  std::ifstream in(path);
  const std::string text((std::istreambuf_iterator<char>(in)), std::istreambuf_iterator<char>());
  std::shared_ptr<const Trajectory> from_file, from_text;
  ASSERT_TRUE(ReadTrajectoryJson(path, &from_file, &error)) << error;
  ASSERT_TRUE(ParseTrajectoryJson(text, "c.json", &from_text, &error)) << error;
  const std::vector<double> times = {1.5, 2.7, 5.5};
  EXPECT_EQ((from_file->Evaluate(times, 1) - from_text->Evaluate(times, 1)).cwiseAbs().maxCoeff(), 0);

  const nlohmann::json good = nlohmann::json::parse(text);
  size_t wavelet = 0;
  while (wavelet < good["functions"].size() && good["functions"][wavelet]["type"] != "wavelet")
    ++wavelet;
  ASSERT_LT(wavelet, good["functions"].size());
  auto expect_error = [](const nlohmann::json& json, const std::string& message) {
    std::shared_ptr<const Trajectory> read;
    std::string error;
    EXPECT_FALSE(ParseTrajectoryJson(json.dump(), "c.json", &read, &error)) << message;
    EXPECT_EQ(error, "c.json: " + message);
  };
  nlohmann::json bad = good;
  bad["degree"] = 1e30;
  expect_error(bad, "'degree' must be an integer");
  bad = good;
  bad["max_level"] = 6.0;  // a float, even a whole one
  expect_error(bad, "'max_level' must be an integer");
  bad = good;
  bad["coarse_level"] = -5000000000LL;
  expect_error(bad, "'coarse_level' must be an integer");
  bad = good;
  bad["functions"][wavelet]["level"] = 1e300;
  expect_error(bad, "'level' must be an integer");
  bad = good;
  bad["functions"][0]["index"] = 18446744073709551615ULL;
  expect_error(bad, "'index' must be an integer");
  bad = good;
  bad["functions"][1] = good["functions"][0];
  expect_error(bad, "function 0 of the active set is listed twice");
}

TEST(TrajectoryCsv, RoundTripAndErrors) {
  const std::string path = ::testing::TempDir() + "traj.csv";
  Eigen::MatrixXd values(2, 2);
  values << 0.1, -2e-5, 3, 4;
  std::string error;
  ASSERT_TRUE(WriteTrajectoryCsv(path, {"a", "b"}, {0, 0.5}, values, &error)) << error;
  std::vector<std::string> names;
  std::vector<double> times;
  Eigen::MatrixXd read;
  ASSERT_TRUE(ReadTrajectoryCsv(path, &names, &times, &read, &error)) << error;
  EXPECT_EQ(names, (std::vector<std::string>{"a", "b"}));
  EXPECT_LT((read - values).cwiseAbs().maxCoeff(), 1e-12);
  ASSERT_TRUE(io::WriteFileAtomically(path, "time,a\n0,x\n", &error));
  EXPECT_FALSE(ReadTrajectoryCsv(path, &names, &times, &read, &error));
  EXPECT_NE(error.find(path + ":2:"), std::string::npos) << error;
}

}  // namespace
}  // namespace wavefit::core
