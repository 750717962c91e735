#include "basis/quadrature.h"

#include <gtest/gtest.h>

#include <cmath>
#include <vector>

namespace wavefit::basis {
namespace {

TEST(GaussLegendre, IntegratesMonomialsUpToDegreeTwoNMinusOneExactly) {
  for (int n = 1; n <= 12; ++n) {
    std::vector<double> x;
    std::vector<double> w;
    GaussLegendre(n, &x, &w);
    ASSERT_EQ(static_cast<int>(x.size()), n);
    for (int p = 0; p <= 2 * n - 1; ++p) {
      double sum = 0.0;
      for (int i = 0; i < n; ++i) sum += w[i] * std::pow(x[i], p);
      const double exact = p % 2 == 1 ? 0.0 : 2.0 / (p + 1);
      EXPECT_NEAR(sum, exact, 1e-14) << "n=" << n << " p=" << p;
    }
    // Degree 2n is not integrated exactly: the rule has exactly the advertised order.
    double sum = 0.0;
    for (int i = 0; i < n; ++i) sum += w[i] * std::pow(x[i], 2 * n);
    EXPECT_GT(std::abs(sum - 2.0 / (2 * n + 1)), 1e-12) << "n=" << n;
  }
}

TEST(GaussLegendre, NodesAscendingInsideAndSymmetric) {
  for (int n = 1; n <= 12; ++n) {
    std::vector<double> x;
    std::vector<double> w;
    GaussLegendre(n, &x, &w);
    for (int i = 0; i < n; ++i) {
      EXPECT_GT(x[i], -1.0);
      EXPECT_LT(x[i], 1.0);
      EXPECT_GT(w[i], 0.0);
      EXPECT_EQ(x[i], -x[n - 1 - i]);
      EXPECT_EQ(w[i], w[n - 1 - i]);
      if (i > 0) {
        EXPECT_LT(x[i - 1], x[i]);
      }
    }
  }
}

}  // namespace
}  // namespace wavefit::basis
