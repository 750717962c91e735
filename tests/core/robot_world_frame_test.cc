// The robot's world frame: a synthetic capture of the G1 scaled by 1.2, raised so that its floor is
// 0.4 m above the capture's z = 0, fitted with the robot stage; every export (trajectory.csv,
// unitree.csv, motion.npz, coordinates.mot) has the stance feet on z = 0, and --start_at_origin puts
// frame 0's root over the origin facing +x.

#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <fstream>
#include <nlohmann/json.hpp>
#include <sstream>

#include "core/fit/model_files.h"
#include "core/fit/trajectory.h"
#include "core/io/npz_reader.h"
#include "core/io/trc.h"
#include "core/synth/synth.h"
#include "kinematics/collision_shapes.h"
#include "kinematics/forward_kinematics.h"
#include "kinematics/so3.h"
#include "residuals/foot_contact.h"
#include "tests/run_command.h"
#include "tests/test_paths.h"

namespace wavefit::core {
namespace {

using testing::RunWavefit;
using testing::SourcePath;

constexpr double kFloorHeight = 0.4;  // m, of the synthetic capture's floor

class RobotWorldFrame : public ::testing::Test {
 protected:
  static void SetUpTestSuite() {
    dir_ = new std::string(::testing::TempDir() + "robot_world_frame/");
    ModelFiles files;
    files.urdf = SourcePath("configs/robots/unitree_g1/g1_29dof.urdf");
    files.markerset = SourcePath("configs/markersets/g1_cmu41.csv");
    files.scale = 1.2;
    kinematics::Model scaled;
    std::string error;
    ASSERT_TRUE(LoadModel(files, &scaled, nullptr, &error)) << error;
    SynthOptions options;
    options.duration_s = 2;
    options.rate_hz = 50;
    options.amplitude = 0.1;
    options.bandwidth_hz = 0.5;
    options.fast_movements = 0;
    SynthCapture capture;
    ASSERT_TRUE(SynthesizeCapture(scaled, options, &capture, &error)) << error;
    // The synthetic robot hangs from its pelvis; its feet's lowest level over the clip is the
    // floor, moved to kFloorHeight.
    double lowest = 1e9;
    for (const Eigen::Vector3d& p : capture.markers.positions) lowest = std::min(lowest, p.z());
    for (Eigen::Vector3d& p : capture.markers.positions) p.z() += kFloorHeight - lowest;
    ASSERT_TRUE(WriteSynthCapture(*dir_, scaled, capture, &error)) << error;
  }
  static void TearDownTestSuite() { delete dir_; }

  static std::string Fit(const std::string& name, const std::string& extra) {
    const std::string out = *dir_ + name;
    const auto result = RunWavefit(
        "fit --model=configs/robots/unitree_g1/g1_29dof.urdf --markerset=configs/markersets/g1_cmu41.csv "
        "--scale=1.2 --foot_contact=auto --self_collision=soft --rate=50 "
        "--export=unitree_csv,mjlab_npz,opensim_mot --markers=" + *dir_ + "markers.trc --out=" + out + " " + extra,
        SourcePath(""));
    EXPECT_EQ(result.exit_code, 0) << result.output;
    return out;
  }

