#pragma once

#include <vector>

namespace wavefit::basis {

/// Gauss–Legendre rule with `num_points` >= 1 nodes on [-1, 1]: exact for polynomials of degree
/// <= 2 * num_points - 1. Nodes ascending; weights sum to 2. Accurate to about 1e-15.
void GaussLegendre(int num_points, std::vector<double>* nodes, std::vector<double>* weights);

}  // namespace wavefit::basis
