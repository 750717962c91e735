#include "basis/bspline.h"

#include <algorithm>
#include <cmath>

#include "basis/check.h"
#include "basis/quadrature.h"

namespace wavefit::basis {
namespace {

constexpr int kStride = kMaxDegree + 1;

void CheckDegreeLevel(int degree, int level) {
  WAVEFIT_BASIS_CHECK(IsValidDegree(degree), "degree out of range [1, 5]");
  WAVEFIT_BASIS_CHECK(IsValidLevel(level), "level out of range [0, 14]");
}

// Knot i of eq. (6) at this level, without materialising the sequence. Exact: a dyadic rational.
inline double Knot(int degree, int level, int i) {
  const int intervals = 1 << level;
  return std::ldexp(static_cast<double>(std::clamp(i - degree, 0, intervals)), -level);
}

// Index mu of the knot span [knot_mu, knot_mu+1) containing t (the last nonempty span at t = 1).
inline int Span(int degree, int level, double t) {
  const int intervals = 1 << level;
  const int interval = static_cast<int>(std::floor(std::ldexp(t, level)));
  return degree + std::clamp(interval, 0, intervals - 1);
}

}  // namespace

int NumBSplines(int degree, int level) {
  CheckDegreeLevel(degree, level);
  return (1 << level) + degree;
}

std::vector<double> Knots(int degree, int level) {
  CheckDegreeLevel(degree, level);
  std::vector<double> knots((1 << level) + 2 * degree + 1);
  for (int i = 0; i < static_cast<int>(knots.size()); ++i) knots[i] = Knot(degree, level, i);
  return knots;
}

int EvaluateBSplinesRaw(int degree, int level, double t, int max_derivative, double* values) {
  CheckDegreeLevel(degree, level);
  WAVEFIT_BASIS_CHECK(t >= 0.0 && t <= 1.0, "t must lie in [0, 1]");
  WAVEFIT_BASIS_CHECK(max_derivative >= 0 && max_derivative <= degree,
                      "max_derivative must lie in [0, degree]");
  const int p = degree;
  const int span = Span(degree, level, t);
  // The NURBS Book, algorithm A2.3: ndu holds the basis functions (upper triangle) and the knot
  // differences (lower triangle) of the triangular Cox–de Boor scheme.
  double ndu[kStride][kStride];
  double left[kStride];
  double right[kStride];
  ndu[0][0] = 1.0;
  for (int j = 1; j <= p; ++j) {
    left[j] = t - Knot(degree, level, span + 1 - j);
    right[j] = Knot(degree, level, span + j) - t;
    double saved = 0.0;
    for (int r = 0; r < j; ++r) {
      ndu[j][r] = right[r + 1] + left[j - r];
      const double temp = ndu[r][j - 1] / ndu[j][r];
      ndu[r][j] = saved + right[r + 1] * temp;
      saved = left[j - r] * temp;
    }
    ndu[j][j] = saved;
  }
  for (int j = 0; j <= p; ++j) values[j] = ndu[j][p];
  double a[2][kStride];
  for (int r = 0; r <= p; ++r) {
    int s1 = 0;
    int s2 = 1;
    a[0][0] = 1.0;
    for (int k = 1; k <= max_derivative; ++k) {
      double d = 0.0;
      const int rk = r - k;
      const int pk = p - k;
      if (r >= k) {
        a[s2][0] = a[s1][0] / ndu[pk + 1][rk];
        d = a[s2][0] * ndu[rk][pk];
      }
      const int j1 = rk >= -1 ? 1 : -rk;
      const int j2 = (r - 1 <= pk) ? k - 1 : p - r;
      for (int j = j1; j <= j2; ++j) {
        a[s2][j] = (a[s1][j] - a[s1][j - 1]) / ndu[pk + 1][rk + j];
        d += a[s2][j] * ndu[rk + j][pk];
      }
      if (r <= pk) {
        a[s2][k] = -a[s1][k - 1] / ndu[pk + 1][r];
        d += a[s2][k] * ndu[r][pk];
      }
      values[k * kStride + r] = d;
      std::swap(s1, s2);
    }
  }
  double factor = p;
  for (int k = 1; k <= max_derivative; ++k) {
    for (int j = 0; j <= p; ++j) values[k * kStride + j] *= factor;
    factor *= p - k;
  }
  return span - p;
}

void EvaluateBSplines(int degree, int level, double t, int max_derivative, BSplineValues* out) {
  WAVEFIT_BASIS_CHECK(out != nullptr, "null output");
  double raw[kStride * kStride];
  out->first = EvaluateBSplinesRaw(degree, level, t, max_derivative, raw);
  out->values.resize(max_derivative + 1, degree + 1);
  for (int d = 0; d <= max_derivative; ++d) {
    for (int k = 0; k <= degree; ++k) out->values(d, k) = raw[d * kStride + k];
  }
}

Eigen::SparseMatrix<double> RefinementMatrix(int degree, int level) {
  CheckDegreeLevel(degree, level);
  WAVEFIT_BASIS_CHECK(level < kMaxLevel, "RefinementMatrix needs level + 1 <= 14");
  const int m = degree;
  const int fine_level = level + 1;
  const int num_fine = NumBSplines(m, fine_level);
  const int num_coarse = NumBSplines(m, level);
  std::vector<Eigen::Triplet<double>> triplets;
  triplets.reserve(static_cast<size_t>(num_fine) * (m + 1));
  // Row k: the coefficient of the fine B-spline k in each coarse B-spline is the blossom of the
  // coarse spline evaluated at the fine knots t_{k+1}, ..., t_{k+m} (dual functional property).
  // The blossom is evaluated on the polynomial piece of any coarse span under the support of
  // fine function k, here the one holding its first nonempty fine span.
  for (int k = 0; k < num_fine; ++k) {
    int l = k;
    while (Knot(m, fine_level, l) >= Knot(m, fine_level, l + 1)) ++l;
    const int mu = Span(m, level, Knot(m, fine_level, l));
    // d[r - (mu - m)] is the coefficient vector (over the m + 1 coarse functions mu - m .. mu)
    // of the de Boor point r; starts as the identity.
    double d[kStride][kStride] = {};
    for (int r = 0; r <= m; ++r) d[r][r] = 1.0;
    for (int p = 1; p <= m; ++p) {
      const double x = Knot(m, fine_level, k + p);
      for (int r = mu; r >= mu - m + p; --r) {
        const double u_r = Knot(m, level, r);
        const double alpha = (x - u_r) / (Knot(m, level, r + m + 1 - p) - u_r);
        const int i = r - (mu - m);
        for (int c = 0; c <= m; ++c) d[i][c] = (1.0 - alpha) * d[i - 1][c] + alpha * d[i][c];
      }
    }
    // Store exactly the structural nonzeros.
    for (int c = 0; c <= m; ++c) {
      const int coarse = mu - m + c;
      // Containment is necessary, not sufficient (end multiplicities): a coefficient that is
      // zero in exact arithmetic comes out as a rounding residue below 1e-15, while every true
      // coefficient is at least 2^-m (checked for m <= 5, levels <= 12).
      if (Knot(m, fine_level, k) >= Knot(m, level, coarse) &&
          Knot(m, fine_level, k + m + 1) <= Knot(m, level, coarse + m + 1) &&
          std::abs(d[m][c]) > 1e-12) {
        triplets.emplace_back(k, coarse, d[m][c]);
      }
    }
  }
  Eigen::SparseMatrix<double> p_matrix(num_fine, num_coarse);
  p_matrix.setFromTriplets(triplets.begin(), triplets.end());
  return p_matrix;
}

Eigen::SparseMatrix<double> GramMatrix(int degree, int level, int derivative) {
  CheckDegreeLevel(degree, level);
  WAVEFIT_BASIS_CHECK(derivative >= 0 && derivative <= degree,
                      "derivative must lie in [0, degree]");
  const int m = degree;
  const int n = NumBSplines(m, level);
  const int intervals = 1 << level;
  // The integrand is a polynomial of degree 2 (m - r) on each knot interval.
  std::vector<double> nodes;
  std::vector<double> weights;
  GaussLegendre(m - derivative + 1, &nodes, &weights);
  const double h = std::ldexp(1.0, -level);
  // Banded accumulation: band[a][b - a + m] for |a - b| <= m.
  std::vector<double> band(static_cast<size_t>(n) * (2 * m + 1), 0.0);
  double raw[kStride * kStride];
  for (int interval = 0; interval < intervals; ++interval) {
    const double a0 = interval * h;
    for (size_t q = 0; q < nodes.size(); ++q) {
      const double t = a0 + 0.5 * h * (nodes[q] + 1.0);
      const double w = 0.5 * h * weights[q];
      const int first = EvaluateBSplinesRaw(m, level, t, derivative, raw);
      const double* row = raw + derivative * kStride;
      for (int i = 0; i <= m; ++i) {
        for (int k = 0; k <= m; ++k) {
          band[static_cast<size_t>(first + i) * (2 * m + 1) + (k - i + m)] += w * (row[i] * row[k]);
        }
      }
    }
  }
  std::vector<Eigen::Triplet<double>> triplets;
  triplets.reserve(band.size());
  for (int a = 0; a < n; ++a) {
    for (int off = -m; off <= m; ++off) {
      const int b = a + off;
      if (b < 0 || b >= n) continue;
      const double value = band[static_cast<size_t>(a) * (2 * m + 1) + (off + m)];
      if (value != 0.0) triplets.emplace_back(a, b, value);
    }
  }
  Eigen::SparseMatrix<double> gram(n, n);
  gram.setFromTriplets(triplets.begin(), triplets.end());
  return gram;
}

}  // namespace wavefit::basis
