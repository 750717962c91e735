#pragma once

// Endpoint-interpolating B-splines V^j(m) on [0, 1] (Ude, Atkeson & Riley 2000, §3.1, eq. 6–8):
// evaluation with derivatives, the refinement matrix P^j and Gram matrices.
//
// Conventions used throughout wavefit::basis:
//  - The parameter t is normalised to [0, 1]; derivatives are d^r/dt^r in that parameter (a
//    caller working in seconds over a clip of duration T multiplies the r-th derivative by T^-r).
//  - Level j has 2^j uniform knot intervals and NumBSplines(m, j) = 2^j + m functions, indexed
//    0 .. 2^j + m - 1 from left to right; function i is supported on [knot_i, knot_{i+m+1}].
//  - Supported ranges: kMinDegree <= m <= kMaxDegree, 0 <= j <= kMaxLevel. Out-of-range
//    arguments are programmer errors (abort); validate user input with IsValidDegree/IsValidLevel.

#include <Eigen/Core>
#include <Eigen/SparseCore>
#include <vector>

namespace wavefit::basis {

constexpr int kMinDegree = 1;
constexpr int kMaxDegree = 5;
constexpr int kMaxLevel = 14;

inline bool IsValidDegree(int degree) { return degree >= kMinDegree && degree <= kMaxDegree; }
inline bool IsValidLevel(int level) { return level >= 0 && level <= kMaxLevel; }

/// 2^level + degree: the number of B-splines in V^level(degree).
int NumBSplines(int degree, int level);

/// The knot sequence of eq. (6) divided by 2^level: degree + 1 zeros, 1/2^j, ..., 1 - 1/2^j,
/// degree + 1 ones. Size 2^level + 2 * degree + 1.
std::vector<double> Knots(int degree, int level);

/// Values and derivatives of the degree + 1 B-splines that can be nonzero at one t.
struct BSplineValues {
  int first = 0;           ///< Index of the first of the degree + 1 functions.
  Eigen::MatrixXd values;  ///< (max_derivative + 1) x (degree + 1); entry (d, k) is the d-th
                           ///< derivative of function first + k at t.
};

/// Values and derivatives up to `max_derivative` (0 <= max_derivative <= degree) of the nonzero
/// B-splines of V^level(degree) at t in [0, 1]. Exact (Cox–de Boor, NURBS Book A2.3), including
/// t = 1 where the last function equals 1. On a knot the right-hand limit is used (left-hand at
/// t = 1), so derivatives of order `degree` are piecewise constant and right-continuous.
/// `out->values` is resized only when its shape changes. Cost O(degree^2), no allocation after the
/// first call with a given shape.
void EvaluateBSplines(int degree, int level, double t, int max_derivative, BSplineValues* out);

/// As EvaluateBSplines into a caller-owned row-major buffer `values` of at least
/// (max_derivative + 1) * (kMaxDegree + 1) doubles: values[d * (kMaxDegree + 1) + k]. Returns the
/// index of the first function. For hot loops (no Eigen allocation).
int EvaluateBSplinesRaw(int degree, int level, double t, int max_derivative, double* values);

/// P^j of eq. (8): NumBSplines(j + 1) x NumBSplines(j); column i holds the coefficients of
/// phi^j_i in V^{j+1}, so phi^j = (phi^{j+1}) P^j. Computed exactly by knot insertion (blossoming,
/// the Oslo algorithm). Banded with at most degree + 2 nonzeros per column; every row sums to 1.
Eigen::SparseMatrix<double> RefinementMatrix(int degree, int level);

/// Gram matrix of the `derivative`-th derivatives (0 <= derivative <= degree) of V^level(degree):
/// G_ab = integral over [0, 1] of phi_a^(r)(t) phi_b^(r)(t) dt. Exact up to rounding:
/// Gauss–Legendre with degree - r + 1 points per knot interval. Symmetric, bandwidth degree.
Eigen::SparseMatrix<double> GramMatrix(int degree, int level, int derivative = 0);

}  // namespace wavefit::basis
