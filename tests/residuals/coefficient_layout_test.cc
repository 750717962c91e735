#include "residuals/coefficient_layout.h"

#include <gtest/gtest.h>

namespace wavefit::residuals {
namespace {

TEST(CoefficientLayout, MatrixRoundTripAndBlocksFollowChains) {
  CoefficientLayout layout(3, {{0, 1, 2, 3, 4, 5}, {7, 6}, {8}});
  Eigen::MatrixXd c(3, 9);
  for (int i = 0; i < c.size(); ++i) c.data()[i] = i;
  layout.FromMatrix(c);
  EXPECT_EQ(layout.ToMatrix(), c);
  // Block (function 2, chain 1) holds DOFs 7 then 6 of function 2.
  EXPECT_EQ(layout.block(2, 1)[0], c(2, 7));
  EXPECT_EQ(layout.block(2, 1)[1], c(2, 6));
  EXPECT_EQ(layout.block(1, 2)[0], c(1, 8));
}

TEST(CoefficientLayout, CombineIsTheBasisExpansion) {
  CoefficientLayout layout(3, {{0, 2}, {1}});
  Eigen::MatrixXd c(3, 3);
  c << 1, 2, 3, 4, 5, 6, 7, 8, 9;
  layout.FromMatrix(c);
  Eigen::VectorXd q;
  layout.Combine({0, 2}, {0.25, 0.5}, &q);
  EXPECT_TRUE(q.isApprox(Eigen::Vector3d(0.25 * 1 + 0.5 * 7, 0.25 * 2 + 0.5 * 8, 0.25 * 3 + 0.5 * 9)));
}

TEST(CoefficientLayoutDeathTest, RejectsChainsThatDoNotPartition) {
  EXPECT_DEATH(CoefficientLayout(1, {{0, 1}, {1}}), "partition");
}

}  // namespace
}  // namespace wavefit::residuals
