#include "basis/multiresolution_basis.h"

#include <gtest/gtest.h>

#include <Eigen/Dense>
#include <algorithm>
#include <chrono>
#include <cmath>
#include <random>
#include <vector>

#include "basis/bspline.h"
#include "basis/quadrature.h"
#include "basis/wavelet.h"

namespace wavefit::basis {
namespace {

Eigen::VectorXd AllValues(int m, int j, double t, int r) {
  BSplineValues v;
  EvaluateBSplines(m, j, t, r, &v);
  Eigen::VectorXd all = Eigen::VectorXd::Zero(NumBSplines(m, j));
  for (int k = 0; k <= m; ++k) all[v.first + k] = v.values(r, k);
  return all;
}

// Reference: every active function at t straight from its definition (dense, slow).
Eigen::VectorXd ReferenceValues(const MultiresolutionBasis& b, double t, int r) {
  const int m = b.degree();
  const int L = b.coarse_level();
  Eigen::VectorXd values(b.num_active());
  const Eigen::VectorXd coarse = AllValues(m, L, t, r);
  std::vector<Eigen::MatrixXd> q;  // Q^j, dense, for L <= j < K.
  for (int j = L; j < b.max_level(); ++j) q.emplace_back(WaveletMatrix(m, j));
  for (int a = 0; a < b.num_active(); ++a) {
    const FunctionId& id = b.active()[a];
    if (!id.is_wavelet) {
      values[a] = coarse[id.index];
    } else {
      values[a] = std::ldexp(1.0, L - id.level) *
                  q[id.level - L].col(id.index).dot(AllValues(m, id.level + 1, t, r));
    }
  }
  return values;
}

// Adds about `fraction` of the wavelets of every level, at random.
void AddRandomWavelets(MultiresolutionBasis* b, double fraction, std::mt19937* rng) {
  std::bernoulli_distribution coin(fraction);
  for (int j = b->coarse_level(); j < b->max_level(); ++j) {
    for (int i = 0; i < (1 << j); ++i) {
      if (coin(*rng)) b->AddWavelet(j, i);
    }
  }
}

void ExpectSortedAndConsistent(const MultiresolutionBasis& b) {
  const std::vector<FunctionId>& active = b.active();
  ASSERT_EQ(static_cast<int>(active.size()), b.num_active());
  for (int i = 0; i < NumBSplines(b.degree(), b.coarse_level()); ++i) {
    EXPECT_FALSE(active[i].is_wavelet);
    EXPECT_EQ(active[i].index, i);
    EXPECT_EQ(active[i].level, b.coarse_level());
  }
  for (int a = b.num_coarse(); a < b.num_active(); ++a) {
    EXPECT_TRUE(active[a].is_wavelet);
    EXPECT_EQ(b.ActiveIndex(active[a].level, active[a].index), a);
    if (a > b.num_coarse()) {
      const FunctionId& prev = active[a - 1];
      EXPECT_TRUE(prev.level < active[a].level ||
                  (prev.level == active[a].level && prev.index < active[a].index));
    }
  }
}

TEST(MultiresolutionBasis, CountsMatchThePaper) {
  MultiresolutionBasis b(3, 3, 6);
  EXPECT_EQ(b.num_active(), 11);
  EXPECT_EQ(b.num_coarse(), 11);
  EXPECT_EQ(b.num_fine(), 67);
  for (int j = 3; j < 6; ++j) EXPECT_EQ(b.AddLevel(j), 1 << j);
  EXPECT_EQ(b.num_active(), 67);
  ExpectSortedAndConsistent(b);
}

TEST(MultiresolutionBasis, AddAndRemoveKeepTheActiveSetSortedAndIndexed) {
  std::mt19937 rng(11);
  MultiresolutionBasis b(3, 2, 7);
  EXPECT_FALSE(b.AddWavelet(1, 0));  // Below the coarse level.
  EXPECT_FALSE(b.AddWavelet(7, 0));  // At max_level: no wavelets there.
  EXPECT_FALSE(b.AddWavelet(3, 8));  // Index out of range.
  EXPECT_FALSE(b.AddWavelet(3, -1));
  EXPECT_FALSE(b.RemoveWavelet(3, 2));  // Not active.
  EXPECT_EQ(b.ActiveIndex(3, 2), -1);
  EXPECT_EQ(b.ActiveIndex(99, 2), -1);
  EXPECT_TRUE(b.AddWavelet(5, 7));
  EXPECT_TRUE(b.AddWavelet(3, 2));
  EXPECT_FALSE(b.AddWavelet(3, 2));  // Already active.
  EXPECT_TRUE(b.AddWavelet(5, 1));
  EXPECT_EQ(b.ActiveIndex(3, 2), 7);  // After the 2^2 + 3 = 7 coarse B-splines.
  EXPECT_EQ(b.ActiveIndex(5, 1), 8);
  EXPECT_EQ(b.ActiveIndex(5, 7), 9);
  EXPECT_TRUE(b.RemoveWavelet(3, 2));
  EXPECT_EQ(b.ActiveIndex(5, 1), 7);
  EXPECT_EQ(b.ActiveIndex(3, 2), -1);
  // Random adds and removes against a std::set-like reference.
  std::vector<std::pair<int, int>> reference = {{5, 1}, {5, 7}};
  std::uniform_int_distribution<int> level(2, 6);
  for (int step = 0; step < 400; ++step) {
    const int j = level(rng);
    const int i = std::uniform_int_distribution<int>(0, (1 << j) - 1)(rng);
    const auto it = std::lower_bound(reference.begin(), reference.end(), std::make_pair(j, i));
    const bool present = it != reference.end() && *it == std::make_pair(j, i);
    if (step % 3 == 0) {
      EXPECT_EQ(b.RemoveWavelet(j, i), present);
      if (present) reference.erase(it);
    } else {
      EXPECT_EQ(b.AddWavelet(j, i), !present);
      if (!present) reference.insert(it, {j, i});
    }
  }
  ASSERT_EQ(b.num_active(), b.num_coarse() + static_cast<int>(reference.size()));
  for (size_t k = 0; k < reference.size(); ++k) {
    EXPECT_EQ(b.active()[b.num_coarse() + k].level, reference[k].first);
    EXPECT_EQ(b.active()[b.num_coarse() + k].index, reference[k].second);
  }
  ExpectSortedAndConsistent(b);
  const int before = b.num_active();
  const int added = b.AddLevel(4);
  EXPECT_EQ(b.num_active(), before + added);
  EXPECT_EQ(b.AddLevel(4), 0);
  EXPECT_EQ(b.AddLevel(7), 0);
  for (int i = 0; i < 16; ++i) EXPECT_GE(b.ActiveIndex(4, i), 0);
  ExpectSortedAndConsistent(b);
}

TEST(MultiresolutionBasis, EvaluateNonzeroMatchesTheDefinitionAndMissesNothing) {
  std::mt19937 rng(12);
  std::uniform_real_distribution<double> uniform(0.0, 1.0);
  for (int m = 1; m <= 5; ++m) {
    MultiresolutionBasis b(m, 1, 6);
    AddRandomWavelets(&b, 0.5, &rng);
    std::vector<double> times = {0.0, 1.0, 0.5, 0.25, 1.0 / 64};
    for (int k = 0; k < 30; ++k) times.push_back(uniform(rng));
    std::vector<int> indices;
    std::vector<double> values;
    for (double t : times) {
      for (int r = 0; r <= m; ++r) {
        b.EvaluateNonzero(t, r, &indices, &values);
        ASSERT_EQ(indices.size(), values.size());
        EXPECT_TRUE(std::is_sorted(indices.begin(), indices.end()));
        const Eigen::VectorXd reference = ReferenceValues(b, t, r);
        Eigen::VectorXd dense = Eigen::VectorXd::Zero(b.num_active());
        for (size_t k = 0; k < indices.size(); ++k) {
          dense[indices[k]] = values[k];
          const auto [s0, s1] = b.Support(indices[k]);
          EXPECT_LE(s0, t);
          EXPECT_GE(s1, t);
        }
        const double scale = 1.0 + reference.cwiseAbs().maxCoeff();
        EXPECT_LT((dense - reference).cwiseAbs().maxCoeff(), 1e-12 * scale)
            << "m=" << m << " r=" << r << " t=" << t;
      }
    }
  }
}

TEST(MultiresolutionBasis, SupportContainsEveryPointWhereTheFunctionIsNonzero) {
  std::mt19937 rng(13);
  std::uniform_real_distribution<double> uniform(0.0, 1.0);
  for (int m = 1; m <= 5; ++m) {
    MultiresolutionBasis b(m, 2, 5);
    for (int j = 2; j < 5; ++j) b.AddLevel(j);
    for (int k = 0; k < 200; ++k) {
      const double t = uniform(rng);
      const Eigen::VectorXd reference = ReferenceValues(b, t, 0);
      for (int a = 0; a < b.num_active(); ++a) {
        if (std::abs(reference[a]) > 1e-14) {
          const auto [s0, s1] = b.Support(a);
          EXPECT_LE(s0, t) << "m=" << m << " a=" << a;
          EXPECT_GE(s1, t) << "m=" << m << " a=" << a;
        }
      }
    }
    // Wavelet supports in [0, 1], the coarse ones are the B-spline supports.
    for (int a = 0; a < b.num_active(); ++a) {
      const auto [s0, s1] = b.Support(a);
      EXPECT_GE(s0, 0.0);
      EXPECT_LE(s1, 1.0);
      EXPECT_LT(s0, s1);
    }
  }
}

TEST(MultiresolutionBasis, WaveletsCenteredInSelectsByTheSupportCentre) {
  MultiresolutionBasis b(3, 3, 8);
  for (int j = 3; j < 8; ++j) {
    const std::vector<int> all = b.WaveletsCenteredIn(j, 0.0, 1.0);
    EXPECT_EQ(static_cast<int>(all.size()), 1 << j);
    const std::vector<int> some = b.WaveletsCenteredIn(j, 0.3, 0.55);
    EXPECT_FALSE(some.empty());
    MultiresolutionBasis full(3, 3, 8);
    full.AddLevel(j);
    for (int i = 0; i < (1 << j); ++i) {
      const auto [s0, s1] = full.Support(full.ActiveIndex(j, i));
      const double centre = 0.5 * (s0 + s1);
      const bool inside = centre >= 0.3 && centre <= 0.55;
      EXPECT_EQ(std::count(some.begin(), some.end(), i), inside ? 1 : 0) << "j=" << j << " i=" << i;
    }
    // Interior wavelets are centred on the knots of their level: spacing 2^-j.
    const std::vector<int> one = b.WaveletsCenteredIn(j, 0.5 - 1e-9, 0.5 + 1e-9);
    EXPECT_LE(one.size(), 1u);
  }
  EXPECT_TRUE(b.WaveletsCenteredIn(2, 0.0, 1.0).empty());
  EXPECT_TRUE(b.WaveletsCenteredIn(8, 0.0, 1.0).empty());
}

TEST(MultiresolutionBasis, SynthesisReproducesTheActiveCombination) {
  std::mt19937 rng(14);
  std::uniform_real_distribution<double> uniform(0.0, 1.0);
  std::normal_distribution<double> normal;
  for (int m = 1; m <= 5; ++m) {
    MultiresolutionBasis b(m, 2, 7);
    AddRandomWavelets(&b, 0.3, &rng);
    Eigen::MatrixXd x(b.num_active(), 3);
    for (int i = 0; i < x.size(); ++i) x.data()[i] = normal(rng);
    const Eigen::MatrixXd fine = b.Synthesize(x);
    ASSERT_EQ(fine.rows(), b.num_fine());
    const Eigen::MatrixXd via_matrix = Eigen::MatrixXd(b.SynthesisMatrix()) * x;
    EXPECT_LT((fine - via_matrix).cwiseAbs().maxCoeff(), 1e-12);
    std::vector<double> times;
    for (int k = 0; k < 100; ++k) times.push_back(uniform(rng));
    times.push_back(1.0);
    for (int r = 0; r <= std::min(m, 2); ++r) {
      const Eigen::MatrixXd direct = b.Evaluate(times, r) * x;
      for (size_t k = 0; k < times.size(); ++k) {
        const Eigen::RowVectorXd from_fine = AllValues(m, 7, times[k], r).transpose() * fine;
        const double scale = 1.0 + direct.row(k).cwiseAbs().maxCoeff();
        EXPECT_LT((direct.row(k) - from_fine).cwiseAbs().maxCoeff(), 1e-11 * scale)
            << "m=" << m << " r=" << r << " t=" << times[k];
      }
    }
  }
}

TEST(MultiresolutionBasis, AnalysisInvertsSynthesisForTheFullSet) {
  std::mt19937 rng(15);
  std::normal_distribution<double> normal;
  for (int m = 1; m <= 5; ++m) {
    for (int L = 0; L <= 3; ++L) {
      MultiresolutionBasis b(m, L, 8);
      for (int j = L; j < 8; ++j) b.AddLevel(j);
      ASSERT_EQ(b.num_active(), b.num_fine());
      Eigen::MatrixXd x(b.num_active(), 2);
      for (int i = 0; i < x.size(); ++i) x.data()[i] = normal(rng);
      const Eigen::MatrixXd round_trip = b.Analyze(b.Synthesize(x));
      EXPECT_LT((round_trip - x).cwiseAbs().maxCoeff(), 1e-10) << "m=" << m << " L=" << L;
      Eigen::MatrixXd c(b.num_fine(), 2);
      for (int i = 0; i < c.size(); ++i) c.data()[i] = normal(rng);
      EXPECT_LT((b.Synthesize(b.Analyze(c)) - c).cwiseAbs().maxCoeff(), 1e-10);
    }
  }
}

TEST(MultiresolutionBasis, OmegaMatchesIndependentHighOrderQuadrature) {
  std::mt19937 rng(16);
  std::vector<double> x;
  std::vector<double> w;
  GaussLegendre(10, &x, &w);
  for (int m = 1; m <= 5; ++m) {
    MultiresolutionBasis b(m, 2, 6);
    AddRandomWavelets(&b, 0.6, &rng);
    // Quadrature over the finest knot intervals, through Evaluate (not through P, Q or G).
    std::vector<double> times;
    std::vector<double> weights;
    const double h = std::ldexp(1.0, -6);
    for (int interval = 0; interval < 64; ++interval) {
      for (size_t q = 0; q < x.size(); ++q) {
        times.push_back((interval + 0.5 * (x[q] + 1.0)) * h);
        weights.push_back(0.5 * h * w[q]);
      }
    }
    for (int r : {0, 1, 2, 3}) {
      if (r > m) continue;
      const Eigen::MatrixXd e(b.Evaluate(times, r));
      const Eigen::MatrixXd reference =
          e.transpose() *
          Eigen::Map<const Eigen::VectorXd>(weights.data(), weights.size()).asDiagonal() * e;
      const Eigen::SparseMatrix<double> omega = b.Omega(r);
      ASSERT_EQ(omega.rows(), b.num_active());
      ASSERT_EQ(omega.cols(), b.num_active());
      const Eigen::MatrixXd dense(omega);
      EXPECT_LT((dense - reference).cwiseAbs().maxCoeff(), 1e-10 * reference.cwiseAbs().maxCoeff())
          << "m=" << m << " r=" << r;
      // Sparse: functions with disjoint supports have no entry.
      for (int a = 0; a < b.num_active(); ++a) {
        for (int c = 0; c < b.num_active(); ++c) {
          const auto [a0, a1] = b.Support(a);
          const auto [c0, c1] = b.Support(c);
          if (a1 <= c0 || c1 <= a0) {
            EXPECT_EQ(dense(a, c), 0.0);
          }
        }
      }
    }
  }
}

TEST(MultiresolutionBasis, ScaledWaveletsHaveNormTwoToTheLMinusJ) {
  MultiresolutionBasis b(3, 3, 7);
  for (int j = 3; j < 7; ++j) b.AddLevel(j);
  const Eigen::SparseMatrix<double> omega = b.Omega(0);
  for (int a = b.num_coarse(); a < b.num_active(); ++a) {
    const double expected = std::ldexp(1.0, 2 * (3 - b.active()[a].level));
    EXPECT_NEAR(omega.coeff(a, a), expected, 1e-12 * expected);
  }
}

TEST(MultiresolutionBasis, EvaluateNonzeroCostDoesNotGrowWithTheActiveSet) {
  std::mt19937 rng(17);
  std::uniform_real_distribution<double> uniform(0.0, 1.0);
  MultiresolutionBasis b(3, 3, 12);
  for (int j = 3; j < 12; ++j) b.AddLevel(j);
  std::vector<int> indices;
  std::vector<double> values;
  size_t max_returned = 0;
  const auto start = std::chrono::steady_clock::now();
  const int calls = 20000;
  for (int k = 0; k < calls; ++k) {
    b.EvaluateNonzero(uniform(rng), 2, &indices, &values);
    max_returned = std::max(max_returned, indices.size());
  }
  const double seconds =
      std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
  std::printf("EvaluateNonzero, cubic L=3 K=12 (%d active): %.2f us per call, <= %zu returned\n",
              b.num_active(),
              1e6 * seconds / calls,
              max_returned);
  // (m + 1) coarse + at most ceil((3m + 2 + m) / 2) + 1 wavelets per level.
  EXPECT_LE(max_returned, 4u + 9u * (12 - 3));
}

TEST(MultiresolutionBasis, FinestLevelFollowsTheFinestActiveWavelet) {
  MultiresolutionBasis basis(3, 3, 8);
  EXPECT_EQ(basis.finest_level(), 3);
  ASSERT_TRUE(basis.AddWavelet(5, 7));
  EXPECT_EQ(basis.finest_level(), 6);
  ASSERT_TRUE(basis.AddWavelet(3, 0));
  EXPECT_EQ(basis.finest_level(), 6);
  ASSERT_TRUE(basis.RemoveWavelet(5, 7));
  EXPECT_EQ(basis.finest_level(), 4);
}

}  // namespace
}  // namespace wavefit::basis
