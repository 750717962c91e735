#pragma once

// Semiorthogonal endpoint-interpolating B-spline wavelets W^j(m) with minimal support
// (Stollnitz, DeRose & Salesin, "Wavelets for Computer Graphics"; Ude, Atkeson & Riley 2000,
// §3.1, eq. 8). Wavelet i of level j is psi^j_i = sum_k Q^j(k, i) phi^{j+1}_k.
//
// Construction of Q^j (NumBSplines(j + 1) x 2^j):
//  - every column is a null vector of (P^j)^T G^{j+1}, so psi^j_i is L2-orthogonal to V^j;
//  - column i < 2^j / 2 (and the single column of level 0) is supported on the window of fine
//    coefficients [s_i, e_i) with s_i = max(i, 2 i - m) and e_i the smallest end for which that
//    window admits a null vector: 2m + 2 + i coefficients for the m boundary wavelets at each
//    end, 3m + 2 for interior ones (translates by two fine coefficients), fewer at the lowest
//    levels where both ends interact;
//  - column 2^j - 1 - i is column i reversed (the right half mirrors the left half);
//  - each column is scaled to unit L2 norm of the wavelet function, q^T G^{j+1} q = 1, with the
//    sign making the first nonzero entry of the left-half columns positive (this matches the
//    published cubic vectors [1, -2, 3, -2, 1], [1368, -2064, 1793, -1053, 691, -240, 0] and
//    [1, -124, 1677, -7904, 18482, -24264, 18482, -7904, 1677, -124, 1]).

#include <Eigen/SparseCore>
#include <utility>
#include <vector>

namespace wavefit::basis {

/// Q^j: NumBSplines(degree, level + 1) x 2^level, level <= kMaxLevel - 1. Only the entries inside
/// each column's window are stored. [P^j Q^j] is square and invertible.
Eigen::SparseMatrix<double> WaveletMatrix(int degree, int level);

/// The fine-coefficient window [first, end) of every column of Q^level, as built by
/// WaveletMatrix (the minimal supports).
std::vector<std::pair<int, int>> WaveletWindows(int degree, int level);

}  // namespace wavefit::basis
