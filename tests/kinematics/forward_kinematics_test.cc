#include "kinematics/forward_kinematics.h"

#include <gtest/gtest.h>
#include <urdf_parser/urdf_parser.h>

#include <Eigen/Geometry>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <filesystem>
#include <map>
#include <random>
#include <thread>

#include "core/fit/model_files.h"
#include "kinematics/so3.h"
#include "kinematics/urdf_loader.h"
#include "tests/test_paths.h"

namespace wavefit::kinematics {
namespace {

using wavefit::testing::FileExists;
using wavefit::testing::SharedDataPath;
using wavefit::testing::SourcePath;

const char* kRobots[] = {"urdf/unitree_g1/g1_29dof.urdf",
                         "urdf/unitree_h1/h1.urdf",
                         "urdf/pal_talos/talos_reduced.urdf",
                         "urdf/bd_atlas/atlas_minimal_contact.urdf"};

const char kPerformer[] = "configs/models/performer.urdf";

// Random configuration: joints inside their limits (or +-pi), base rotation of norm up to 3,
// base position within a metre.
Eigen::VectorXd RandomConfiguration(const Model& model, std::mt19937* rng, double max_angle = 3.0) {
  std::uniform_real_distribution<double> unit(-1.0, 1.0);
  std::normal_distribution<double> normal(0.0, 1.0);
  Eigen::VectorXd q(model.num_dofs());
  Eigen::Vector3d axis(normal(*rng), normal(*rng), normal(*rng));
  q.head<3>() = axis.normalized() * (0.5 * (unit(*rng) + 1.0) * max_angle);
  for (int i = 3; i < 6; ++i) q[i] = unit(*rng);
  for (int d = 6; d < model.num_dofs(); ++d) {
    const JointLimits& l = model.dof_limits(d);
    if (l.has_position) {
      q[d] = l.lower + 0.5 * (unit(*rng) + 1.0) * (l.upper - l.lower);
    } else {
      q[d] = M_PI * unit(*rng);
    }
  }
  return q;
}

// Three markers on every body (one at the origin, two at random offsets) unless it has some.
void AddMarkersEverywhere(Model* model, std::mt19937* rng) {
  if (model->num_markers() > 0) return;
  std::uniform_real_distribution<double> offset(-0.2, 0.2);
  std::string error;
  for (const Body& body : model->bodies()) {
    for (int k = 0; k < 3; ++k) {
      Eigen::Vector3d p = Eigen::Vector3d::Zero();
      if (k > 0) p << offset(*rng), offset(*rng), offset(*rng);
      ASSERT_TRUE(AddMarker(body.name + "_m" + std::to_string(k), body.name, p, 1.0, model, &error))
          << error;
    }
  }
}

// The models under test: the four robots (when the shared data is present) and the shipped
// performer model with each shipped marker set (when present).
struct TestModel {
  std::string label;
  std::string urdf;
  std::string markerset;  // may be empty
};

std::vector<TestModel> AvailableModels() {
  std::vector<TestModel> models;
  for (const char* robot : kRobots) {
    if (FileExists(SharedDataPath(robot))) models.push_back({robot, SharedDataPath(robot), ""});
  }
  const std::string performer = SourcePath(kPerformer);
  if (FileExists(performer)) {
    models.push_back({kPerformer, performer, ""});
    const std::string sets = SourcePath("configs/markersets");
    if (FileExists(sets)) {
      // Every shipped marker set on the model it is written for, by its file-name prefix.
      const std::pair<std::string, std::string> kOwners[] = {
          {"performer_", kPerformer},
          {"g1_", "configs/robots/unitree_g1/g1_29dof.urdf"},
          {"h1_", "configs/robots/unitree_h1/h1.urdf"}};
      for (const auto& entry : std::filesystem::directory_iterator(sets)) {
        if (entry.path().extension() != ".csv") continue;
        const std::string name = entry.path().filename().string();
        bool owned = false;
        for (const auto& [prefix, urdf] : kOwners) {
          if (name.rfind(prefix, 0) != 0) continue;
          models.push_back({name, SourcePath(urdf), entry.path().string()});
          owned = true;
        }
        EXPECT_TRUE(owned) << "no model known for marker set " << name << " (add it to kOwners)";
      }
    }
  }
  return models;
}

bool LoadTestModel(const TestModel& test_model, Model* model, std::string* error) {
  if (!LoadUrdf(test_model.urdf, model, error)) return false;
  if (!test_model.markerset.empty() && !core::LoadMarkerSet(test_model.markerset, model, error)) {
    return false;
  }
  return true;
}

// ---- Independent reference: compose the URDF transforms link by link through urdfdom's own
// tree, X_RC = X_RP T_origin Rot(axis, theta) (or Trans(axis theta)), fixed joints included.
Eigen::Isometry3d PoseOf(const urdf::Pose& pose) {
  Eigen::Isometry3d X = Eigen::Isometry3d::Identity();
  double x, y, z, w;
  pose.rotation.getQuaternion(x, y, z, w);
  X.linear() = Eigen::Quaterniond(w, x, y, z).normalized().toRotationMatrix();
  X.translation() << pose.position.x, pose.position.y, pose.position.z;
  return X;
}

void ReferenceLinkPoses(const urdf::Link& link,
                        const Eigen::Isometry3d& X_WL,
                        const Model& model,
                        const Eigen::VectorXd& q,
                        std::map<std::string, Eigen::Isometry3d>* poses) {
  (*poses)[link.name] = X_WL;
  for (size_t i = 0; i < link.child_joints.size(); ++i) {
    const urdf::Joint& joint = *link.child_joints[i];
    Eigen::Isometry3d motion = Eigen::Isometry3d::Identity();
    Eigen::Vector3d axis(joint.axis.x, joint.axis.y, joint.axis.z);
    if (joint.type != urdf::Joint::FIXED) {
      const double theta = q[model.FindDof(joint.name)];
      axis.normalize();
      if (joint.type == urdf::Joint::PRISMATIC) {
        motion.translation() = theta * axis;
      } else {
        motion.linear() = Eigen::AngleAxisd(theta, axis).toRotationMatrix();
      }
    }
    ReferenceLinkPoses(*link.child_links[i],
                       X_WL * PoseOf(joint.parent_to_joint_origin_transform) * motion,
                       model,
                       q,
                       poses);
  }
}

std::map<std::string, Eigen::Isometry3d> ReferencePoses(const urdf::ModelInterface& urdf,
                                                        const Model& model,
                                                        const Eigen::VectorXd& q) {
  Eigen::Isometry3d X_WR = Eigen::Isometry3d::Identity();
  const Eigen::Vector3d r = q.head<3>();
  if (r.norm() > 0) X_WR.linear() = Eigen::AngleAxisd(r.norm(), r.normalized()).toRotationMatrix();
  X_WR.translation() = q.segment<3>(3);
  std::map<std::string, Eigen::Isometry3d> poses;
  ReferenceLinkPoses(*urdf.getRoot(), X_WR, model, q, &poses);
  return poses;
}

TEST(ForwardKinematics, MatchesIndependentUrdfCompositionAtRandomConfigurations) {
  const std::vector<TestModel> models = AvailableModels();
  if (models.empty())
    GTEST_SKIP()
        << "shared data not found (../shared/data beside the checkout) and no configs/ model";
  std::mt19937 rng(42);
  for (const TestModel& test_model : models) {
    if (!test_model.markerset.empty()) continue;
    SCOPED_TRACE(test_model.label);
    Model model;
    std::string error;
    ASSERT_TRUE(LoadTestModel(test_model, &model, &error)) << error;
    urdf::ModelInterfaceSharedPtr urdf = urdf::parseURDFFile(test_model.urdf);
    ASSERT_NE(urdf, nullptr);
    ModelData data(model);
    double max_error = 0;
    int links_checked = 0;
    for (int trial = 0; trial < 20; ++trial) {
      const Eigen::VectorXd q = RandomConfiguration(model, &rng);
      ForwardKinematics(model, q, &data);
      for (const auto& [link, X_WL_expected] : ReferencePoses(*urdf, model, q)) {
        const LinkFrame* frame = model.FindLink(link);
        ASSERT_NE(frame, nullptr) << link;
        const Eigen::Isometry3d X_WL = data.X_WB[frame->body] * frame->X_BL;
        max_error =
            std::max(max_error, (X_WL.matrix() - X_WL_expected.matrix()).cwiseAbs().maxCoeff());
        ++links_checked;
      }
    }
    EXPECT_LT(max_error, 1e-12) << links_checked << " link poses";
    std::printf("[ INFO     ] %s: %d link poses, max |X_WL - reference| %.2e\n",
                test_model.label.c_str(),
                links_checked,
                max_error);
  }
}

// Eq. (1) literally: g(r, d) exp(theta_1 xi_1) ... exp(theta_n xi_n) X_RB(0) with root-frame
// twists, along the path from the root to each body.
Eigen::Isometry3d ExpTwist(const Eigen::Matrix<double, 6, 1>& xi, double theta) {
  const Eigen::Vector3d v = xi.head<3>(), w = xi.tail<3>();
  Eigen::Isometry3d X = Eigen::Isometry3d::Identity();
  if (w.norm() < 1e-15) {
    X.translation() = v * theta;
    return X;
  }
  const Eigen::Matrix3d R = ExpSO3(w * theta);
  X.linear() = R;
  X.translation() = (Eigen::Matrix3d::Identity() - R) * w.cross(v) + w * w.dot(v) * theta;
  return X;
}

TEST(ForwardKinematics, EqualsProductOfExponentialsOfRootFrameTwists) {
  std::mt19937 rng(7);
  for (const TestModel& test_model : AvailableModels()) {
    if (!test_model.markerset.empty()) continue;
    SCOPED_TRACE(test_model.label);
    Model model;
    std::string error;
    ASSERT_TRUE(LoadTestModel(test_model, &model, &error)) << error;
    ModelData data(model);
    for (int trial = 0; trial < 5; ++trial) {
      const Eigen::VectorXd q = RandomConfiguration(model, &rng);
      ForwardKinematics(model, q, &data);
      for (int b = 0; b < model.num_bodies(); ++b) {
        std::vector<int> path;
        for (int c = b; c > 0; c = model.body(c).parent)
          path.insert(path.begin(), model.body(c).joint);
        Eigen::Isometry3d X = BasePose(q.head<3>(), q.segment<3>(3));
        for (int j : path) X = X * ExpTwist(model.joint(j).xi, q[model.joint(j).dof]);
        X = X * model.body(b).X_RB;
        EXPECT_LT((X.matrix() - data.X_WB[b].matrix()).cwiseAbs().maxCoeff(), 1e-11)
            << model.body(b).name;
      }
    }
  }
}

// Central differences of p_WM over every DOF; columns outside marker_dofs must be zero.
double MaxJacobianError(const Model& model,
                        const Eigen::VectorXd& q,
                        ModelData* data,
                        double* max_outside) {
  ForwardKinematics(model, q, data);
  MarkerJacobians(model, q, data);
  const double h = 1e-6;
  std::vector<Eigen::MatrixXd> J_numeric(model.num_markers(),
                                         Eigen::MatrixXd::Zero(3, model.num_dofs()));
  std::vector<Eigen::Vector3d> plus, minus;
  for (int d = 0; d < model.num_dofs(); ++d) {
    Eigen::VectorXd q_plus = q, q_minus = q;
    q_plus[d] += h;
    q_minus[d] -= h;
    MarkerPositions(model, q_plus, &plus);
    MarkerPositions(model, q_minus, &minus);
    for (int k = 0; k < model.num_markers(); ++k)
      J_numeric[k].col(d) = (plus[k] - minus[k]) / (2 * h);
  }
  double max_error = 0;
  *max_outside = 0;
  for (int k = 0; k < model.num_markers(); ++k) {
    const std::vector<int>& dofs = model.marker_dofs(k);
    EXPECT_EQ(data->J_pWM_q[k].cols(), static_cast<int>(dofs.size()));
    Eigen::MatrixXd J_dense = Eigen::MatrixXd::Zero(3, model.num_dofs());
    for (size_t c = 0; c < dofs.size(); ++c) J_dense.col(dofs[c]) = data->J_pWM_q[k].col(c);
    for (int d = 0; d < model.num_dofs(); ++d) {
      const double e = (J_dense.col(d) - J_numeric[k].col(d)).cwiseAbs().maxCoeff();
      if (std::find(dofs.begin(), dofs.end(), d) == dofs.end()) {
        *max_outside = std::max(*max_outside, J_numeric[k].col(d).cwiseAbs().maxCoeff());
      }
      max_error = std::max(max_error, e);
    }
  }
  return max_error;
}

TEST(MarkerJacobians, MatchNumericDiffAtRandomStatesAndSpecialRotations) {
  const std::vector<TestModel> models = AvailableModels();
  if (models.empty())
    GTEST_SKIP()
        << "shared data not found (../shared/data beside the checkout) and no configs/ model";
  for (const TestModel& test_model : models) {
    SCOPED_TRACE(test_model.label);
    std::mt19937 rng(2024);
    Model model;
    std::string error;
    ASSERT_TRUE(LoadTestModel(test_model, &model, &error)) << error;
    AddMarkersEverywhere(&model, &rng);
    ASSERT_GT(model.num_markers(), 0);
    ModelData data(model);
    double worst = 0, worst_outside = 0;
    std::vector<Eigen::VectorXd> states;
    for (int trial = 0; trial < 20; ++trial) states.push_back(RandomConfiguration(model, &rng));
    for (double angle : {0.0, 1e-9, 3.1}) {
      Eigen::VectorXd q = RandomConfiguration(model, &rng);
      q.head<3>() = angle * Eigen::Vector3d(0.36, -0.48, 0.8);
      states.push_back(q);
    }
    for (const Eigen::VectorXd& q : states) {
      double outside = 0;
      worst = std::max(worst, MaxJacobianError(model, q, &data, &outside));
      worst_outside = std::max(worst_outside, outside);
    }
    // h = 1e-6: truncation ~h^2, rounding ~1e-16/h per metre.
    EXPECT_LT(worst, 1e-7);
    EXPECT_EQ(worst_outside, 0.0);
    std::printf("[ INFO     ] %s: %d markers, %zu states, max |J - J_fd| %.2e\n",
                test_model.label.c_str(),
                model.num_markers(),
                states.size(),
                worst);
  }
}

const char kPrismaticUrdf[] = R"(<robot name="slider">
  <link name="base"/><link name="carriage"/><link name="arm"/>
  <joint name="slide" type="prismatic"><parent link="base"/><child link="carriage"/>
    <origin xyz="0.1 0.2 0.3" rpy="0.3 -0.2 0.1"/><axis xyz="1 1 0"/>
    <limit lower="-0.5" upper="0.5" effort="10" velocity="1"/></joint>
  <joint name="turn" type="continuous"><parent link="carriage"/><child link="arm"/>
    <origin xyz="0 0 0.4"/><axis xyz="0 -1 0"/></joint>
</robot>)";

TEST(MarkerJacobians, PrismaticAndContinuousJointsMatchNumericDiff) {
  Model model;
  std::string error;
  ASSERT_TRUE(LoadUrdfString(kPrismaticUrdf, "slider.urdf", UrdfOptions(), &model, &error, nullptr))
      << error;
  ASSERT_EQ(model.num_dofs(), 8);
  ASSERT_TRUE(AddMarker("tip", "arm", Eigen::Vector3d(0.3, 0.1, -0.2), 1.0, &model, &error))
      << error;
  ASSERT_TRUE(AddMarker("c", "carriage", Eigen::Vector3d(0.0, 0.1, 0.0), 1.0, &model, &error))
      << error;
  std::mt19937 rng(5);
  ModelData data(model);
  for (int trial = 0; trial < 20; ++trial) {
    double outside = 0;
    EXPECT_LT(MaxJacobianError(model, RandomConfiguration(model, &rng), &data, &outside), 1e-8);
    EXPECT_EQ(outside, 0.0);
  }
}

// A point on each body, not a marker: its Jacobian against central differences of the body pose.
TEST(PointJacobian, MatchesNumericDiffOnEveryBodyAtRandomStates) {
  const std::vector<TestModel> models = AvailableModels();
  if (models.empty()) GTEST_SKIP() << "shared data not found (../shared/data beside the checkout) and no configs/ model";
  const TestModel& test_model = models.front();
  Model model;
  std::string error;
  ASSERT_TRUE(LoadTestModel(test_model, &model, &error)) << error;
  std::mt19937 rng(77);
  std::uniform_real_distribution<double> u(-0.2, 0.2);
  ModelData data(model), moved(model);
  double worst = 0;
  for (int trial = 0; trial < 20; ++trial) {
    const Eigen::VectorXd q = RandomConfiguration(model, &rng);
    const int body = trial % model.num_bodies();
    const Eigen::Vector3d p_BP(u(rng), u(rng), u(rng));
    ForwardKinematics(model, q, &data);
    const std::vector<int> dofs = BodyDofs(model, body);
    Eigen::Matrix<double, 3, Eigen::Dynamic> J;
    PointJacobian(model, data, q, data.X_WB[body] * p_BP, dofs, &J);
    ASSERT_EQ(J.cols(), static_cast<int>(dofs.size()));
    const double h = 1e-6;
    for (int d = 0; d < model.num_dofs(); ++d) {
      Eigen::VectorXd q_plus = q, q_minus = q;
      q_plus[d] += h;
      q_minus[d] -= h;
      ForwardKinematics(model, q_plus, &moved);
      const Eigen::Vector3d plus = moved.X_WB[body] * p_BP;
      ForwardKinematics(model, q_minus, &moved);
      const Eigen::Vector3d numeric = (plus - moved.X_WB[body] * p_BP) / (2 * h);
      const auto at = std::find(dofs.begin(), dofs.end(), d);
      const Eigen::Vector3d analytic = at == dofs.end() ? Eigen::Vector3d::Zero() : Eigen::Vector3d(J.col(at - dofs.begin()));
      worst = std::max(worst, (analytic - numeric).cwiseAbs().maxCoeff());
    }
  }
  EXPECT_LT(worst, 1e-7) << test_model.label;
}

TEST(ForwardKinematics, MarkerPositionsEqualsForwardKinematics) {
  const std::string path = SharedDataPath(kRobots[0]);
  WAVEFIT_REQUIRE_SHARED_DATA(path);
  Model model;
  std::string error;
  ASSERT_TRUE(LoadUrdf(path, &model, &error)) << error;
  std::mt19937 rng(11);
  AddMarkersEverywhere(&model, &rng);
  ModelData data(model);
  std::vector<Eigen::Vector3d> p_WM;
  for (int trial = 0; trial < 10; ++trial) {
    const Eigen::VectorXd q = RandomConfiguration(model, &rng);
    ForwardKinematics(model, q, &data);
    MarkerPositions(model, q, &p_WM);
    ASSERT_EQ(p_WM.size(), data.p_WM.size());
    for (size_t k = 0; k < p_WM.size(); ++k) EXPECT_EQ(p_WM[k], data.p_WM[k]);
  }
}

TEST(ForwardKinematics, ZeroConfigurationGivesHomePoses) {
  const std::string path = SharedDataPath(kRobots[3]);
  WAVEFIT_REQUIRE_SHARED_DATA(path);
  Model model;
  std::string error;
  ASSERT_TRUE(LoadUrdf(path, &model, &error)) << error;
  ModelData data(model);
  ForwardKinematics(model, Eigen::VectorXd::Zero(model.num_dofs()), &data);
  for (int b = 0; b < model.num_bodies(); ++b) {
    EXPECT_LT((data.X_WB[b].matrix() - model.body(b).X_RB.matrix()).norm(), 1e-14);
  }
}

TEST(ForwardKinematics, ThreadsWithTheirOwnDataAgreeWithOneThread) {
  const std::string path = SharedDataPath(kRobots[0]);
  WAVEFIT_REQUIRE_SHARED_DATA(path);
  Model model;
  std::string error;
  ASSERT_TRUE(LoadUrdf(path, &model, &error)) << error;
  std::mt19937 rng(13);
  AddMarkersEverywhere(&model, &rng);
  std::vector<Eigen::VectorXd> qs;
  for (int i = 0; i < 200; ++i) qs.push_back(RandomConfiguration(model, &rng));
  auto run = [&](int begin, int end, std::vector<Eigen::MatrixXd>* out) {
    ModelData data(model);
    for (int i = begin; i < end; ++i) {
      ForwardKinematics(model, qs[i], &data);
      MarkerJacobians(model, qs[i], &data);
      (*out)[i] = data.J_pWM_q.back();
    }
  };
  const Model& const_model = model;
  (void)const_model;
  std::vector<Eigen::MatrixXd> serial(qs.size()), parallel(qs.size());
  run(0, static_cast<int>(qs.size()), &serial);
  std::vector<std::thread> threads;
  for (int t = 0; t < 4; ++t) threads.emplace_back(run, t * 50, (t + 1) * 50, &parallel);
  for (std::thread& thread : threads) thread.join();
  for (size_t i = 0; i < qs.size(); ++i) EXPECT_EQ(serial[i], parallel[i]);
}

}  // namespace
}  // namespace wavefit::kinematics
