#include "residuals/foot_contact.h"

#include <gtest/gtest.h>

#include <random>

#include "kinematics/forward_kinematics.h"
#include "tests/residuals/numeric_jacobian.h"
#include "tests/residuals/test_model.h"

namespace wavefit::residuals {
namespace {

class FootContactTest : public testing::TreeKinematicsTest {
 protected:
  void SetUp() override { SetUpTree({{2, 1}, {3, 5}}, {0.0, 0.27, 0.7, 1.0}, 1); }
};

TEST_F(FootContactTest, StanceJacobianMatchesNumericDiffAtRandomStates) {
  std::mt19937 rng(161);
  std::uniform_real_distribution<double> u(-0.2, 0.2);
  for (int state = 0; state < 20; ++state) {
    Randomize(&rng);
    const int frame = state % cache_->num_frames();
    const int body = state % model_.num_bodies();
    ContactPoint point{Eigen::Vector3d(u(rng), u(rng), u(rng)), 0.005};
    // Up along z, then y (OpenSim's captures), then an arbitrary direction.
    const Eigen::Vector3d up = state < 7    ? Eigen::Vector3d::UnitZ()
                               : state < 14 ? Eigen::Vector3d::UnitY()
                                            : Eigen::Vector3d(u(rng), u(rng), 1).normalized();
    double anchor[2] = {u(rng), u(rng)};
    double ground[1] = {u(rng)};
    std::vector<double*> blocks;
    auto cost = FootContactResidual::Create(cache_.get(),
                                            layout_.get(),
                                            frame,
                                            body,
                                            point,
                                            up,
                                            FootContactResidual::Kind::kStance,
                                            3.0,
                                            7.0,
                                            anchor,
                                            Eigen::Vector2d(0.01 * state, -0.02),
                                            ground,
                                            &blocks);
    ASSERT_EQ(cost->num_residuals(), 3);
    testing::ExpectJacobianMatchesNumeric(
        *cost, blocks, [this](bool j) { cache_->Update(j); }, 1e-6, 1e-6, "state " + std::to_string(state));
  }
}

TEST_F(FootContactTest, FloorJacobianMatchesNumericDiffAtRandomStates) {
  std::mt19937 rng(162);
  std::uniform_real_distribution<double> u(-0.2, 0.2);
  int active = 0;
  for (int state = 0; state < 20; ++state) {
    Randomize(&rng);
    cache_->Update(false);
    const int frame = state % cache_->num_frames();
    const int body = state % model_.num_bodies();
    ContactPoint point{Eigen::Vector3d(u(rng), u(rng), u(rng)), 0.01};
    // Half the states below the ground (the hinge active), half above; never at the kink.
    const double z = (cache_->data(frame).X_WB[body] * point.p_BP).z() - point.radius;
    double ground[1] = {z + (state % 2 == 0 ? 0.05 : -0.05)};
    std::vector<double*> blocks;
    auto cost = FootContactResidual::Create(cache_.get(),
                                            layout_.get(),
                                            frame,
                                            body,
                                            point,
                                            Eigen::Vector3d::UnitZ(),
                                            FootContactResidual::Kind::kAboveGround,
                                            0,
                                            50.0,
                                            nullptr,
                                            Eigen::Vector2d::Zero(),
                                            ground,
                                            &blocks);
    ASSERT_EQ(cost->num_residuals(), 1);
    double r = 0;
    cache_->Update(false);
    ASSERT_TRUE(cost->Evaluate(blocks.data(), &r, nullptr));
    if (state % 2 == 0) {
      EXPECT_NEAR(r, -std::sqrt(50.0) * 0.05, 1e-12);
      ++active;
    } else {
      EXPECT_EQ(r, 0.0);
    }
    testing::ExpectJacobianMatchesNumeric(
        *cost, blocks, [this](bool j) { cache_->Update(j); }, 1e-6, 1e-6, "state " + std::to_string(state));
  }
  EXPECT_EQ(active, 10);
}

TEST_F(FootContactTest, StanceResidualIsTheOffsetFromAnchorAndGround) {
  std::mt19937 rng(5);
  Randomize(&rng);
  cache_->Update(false);
  const int body = model_.FindBody("tip");
  ContactPoint point{Eigen::Vector3d(0.02, -0.01, 0.03), 0.005};
  double anchor[2] = {0.3, -0.2};
  double ground[1] = {-0.1};
  std::vector<double*> blocks;
  auto cost = FootContactResidual::Create(cache_.get(),
                                          layout_.get(),
                                          1,
                                          body,
                                          point,
                                          Eigen::Vector3d::UnitZ(),
                                          FootContactResidual::Kind::kStance,
                                          4.0,
                                          9.0,
                                          anchor,
                                          Eigen::Vector2d(0.05, 0.01),
                                          ground,
                                          &blocks);
  Eigen::Vector3d r;
  ASSERT_TRUE(cost->Evaluate(blocks.data(), r.data(), nullptr));
  const Eigen::Vector3d p = cache_->data(1).X_WB[body] * point.p_BP;
  const Eigen::Matrix3d U = UpFrame(Eigen::Vector3d::UnitZ());
  EXPECT_NEAR(r[0], 2 * (U.row(0).dot(p) - 0.3 - 0.05), 1e-14);
  EXPECT_NEAR(r[1], 2 * (U.row(1).dot(p) + 0.2 - 0.01), 1e-14);
  EXPECT_NEAR(r[2], 3 * (p.z() - 0.005 + 0.1), 1e-14);
  EXPECT_NEAR(std::abs(U.determinant()), 1, 1e-14);
  EXPECT_NEAR((U * U.transpose() - Eigen::Matrix3d::Identity()).norm(), 0, 1e-14);
}

TEST(FindFeet, TakesTheSpheresOfAFootElseProjectsItsMarkersToTheSole) {
  kinematics::Model model;
  std::string error;
  ASSERT_TRUE(testing::MakeTestModel(&model, &error)) << error;
  const int tip = model.FindBody("tip");
  std::vector<kinematics::CollisionShape> shapes(2);
  for (int i = 0; i < 2; ++i) {
    shapes[i].body = tip;
    shapes[i].type = kinematics::ShapeType::kSphere;
    shapes[i].radius = 0.005;
    shapes[i].X_BS.translation() = Eigen::Vector3d(0.1 * i, 0, -0.03);
  }
  // A sphere on a body with children (a torso's) marks no foot.
  shapes.push_back(shapes[0]);
  shapes.back().body = model.FindBody("slider");
  std::vector<Foot> feet;
  ASSERT_TRUE(FindFeet(model, shapes, {}, &feet, &error)) << error;
  ASSERT_EQ(feet.size(), 1u);
  EXPECT_EQ(feet[0].body, tip);
  ASSERT_EQ(feet[0].points.size(), 2u);
  EXPECT_DOUBLE_EQ(feet[0].points[1].p_BP.x(), 0.1);
  EXPECT_EQ(feet[0].markers.size(), 2u) << "T1, T2";

  // A heel marker names the foot; without spheres its markers are brought down to one sole plane.
  ASSERT_TRUE(kinematics::AddMarker("LHEE", "lower", Eigen::Vector3d(-0.05, 0, -0.3), 1, &model, &error));
  ASSERT_TRUE(kinematics::AddMarker("LTOE", "lower", Eigen::Vector3d(0.1, 0, -0.27), 1, &model, &error));
  ASSERT_TRUE(FindFeet(model, shapes, {}, &feet, &error)) << error;
  ASSERT_EQ(feet.size(), 1u);
  const int lower = model.FindBody("lower");
  EXPECT_EQ(feet[0].body, lower);
  ASSERT_EQ(feet[0].points.size(), 4u) << "L1, L2, LHEE, LTOE";
  const Eigen::Isometry3d& X_RB = model.body(lower).X_RB;
  double lowest = 1e9;
  for (int m : feet[0].markers) lowest = std::min(lowest, (X_RB * model.markers()[m].p_BM).z());
  for (const ContactPoint& p : feet[0].points) EXPECT_NEAR((X_RB * p.p_BP).z(), lowest - 0.01, 1e-12);

  EXPECT_FALSE(FindFeet(model, {}, {"no_such_link"}, &feet, &error));
  EXPECT_NE(error.find("no_such_link"), std::string::npos) << error;
}

TEST(EstimateGroundHeight, IsALowQuantileOfTheStanceHeightsNotTheMinimum) {
  Foot foot;
  foot.body = 0;
  foot.points = {{Eigen::Vector3d::Zero(), 0.0}};
  std::vector<std::vector<StanceInterval>> stances = {{{0, 99}}};
  // Heights 0.00 .. 0.99 cm along y over the stance, one outlier 50 cm below; z varies freely.
  auto X = [](int frame, int) {
    Eigen::Isometry3d X_WB = Eigen::Isometry3d::Identity();
    X_WB.translation() = Eigen::Vector3d(0.01 * frame, frame == 7 ? -0.5 : 0.0001 * frame, -0.02 * frame);
    return X_WB;
  };
  const double g = EstimateGroundHeight({foot}, stances, X, Eigen::Vector3d::UnitY());
  EXPECT_GT(g, 0.0005);
  EXPECT_LT(g, 0.0012);
  EXPECT_TRUE(std::isnan(EstimateGroundHeight({foot}, {{}}, X, Eigen::Vector3d::UnitY())));
}

TEST(HeldStanceFrames, AreTheFramesWhereAPointIsNearTheFootsLowestWhateverItsHeight) {
  // A 20 cm foot, heel sphere at x = -0.05, toe sphere at x = 0.15 (radius 1 cm), pitched about y
  // through the heel so that the heel rises from frame 10 on (push-off: rotation about the toe),
  // the whole foot 12 cm above z = 0 (a fit started centimetres off the ground estimate).
  Foot foot;
  foot.body = 0;
  foot.points = {{Eigen::Vector3d(-0.05, 0, 0), 0.01}, {Eigen::Vector3d(0.15, 0, 0), 0.01}};
  auto X = [](int frame) {
    const double pitch = frame < 10 ? 0.0 : 0.05 * (frame - 9);  // rad, heel up
    Eigen::Isometry3d X_WB = Eigen::Isometry3d::Identity();
    X_WB.linear() = Eigen::AngleAxisd(pitch, Eigen::Vector3d::UnitY()).toRotationMatrix();
    // Keep the toe sphere's centre at (0.15, 0, 0.12): rotate about it.
    X_WB.translation() = Eigen::Vector3d(0.15, 0, 0.12) - X_WB.linear() * Eigen::Vector3d(0.15, 0, 0);
    return X_WB;
  };
  const StanceInterval stance{2, 19};
  const Eigen::Vector3d up = Eigen::Vector3d::UnitZ();
  // The heel's height over the toe is 0.2 sin(pitch): within 3.5 cm at pitch 0.15 (frame 12,
  // 3.0 cm), not at 0.2 (4.0 cm).
  std::vector<int> heel_expected, toe_expected;
  for (int k = 2; k <= 19; ++k) {
    toe_expected.push_back(k);
    if (k <= 12) heel_expected.push_back(k);
  }
  EXPECT_EQ(HeldStanceFrames(foot, foot.points[0], stance, 30, X, up, 0.035), heel_expected);
  EXPECT_EQ(HeldStanceFrames(foot, foot.points[1], stance, 30, X, up, 0.035), toe_expected);
  // The stance is clipped to the frames there are.
  EXPECT_EQ(HeldStanceFrames(foot, foot.points[1], stance, 5, X, up, 0.035), std::vector<int>({2, 3, 4}));
}

TEST(WorldUp, IsTheAxisNearestTheRootsMeanVertical) {
  EXPECT_EQ(WorldUp({}), Eigen::Vector3d::UnitZ());
  // A performer in a Y-up capture, leaning and turning about y.
  std::vector<Eigen::Matrix3d> R;
  for (int k = 0; k < 20; ++k) {
    R.push_back((Eigen::AngleAxisd(0.3 * k, Eigen::Vector3d::UnitY()) *
                 Eigen::AngleAxisd(0.2, Eigen::Vector3d::UnitZ()) *
                 Eigen::AngleAxisd(-M_PI / 2, Eigen::Vector3d::UnitX()))
                    .toRotationMatrix());
  }
  EXPECT_EQ(WorldUp(R), Eigen::Vector3d::UnitY());
}

TEST(FootContactOptions, RejectsNegativeWeightsAndBadDetection) {
  FootContactOptions options;
  std::string error;
  EXPECT_TRUE(options.IsValid(&error)) << error;
  options.slide_weight = -1;
  EXPECT_FALSE(options.IsValid(&error));
  options.slide_weight = 1;
  options.detection.exit_height = options.detection.enter_height / 2;
  EXPECT_FALSE(options.IsValid(&error));
  EXPECT_NE(error.find("exit_height"), std::string::npos) << error;
}

}  // namespace
}  // namespace wavefit::residuals
