#include "basis/bspline.h"

#include <gtest/gtest.h>

#include <Eigen/Dense>
#include <cmath>
#include <random>
#include <vector>

#include "basis/quadrature.h"

namespace wavefit::basis {
namespace {

constexpr int kMaxTestLevel = 8;

// Random t in [0, 1] plus every knot and both ends.
std::vector<double> TestPoints(int level, std::mt19937* rng) {
  std::uniform_real_distribution<double> uniform(0.0, 1.0);
  std::vector<double> t;
  for (int i = 0; i < 50; ++i) t.push_back(uniform(*rng));
  for (int k = 0; k <= (1 << level); k += std::max(1, (1 << level) / 16)) {
    t.push_back(std::ldexp(k, -level));
  }
  t.push_back(0.0);
  t.push_back(1.0);
  return t;
}

// Dense row of all NumBSplines(m, j) values of the r-th derivative at t.
Eigen::VectorXd AllValues(int m, int j, double t, int r) {
  BSplineValues v;
  EvaluateBSplines(m, j, t, r, &v);
  Eigen::VectorXd all = Eigen::VectorXd::Zero(NumBSplines(m, j));
  for (int k = 0; k <= m; ++k) all[v.first + k] = v.values(r, k);
  return all;
}

double Factorial(int n) { return n <= 1 ? 1.0 : n * Factorial(n - 1); }

TEST(BSpline, CountsAndKnotsFollowEquationSix) {
  EXPECT_EQ(NumBSplines(3, 3), 11);  // The paper's initial cubic basis.
  EXPECT_EQ(NumBSplines(3, 6), 67);
  for (int m = 1; m <= 5; ++m) {
    for (int j = 0; j <= kMaxLevel; ++j) {
      const std::vector<double> knots = Knots(m, j);
      ASSERT_EQ(static_cast<int>(knots.size()), NumBSplines(m, j) + m + 1);
      for (int i = 0; i <= m; ++i) {
        EXPECT_EQ(knots[i], 0.0);
        EXPECT_EQ(knots[knots.size() - 1 - i], 1.0);
      }
      for (int i = 1; i < (1 << j); ++i) EXPECT_EQ(knots[m + i], i / std::ldexp(1.0, j));
    }
  }
}

TEST(BSpline, PartitionOfUnityAndDerivativesSumToZero) {
  std::mt19937 rng(1);
  for (int m = 1; m <= 5; ++m) {
    for (int j = 0; j <= kMaxTestLevel; ++j) {
      for (double t : TestPoints(j, &rng)) {
        BSplineValues v;
        EvaluateBSplines(m, j, t, m, &v);
        ASSERT_EQ(v.values.rows(), m + 1);
        ASSERT_EQ(v.values.cols(), m + 1);
        ASSERT_GE(v.first, 0);
        ASSERT_LE(v.first + m, NumBSplines(m, j) - 1);
        EXPECT_NEAR(v.values.row(0).sum(), 1.0, 1e-14) << "m=" << m << " j=" << j << " t=" << t;
        EXPECT_GE(v.values.row(0).minCoeff(), 0.0);
        for (int r = 1; r <= m; ++r) {
          const double scale = std::pow(2.0, j * r) * Factorial(m) * 10;
          EXPECT_NEAR(v.values.row(r).sum(), 0.0, 1e-13 * scale) << "m=" << m << " r=" << r;
        }
      }
    }
  }
}

// Marsden's identity: (x - y)^m = sum_i prod_{k=1..m} (t_{i+k} - y) phi_i(x) for all x, y, so
// every polynomial of degree <= m is reproduced; differentiating in x checks the derivatives.
TEST(BSpline, ReproducesEveryPolynomialOfDegreeAtMostM) {
  std::mt19937 rng(2);
  std::uniform_real_distribution<double> uniform(-0.5, 1.5);
  for (int m = 1; m <= 5; ++m) {
    for (int j = 0; j <= kMaxTestLevel; ++j) {
      const std::vector<double> knots = Knots(m, j);
      const int n = NumBSplines(m, j);
      for (int trial = 0; trial < 3; ++trial) {
        const double y = uniform(rng);
        Eigen::VectorXd c(n);
        for (int i = 0; i < n; ++i) {
          c[i] = 1.0;
          for (int k = 1; k <= m; ++k) c[i] *= knots[i + k] - y;
        }
        for (double x : TestPoints(j, &rng)) {
          for (int r = 0; r <= m; ++r) {
            const double exact = Factorial(m) / Factorial(m - r) * std::pow(x - y, m - r);
            const double value = AllValues(m, j, x, r).dot(c);
            EXPECT_NEAR(value, exact, 1e-11 * std::pow(2.0, j * r) * (1 + std::abs(exact)))
                << "m=" << m << " j=" << j << " r=" << r << " x=" << x << " y=" << y;
          }
        }
      }
    }
  }
}

TEST(BSpline, DerivativesMatchCentralFiniteDifferences) {
  std::mt19937 rng(3);
  std::uniform_real_distribution<double> offset(0.01, 0.99);
  for (int m = 1; m <= 5; ++m) {
    for (int j = 0; j <= kMaxTestLevel; ++j) {
      std::uniform_int_distribution<int> interval(0, (1 << j) - 1);
      const double h = std::ldexp(1e-5, -j);  // Stays inside one knot interval.
      for (int trial = 0; trial < 20; ++trial) {
        const double t = std::ldexp(interval(rng) + offset(rng), -j);
        for (int r = 1; r <= m; ++r) {
          const Eigen::VectorXd exact = AllValues(m, j, t, r);
          const Eigen::VectorXd fd =
              (AllValues(m, j, t + h, r - 1) - AllValues(m, j, t - h, r - 1)) / (2 * h);
          const double scale = 1.0 + exact.cwiseAbs().maxCoeff();
          EXPECT_LT((fd - exact).cwiseAbs().maxCoeff(), 1e-6 * scale)
              << "m=" << m << " j=" << j << " r=" << r << " t=" << t;
        }
      }
    }
  }
}

TEST(BSpline, ExactAtBothEnds) {
  for (int m = 1; m <= 5; ++m) {
    for (int j = 0; j <= kMaxLevel; ++j) {
      const int n = NumBSplines(m, j);
      Eigen::VectorXd at0 = AllValues(m, j, 0.0, 0);
      Eigen::VectorXd at1 = AllValues(m, j, 1.0, 0);
      EXPECT_EQ(at0[0], 1.0);
      EXPECT_EQ(at0.sum(), 1.0);
      EXPECT_EQ(at1[n - 1], 1.0) << "m=" << m << " j=" << j;
      EXPECT_EQ(at1.sum(), 1.0);
      // First derivative at the end: m 2^j (phi_{n-1} - phi_{n-2}) slope of the end segment.
      const Eigen::VectorXd d1 = AllValues(m, j, 1.0, 1);
      const double h = 1.0 / (1 << j);
      EXPECT_NEAR(d1[n - 1], m / h, 1e-9 * m / h);
      EXPECT_NEAR(d1[n - 2], -m / h, 1e-9 * m / h);
    }
  }
}

TEST(BSpline, RefinementIdentityHoldsAtRandomT) {
  std::mt19937 rng(4);
  for (int m = 1; m <= 5; ++m) {
    for (int j = 0; j <= kMaxTestLevel; ++j) {
      const Eigen::SparseMatrix<double> p = RefinementMatrix(m, j);
      ASSERT_EQ(p.rows(), NumBSplines(m, j + 1));
      ASSERT_EQ(p.cols(), NumBSplines(m, j));
      const Eigen::MatrixXd dense(p);
      EXPECT_LT((dense.rowwise().sum().array() - 1.0).abs().maxCoeff(), 1e-14);
      for (int i = 0; i < p.cols(); ++i) EXPECT_LE(p.col(i).nonZeros(), m + 2);
      EXPECT_GE(dense.minCoeff(), 0.0);
      for (double t : TestPoints(j + 1, &rng)) {
        for (int r = 0; r <= m; ++r) {
          const Eigen::VectorXd coarse = AllValues(m, j, t, r);
          const Eigen::VectorXd refined = dense.transpose() * AllValues(m, j + 1, t, r);
          const double scale = std::pow(2.0, (j + 1) * r) * Factorial(m);
          EXPECT_LT((coarse - refined).cwiseAbs().maxCoeff(), 1e-13 * scale)
              << "m=" << m << " j=" << j << " r=" << r << " t=" << t;
        }
      }
    }
  }
}

TEST(BSpline, RefinementOfUniformBSplineIsBinomial) {
  // An interior uniform B-spline is 2^-m sum_k binom(m+1, k) of its half-width translates.
  for (int m = 1; m <= 5; ++m) {
    const int j = 4;
    const Eigen::MatrixXd p(RefinementMatrix(m, j));
    const int i = m + 3;  // Interior coarse function with uniform knots.
    double binom = 1.0;
    for (int k = 0; k <= m + 1; ++k) {
      EXPECT_NEAR(p(2 * i - m + k, i), binom / std::ldexp(1.0, m), 1e-15) << "m=" << m;
      binom = binom * (m + 1 - k) / (k + 1);
    }
  }
}

// Integral of phi_a is (t_{a+m+1} - t_a) / (m + 1), so row a of G sums to it; and for the
// Marsden coefficients of x^m, c^T G_r c = integral of (d^r x^m)^2.
TEST(BSpline, GramMatrixMatchesClosedFormIntegrals) {
  for (int m = 1; m <= 5; ++m) {
    for (int j = 0; j <= kMaxTestLevel; ++j) {
      const std::vector<double> knots = Knots(m, j);
      const int n = NumBSplines(m, j);
      const Eigen::MatrixXd g(GramMatrix(m, j, 0));
      EXPECT_EQ((g - g.transpose()).cwiseAbs().maxCoeff(), 0.0);
      for (int a = 0; a < n; ++a) {
        EXPECT_NEAR(g.row(a).sum(), (knots[a + m + 1] - knots[a]) / (m + 1), 1e-15);
      }
      Eigen::VectorXd c(n);
      for (int i = 0; i < n; ++i) {
        c[i] = 1.0;
        for (int k = 1; k <= m; ++k) c[i] *= knots[i + k];
      }
      for (int r = 0; r <= m; ++r) {
        const Eigen::MatrixXd gr(GramMatrix(m, j, r));
        const double f = Factorial(m) / Factorial(m - r);
        const double exact = f * f / (2 * (m - r) + 1);
        // The quadratic form cancels heavily for high r and j (terms ~ 2^(2jr)); bound the
        // rounding by the size of the terms.
        const double terms = c.cwiseAbs().dot(gr.cwiseAbs() * c.cwiseAbs());
        EXPECT_NEAR(c.dot(gr * c), exact, 1e-12 * exact + 1e-14 * terms)
            << "m=" << m << " j=" << j << " r=" << r;
      }
    }
  }
}

TEST(BSpline, GramMatrixMatchesHighOrderQuadrature) {
  std::vector<double> x;
  std::vector<double> w;
  GaussLegendre(12, &x, &w);
  for (int m = 1; m <= 5; ++m) {
    for (int j = 0; j <= 6; ++j) {
      for (int r = 0; r <= m; ++r) {
        const int n = NumBSplines(m, j);
        Eigen::MatrixXd reference = Eigen::MatrixXd::Zero(n, n);
        const double h = std::ldexp(1.0, -j);
        for (int interval = 0; interval < (1 << j); ++interval) {
          for (size_t q = 0; q < x.size(); ++q) {
            const Eigen::VectorXd v = AllValues(m, j, (interval + 0.5 * (x[q] + 1.0)) * h, r);
            reference += 0.5 * h * w[q] * v * v.transpose();
          }
        }
        const Eigen::MatrixXd g(GramMatrix(m, j, r));
        EXPECT_LT((g - reference).cwiseAbs().maxCoeff(), 1e-12 * reference.cwiseAbs().maxCoeff())
            << "m=" << m << " j=" << j << " r=" << r;
        // Banded: functions more than m apart have disjoint supports.
        for (int a = 0; a < n; ++a) {
          for (int b = 0; b < n; ++b) {
            if (std::abs(a - b) > m) {
              EXPECT_EQ(g(a, b), 0.0);
            }
          }
        }
      }
    }
  }
}

}  // namespace
}  // namespace wavefit::basis
