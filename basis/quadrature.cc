#include "basis/quadrature.h"

#include <cmath>

#include "basis/check.h"

namespace wavefit::basis {

void GaussLegendre(int num_points, std::vector<double>* nodes, std::vector<double>* weights) {
  WAVEFIT_BASIS_CHECK(num_points >= 1, "need at least one Gauss-Legendre point");
  WAVEFIT_BASIS_CHECK(nodes != nullptr && weights != nullptr, "null output");
  const int n = num_points;
  nodes->assign(n, 0.0);
  weights->assign(n, 0.0);
  // Newton iteration on P_n from the Chebyshev-like initial guess; roots are symmetric, so only
  // the upper half is computed and mirrored (keeps the rule exactly symmetric).
  for (int i = 0; i < (n + 1) / 2; ++i) {
    double x = std::cos(M_PI * (i + 0.75) / (n + 0.5));
    double dp = 1.0;
    for (int iteration = 0; iteration < 100; ++iteration) {
      double p0 = 1.0;
      double p1 = x;
      for (int k = 2; k <= n; ++k) {
        const double p2 = ((2.0 * k - 1.0) * x * p1 - (k - 1.0) * p0) / k;
        p0 = p1;
        p1 = p2;
      }
      // P_n = p1, P_{n-1} = p0; P_n'(x) = n (x P_n - P_{n-1}) / (x^2 - 1).
      dp = n * (x * p1 - p0) / (x * x - 1.0);
      const double dx = p1 / dp;
      x -= dx;
      if (std::abs(dx) < 1e-16) break;
    }
    // Recompute the derivative at the converged root for the weight.
    double p0 = 1.0;
    double p1 = x;
    for (int k = 2; k <= n; ++k) {
      const double p2 = ((2.0 * k - 1.0) * x * p1 - (k - 1.0) * p0) / k;
      p0 = p1;
      p1 = p2;
    }
    dp = n * (x * p1 - p0) / (x * x - 1.0);
    const double w = 2.0 / ((1.0 - x * x) * dp * dp);
    (*nodes)[n - 1 - i] = x;
    (*nodes)[i] = -x;
    (*weights)[n - 1 - i] = w;
    (*weights)[i] = w;
  }
  if (n % 2 == 1) (*nodes)[n / 2] = 0.0;
}

}  // namespace wavefit::basis