  static std::string* dir_;
};
std::string* RobotWorldFrame::dir_ = nullptr;

std::vector<std::vector<double>> ReadRows(const std::string& path, char separator, int skip_lines) {
  std::ifstream in(path);
  std::string line;
  std::vector<std::vector<double>> rows;
  for (int i = 0; std::getline(in, line); ++i) {
    if (i < skip_lines || line.empty()) continue;
    std::stringstream fields(line);
    std::vector<double> row;
    for (std::string field; std::getline(fields, field, separator);) row.push_back(std::stod(field));
    rows.push_back(row);
  }
  return rows;
}

// The lowest contact height of each foot at each output sample, from body poses X_WB(sample, body).
struct Feet {
  kinematics::Model robot;
  std::vector<residuals::Foot> feet;
};

Feet LoadFeet() {
  Feet f;
  ModelFiles files;
  files.urdf = SourcePath("configs/robots/unitree_g1/g1_29dof.urdf");
  std::string error;
  EXPECT_TRUE(LoadModel(files, &f.robot, nullptr, &error)) << error;
  std::vector<kinematics::CollisionShape> shapes;
  EXPECT_TRUE(kinematics::LoadCollisionShapes(files.urdf, f.robot, &shapes, &error)) << error;
  EXPECT_TRUE(residuals::FindFeet(f.robot, shapes, {"left_ankle_roll_link", "right_ankle_roll_link"}, &f.feet, &error))
      << error;
  return f;
}

// The stance samples' foot heights: within a few mm of z = 0 (median), none deep below it.
void ExpectStanceFeetOnTheFloor(const std::string& what, const Feet& f, const nlohmann::json& stances,
                                const std::function<Eigen::Isometry3d(int sample, int body)>& X_WB, int samples) {
  std::vector<double> heights;
  for (const auto& stance : stances) {
    for (size_t i = 0; i < f.feet.size(); ++i) {
      if (f.feet[i].link != stance["foot"].get<std::string>()) continue;
      const int first = static_cast<int>(std::ceil(stance["start_s"].get<double>() * 50 - 1e-6));
      const int last = static_cast<int>(std::floor(stance["end_s"].get<double>() * 50 + 1e-6));
      for (int k = std::max(first, 0); k <= std::min(last, samples - 1); ++k) {
        heights.push_back(residuals::LowestContactHeight(f.feet[i], X_WB(k, f.feet[i].body), Eigen::Vector3d::UnitZ()));
      }
    }
  }
  ASSERT_GT(heights.size(), 10u) << what;
  std::sort(heights.begin(), heights.end());
  EXPECT_NEAR(heights[heights.size() / 2], 0.0, 0.005) << what;
  EXPECT_GT(heights.front(), -0.010) << what;
}

std::function<Eigen::Isometry3d(int, int)> PosesOf(const kinematics::Model& robot, const std::vector<Eigen::VectorXd>& q) {
  auto poses = std::make_shared<std::vector<std::vector<Eigen::Isometry3d>>>();
  kinematics::ModelData data(robot);
  for (const Eigen::VectorXd& row : q) {
    kinematics::ForwardKinematics(robot, row, &data);
    poses->push_back(data.X_WB);
  }
  return [poses](int sample, int body) { return (*poses)[sample][body]; };
}

TEST_F(RobotWorldFrame, EveryExportHasTheStanceFeetOnZeroHeight) {
  const std::string out = Fit("floor", "");
  std::ifstream report_file(out + "/report.json");
  const nlohmann::json report = nlohmann::json::parse(report_file, nullptr, false);
  ASSERT_TRUE(report.contains("robot_stage"));
  EXPECT_NEAR(report["robot_stage"]["world"]["capture_ground_m"].get<double>(), kFloorHeight, 0.05);
  const nlohmann::json& stances = report["physics"]["stances"];
  ASSERT_FALSE(stances.empty());
  const Feet f = LoadFeet();
  const int dofs = f.robot.num_dofs();

  std::vector<Eigen::VectorXd> q;
  for (const auto& row : ReadRows(out + "/trajectory.csv", ',', 1)) {
    q.push_back(Eigen::Map<const Eigen::VectorXd>(row.data() + 1, dofs));
  }
  ExpectStanceFeetOnTheFloor("trajectory.csv", f, stances, PosesOf(f.robot, q), q.size());

  q.clear();  // unitree.csv: root xyz, quaternion xyzw, joints
  for (const auto& row : ReadRows(out + "/unitree.csv", ',', 0)) {
    Eigen::VectorXd c(dofs);
    const Eigen::Quaterniond quat(row[6], row[3], row[4], row[5]);
    c.head<3>() = kinematics::LogSO3(quat.normalized().toRotationMatrix());
    c.segment<3>(3) = Eigen::Vector3d(row[0], row[1], row[2]);
    c.tail(dofs - 6) = Eigen::Map<const Eigen::VectorXd>(row.data() + 7, dofs - 6);
    q.push_back(c);
  }
  ExpectStanceFeetOnTheFloor("unitree.csv", f, stances, PosesOf(f.robot, q), q.size());

  q.clear();  // coordinates.mot: time, then every DOF, angles in degrees
  for (const auto& row : ReadRows(out + "/coordinates.mot", '\t', 8)) {
    Eigen::VectorXd c = Eigen::Map<const Eigen::VectorXd>(row.data() + 1, dofs) * (M_PI / 180);
    c.segment<3>(3) *= 180 / M_PI;
    q.push_back(c);
  }
  ExpectStanceFeetOnTheFloor("coordinates.mot", f, stances, PosesOf(f.robot, q), q.size());

  std::vector<io::NpyArray> arrays;  // motion.npz: the body poses themselves
  std::string error;
  ASSERT_TRUE(io::ReadNpz(out + "/motion.npz", &arrays, &error)) << error;
  std::vector<double> pos, quat;
  std::vector<std::string> names;
  ASSERT_TRUE(io::NpyToDoubles(*io::FindNpyArray(arrays, "body_pos_w"), &pos, &error)) << error;
  ASSERT_TRUE(io::NpyToDoubles(*io::FindNpyArray(arrays, "body_quat_w"), &quat, &error)) << error;
  ASSERT_TRUE(io::NpyToStrings(*io::FindNpyArray(arrays, "body_names"), &names, &error)) << error;
  const int bodies = static_cast<int>(names.size());
  ExpectStanceFeetOnTheFloor("motion.npz", f, stances, [&](int k, int body) {
    const int column = static_cast<int>(std::find(names.begin(), names.end(), f.robot.body(body).name) - names.begin());
    const size_t at = static_cast<size_t>(k) * bodies + column;
    Eigen::Isometry3d X = Eigen::Isometry3d::Identity();
    X.translation() = Eigen::Vector3d(pos[3 * at], pos[3 * at + 1], pos[3 * at + 2]);
    X.linear() = Eigen::Quaterniond(quat[4 * at], quat[4 * at + 1], quat[4 * at + 2], quat[4 * at + 3])
                     .normalized().toRotationMatrix();
    return X;
  }, static_cast<int>(pos.size() / (3 * bodies)));
  // The first fit's outputs stay in the capture's frame.
  EXPECT_TRUE(testing::FileExists(out + "/first_stage/trajectory.csv"));
}

TEST_F(RobotWorldFrame, StartAtOriginPutsTheFirstRootOverTheOriginFacingX) {
  const std::string out = Fit("origin", "--start_at_origin");
  const auto rows = ReadRows(out + "/trajectory.csv", ',', 1);
  ASSERT_FALSE(rows.empty());
  const std::vector<double>& first = rows.front();
  EXPECT_NEAR(first[4], 0.0, 0.01);  // base_x, m
  EXPECT_NEAR(first[5], 0.0, 0.01);  // base_y
  const Eigen::Vector3d x = kinematics::ExpSO3(Eigen::Vector3d(first[1], first[2], first[3])) * Eigen::Vector3d::UnitX();
  EXPECT_NEAR(std::atan2(x.y(), x.x()), 0.0, 2 * M_PI / 180);
}

}  // namespace
}  // namespace wavefit::core
