#pragma once

// What a candidate wavelet would buy before the loop pays for it (paper §3.3's refinement, made
// cost-aware): the Gauss-Newton linearisation of the marker cost at the current trajectory,
//
//   C(q + psi_a(t) d) ~ C(q) + g_a^T d + 1/2 d^T H_a d,
//   g_a = sum_k psi_a(s_k) J_k^T W e_k,   H_a = sum_k psi_a(s_k)^2 J_k^T W J_k,
//
// over the frames k the wavelet psi_a spans (J_k the marker Jacobians at q(t_k), e_k the marker
// residuals, W the weights), minimised over the wavelet's own coefficients d (one per DOF):
// gain_a = 1/2 g_a^T H_a^-1 g_a. The other functions are held fixed and the prior is left out,
// so this is what the candidate buys alone, an upper estimate of its share in a solve. Units:
// the cost's (1/2 weighted squared metres).

#include <Eigen/Core>
#include <vector>

#include "basis/multiresolution_basis.h"
#include "core/fit/observations.h"
#include "kinematics/model.h"

namespace wavefit::core::internal {

struct CandidateGain {
  basis::FunctionId id;
  double predicted = 0;  ///< gain_a above.
};

struct WaveletGains {
  double cost = 0;  ///< The marker cost 1/2 sum |W e|^2 over every frame at q.
  std::vector<CandidateGain> candidates;
};

/// @param q poses at the frames (frames x DOFs), the current trajectory.
/// @param frame_s the frames' times normalised to [0, 1].
/// @param candidates inactive wavelets of `basis`.
WaveletGains PredictWaveletGains(const kinematics::Model& model,
                                 const Observations& observations,
                                 const Eigen::MatrixXd& q,
                                 const std::vector<double>& frame_s,
                                 const basis::MultiresolutionBasis& basis,
                                 const std::vector<basis::FunctionId>& candidates);

}  // namespace wavefit::core::internal
