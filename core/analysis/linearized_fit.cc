#include "core/analysis/linearized_fit.h"

#include <ceres/ceres.h>

#include <algorithm>
#include <chrono>
#include <functional>
#include <glog/logging.h>
#include <random>
#include <set>

#include "core/fit/basis_problem.h"
#include "core/fit/fit_errors.h"
#include "core/fit/internal/robust_weights.h"

namespace wavefit::core {

struct LinearizedFit::Problem {
  residuals::TermParameters parameters;  // before `basis_problem`, which points to them
  Observations weighted;                 // the reweighted observations, when used
  std::unique_ptr<BasisProblem> basis_problem;
  std::vector<double*> blocks;
  std::vector<ceres::ResidualBlockId> data, prior, fixed;
};

namespace {

struct BlockSpan {
  double* start;
  int size;
};

// The problem's coefficient blocks in storage order (the layout keeps the coefficients in one
// contiguous array, function-major), without the terms' own blocks.
bool CoefficientBlocks(ceres::Problem* problem,
                       const residuals::TermParameters& parameters,
                       int num_coefficients,
                       std::vector<double*>* blocks,
                       std::string* error) {
  std::set<const double*> own;
  for (const auto& [name, values] : parameters.values()) own.insert(values.data());
  std::vector<double*> all;
  problem->GetParameterBlocks(&all);
  std::vector<BlockSpan> spans;
  for (double* block : all) {
    if (own.count(block) == 0) spans.push_back({block, problem->ParameterBlockSize(block)});
  }
  std::sort(spans.begin(), spans.end(), [](const BlockSpan& a, const BlockSpan& b) { return a.start < b.start; });
  int total = 0;
  for (size_t i = 0; i < spans.size(); ++i) {
    if (i > 0 && spans[i].start != spans[i - 1].start + spans[i - 1].size) {
      *error = "linearisation: the coefficient blocks are not contiguous";
      return false;
    }
    total += spans[i].size;
  }
  if (total != num_coefficients) {
    *error = "linearisation: " + std::to_string(total) + " coefficients in the problem, expected " +
             std::to_string(num_coefficients);
    return false;
  }
  blocks->clear();
  for (const BlockSpan& span : spans) blocks->push_back(span.start);
  return true;
}

// J^T J and J^T r of a subset of the residual blocks, columns in `blocks` order.
void Evaluate(ceres::Problem* problem,
              const std::vector<double*>& blocks,
              std::vector<ceres::ResidualBlockId> residuals,
              int num_coefficients,
              Eigen::SparseMatrix<double>* hessian,
              Eigen::VectorXd* gradient,
              double* cost = nullptr) {
  *hessian = Eigen::SparseMatrix<double>(num_coefficients, num_coefficients);
  *gradient = Eigen::VectorXd::Zero(num_coefficients);
  if (residuals.empty()) return;
  ceres::Problem::EvaluateOptions options;
  options.parameter_blocks = blocks;
  options.residual_blocks = std::move(residuals);
  ceres::CRSMatrix crs;
  std::vector<double> g;
  const auto t0 = std::chrono::steady_clock::now();
  double half_squared = 0;
  problem->Evaluate(options, &half_squared, nullptr, &g, &crs);
  if (cost != nullptr) *cost = half_squared;
  const auto t1 = std::chrono::steady_clock::now();
  // J^T J as one dense product per run of rows with the same columns (the rows of a residual
  // block, often of several): the product vectorises, and only its result is scattered. Only
  // the lower triangle is formed (a rank update, half the products).
  using RowBlock = Eigen::Matrix<double, Eigen::Dynamic, Eigen::Dynamic, Eigen::RowMajor>;
  // The runs, [first row, end row), and a bound on their entries (width (width + 1) / 2 each).
  std::vector<std::pair<int, int>> runs;
  size_t bound = 0;
  for (int row = 0; row < crs.num_rows;) {
    const int begin = crs.rows[row];
    const int width = crs.rows[row + 1] - begin;
    int end = row + 1;
    while (end < crs.num_rows && crs.rows[end + 1] - crs.rows[end] == width &&
           std::equal(crs.cols.begin() + begin, crs.cols.begin() + begin + width, crs.cols.begin() + crs.rows[end])) {
      ++end;
    }
    runs.emplace_back(row, end);
    bound += static_cast<size_t>(width) * (width + 1) / 2;
    row = end;
  }
  // The products are scattered as triplets that the sparse assembly sums, unless they outnumber
  // the lower triangle's n (n + 1) / 2 / 4 entries (a triplet takes twice a double's memory and is
  // sorted), as with one residual block per observation (a robust loss on the raw residuals:
  // about 19 M on a 3 s clip, against 0.75 M with compressed frames). Those go to a dense n x n
  // accumulator instead, which the compressed frames do not need: clearing, faulting in and
  // reading out its 60 MB (on a 3 s clip; hundreds on long windows) cost more than their
  // products.
  const size_t triangle = static_cast<size_t>(num_coefficients) * (num_coefficients + 1) / 2;
  const bool dense = bound > triangle / 4;
  std::vector<Eigen::Triplet<double>> entries;
  Eigen::MatrixXd scratch;
  if (dense) scratch.setZero(num_coefficients, num_coefficients);
  else entries.reserve(bound);
  Eigen::MatrixXd product;
  for (const auto& [first, end] : runs) {
    const int begin = crs.rows[first];
    const int width = crs.rows[first + 1] - begin;
    const Eigen::Map<const RowBlock> block(crs.values.data() + begin, end - first, width);
    if (width == 0 || block.isZero(0.0)) continue;  // e.g. the soft limits away from the limits
    const int* cols = crs.cols.data() + begin;
    product.setZero(width, width);
    product.selfadjointView<Eigen::Lower>().rankUpdate(block.transpose());
    for (int a = 0; a < width; ++a) {
      for (int b = a; b < width; ++b) {
        const double value = product(b, a);
        if (value == 0.0) continue;
        // Into H's lower triangle (the columns need not be increasing).
        const int i = std::max(cols[a], cols[b]), j = std::min(cols[a], cols[b]);
        if (dense) scratch(i, j) += value;
        else entries.emplace_back(i, j, value);
      }
    }
  }
  const auto t2 = std::chrono::steady_clock::now();
  Eigen::SparseMatrix<double> lower(num_coefficients, num_coefficients);
  if (dense) {
    // Read out column by column.
    std::vector<int> outer(num_coefficients + 1, 0), inner;
    std::vector<double> values;
    for (int j = 0; j < num_coefficients; ++j) {
      const double* column = scratch.data() + static_cast<Eigen::Index>(j) * num_coefficients;
      for (int i = j; i < num_coefficients; ++i) {
        if (column[i] != 0.0) {
          inner.push_back(i);
          values.push_back(column[i]);
        }
      }
      outer[j + 1] = static_cast<int>(inner.size());
    }
    lower = Eigen::Map<const Eigen::SparseMatrix<double>>(num_coefficients, num_coefficients,
                                                          static_cast<Eigen::Index>(values.size()), outer.data(),
                                                          inner.data(), values.data());
  } else {
    lower.setFromTriplets(entries.begin(), entries.end());
  }
  *hessian = lower.selfadjointView<Eigen::Lower>();
  VLOG(1) << "evaluate " << crs.num_rows << " rows, " << crs.values.size() << " nonzeros, "
          << runs.size() << " runs, " << (dense ? "dense" : "triplets") << ": "
          << std::chrono::duration<double>(t1 - t0).count()
          << " s, products " << std::chrono::duration<double>(t2 - t1).count() << " s, assembly "
          << std::chrono::duration<double>(std::chrono::steady_clock::now() - t2).count() << " s";
  *gradient = Eigen::Map<const Eigen::VectorXd>(g.data(), static_cast<int>(g.size()));
}

}  // namespace

double LinearizedFit::Cost(const Eigen::VectorXd& x, double lambda) const {
  CHECK(problem != nullptr) << "not made by LinearizeFit";
  CHECK_EQ(x.size(), c.size());
  ceres::Problem* ceres_problem = problem->basis_problem->mutable_problem();
  // The coefficient blocks are one contiguous array in c's order (CoefficientBlocks).
  Eigen::Map<Eigen::VectorXd> values(problem->blocks.front(), c.size());
  values = x;
  auto part = [&](const std::vector<ceres::ResidualBlockId>& residuals) {
    if (residuals.empty()) return 0.0;
    ceres::Problem::EvaluateOptions options;
    options.parameter_blocks = problem->blocks;
    options.residual_blocks = residuals;
    double cost = 0;
    ceres_problem->Evaluate(options, &cost, nullptr, nullptr, nullptr);
    return cost;
  };
  const double cost = part(problem->data) + lambda * part(problem->prior) + part(problem->fixed);
  values = c;
  return cost;
}

Eigen::SparseMatrix<double> LinearizedFit::Hessian(double lambda) const {
  return data_hessian + fixed_hessian + lambda * omega;
}

Eigen::VectorXd LinearizedFit::Gradient(double lambda) const {
  return data_gradient + fixed_gradient + lambda * (omega * c);
}

BasisTrajectory LinearizedFit::TrajectoryOf(const Eigen::VectorXd& x,
                                            const std::vector<std::string>& dof_names) const {
  Eigen::MatrixXd coefficients(basis.num_active(), num_dofs);
  for (int a = 0; a < basis.num_active(); ++a) {
    for (int slot = 0; slot < num_dofs; ++slot) coefficients(a, slot_dof[slot]) = x[a * num_dofs + slot];
  }
  return BasisTrajectory(basis, coefficients, dof_names, start_time, duration);
}

bool LinearizeFit(const kinematics::Model& model,
                  const Observations& observations,
                  const FitOptions& options,
                  const BasisTrajectory& trajectory,
                  const std::map<std::string, std::vector<double>>& term_parameters,
                  LinearizedFit* linearized,
                  std::string* error,
                  const std::vector<std::vector<int>>* folds,
                  DataWeights data_weights) {
  // The problem the fit's last round solved, but with the prior at lambda = 1: each part is
  // evaluated on its own residual blocks.
  BasisProblemOptions problem_options;
  problem_options.block_layout = options.solver.block_layout;
  // A fold needs its observations' own residual blocks.
  problem_options.compress_frames = options.solver.compress_frames && folds == nullptr;
  problem_options.marker_loss = options.marker_loss;
  problem_options.lift_complete_levels = options.basis.lift_complete_levels && !options.compute_jacobian;
  problem_options.num_threads = options.solver.num_threads;
  auto kept = std::make_shared<LinearizedFit::Problem>();
  const bool compressible = problem_options.compress_frames && options.marker_loss.type != LossType::kNone &&
                            options.solver.block_layout == BlockLayout::kChain;
  // The fit's reweighting: core/fit/adaptive_fit.cc computes each round's weights from the residuals
  // at the last one's solution and the clip's noise.
  const bool fit = data_weights == DataWeights::kFit && internal::AppliesLossByReweighting(options);
  const bool reweighted = fit || (data_weights == DataWeights::kLossScale && compressible);
  std::vector<double> weights;
  if (reweighted) {
    const Eigen::MatrixXd q = trajectory.Evaluate(observations.times, 0);
    const std::vector<double> norms = internal::ResidualNorms(model, observations, q);
    if (fit) {
      weights = internal::RobustWeights(model, observations, norms, options.marker_loss,
                                        EstimateMarkerNoise(observations));
    } else {
      // One scale for every marker: scale_m = noise_factor sqrt(3) noise_m.
      internal::RobustScale fixed;
      fixed.noise_factor = 1;
      fixed.median_factor = 0;
      weights = internal::RobustWeights(model, observations, norms, options.marker_loss,
                                        options.marker_loss.scale_m / std::sqrt(3.0), fixed);
    }
    Observations inliers;
    internal::ApplyWeights(observations, weights, 0.1, &kept->weighted, &inliers);
    problem_options.marker_loss = RobustLossOptions{LossType::kNone};
  }
  residuals::TermParameters& parameters = kept->parameters;
  for (const auto& [name, values] : term_parameters) parameters.Block(name, values);
  kept->basis_problem = std::make_unique<BasisProblem>(model, reweighted ? kept->weighted : observations,
                                                       trajectory.basis(), trajectory.coefficients(),
                                                       problem_options, &parameters);
  BasisProblem& problem = *kept->basis_problem;
  const int num_data = problem.AddObservations();
  const int num_prior = problem.AddSmoothnessPrior(options.prior.order, 1.0);
  problem.AddSmoothnessPrior(1, options.prior.velocity_lambda);
  for (const auto& term : options.terms) problem.AddTerm(*term);

  const auto built = std::chrono::steady_clock::now();
  LinearizedFit& out = *linearized;
  out.basis = problem.solve_basis();
  out.num_dofs = model.num_dofs();
  out.slot_dof.clear();
  for (const auto& chain : LayoutChains(model, options.solver.block_layout)) {
    for (int dof : chain) out.slot_dof.push_back(dof);
  }
  const int n = out.basis.num_active() * out.num_dofs;
  std::vector<double*> blocks;
  if (!CoefficientBlocks(problem.mutable_problem(), parameters, n, &blocks, error)) return false;
  out.c = Eigen::Map<const Eigen::VectorXd>(blocks.front(), n);
  std::vector<ceres::ResidualBlockId> residuals;
  problem.mutable_problem()->GetResidualBlocks(&residuals);
  const auto first = residuals.begin();
  Evaluate(problem.mutable_problem(), blocks, {first, first + num_data}, n, &out.data_hessian, &out.data_gradient);
  Eigen::VectorXd prior_gradient;
  Evaluate(problem.mutable_problem(), blocks, {first + num_data, first + num_data + num_prior}, n, &out.omega,
           &prior_gradient);
  Evaluate(problem.mutable_problem(), blocks, {first + num_data + num_prior, residuals.end()}, n,
           &out.fixed_hessian, &out.fixed_gradient);
  kept->blocks = blocks;
  kept->data.assign(first, first + num_data);
  kept->prior.assign(first + num_data, first + num_data + num_prior);
  kept->fixed.assign(first + num_data + num_prior, residuals.end());
  VLOG(1) << "linearise: evaluate " << std::chrono::duration<double>(std::chrono::steady_clock::now() - built).count() << " s";
  out.folds.clear();
  if (folds != nullptr) {
    CHECK_EQ(num_data, static_cast<int>(observations.list.size())) << "one residual block per observation";
    for (const std::vector<int>& fold : *folds) {
      std::vector<ceres::ResidualBlockId> subset;
      for (int i : fold) subset.push_back(residuals[i]);
      LinearizedFit::Fold part;
      double cost = 0;
      Evaluate(problem.mutable_problem(), blocks, subset, n, &part.hessian, &part.gradient, &cost);
      part.squared_residual = 2 * cost;
      out.folds.push_back(std::move(part));
    }
  }
  out.num_data = 3 * static_cast<int>(observations.list.size());
  out.weights = std::move(weights);
  out.start_time = trajectory.start_time();
  out.duration = trajectory.duration();
  out.problem = std::move(kept);
  return true;
}

bool SplitFit(const Observations& observations,
              const WindowOptions& window_options,
              const FitResult& result,
              std::vector<FitPiece>* pieces,
              std::string* error) {
  pieces->clear();
  if (auto basis = std::dynamic_pointer_cast<const BasisTrajectory>(result.trajectory)) {
    pieces->push_back({observations, basis});
    return true;
  }
  auto blended = std::dynamic_pointer_cast<const BlendedTrajectory>(result.trajectory);
  if (!blended) {
    *error = "needs a batch fit (method wavelet or bspline)";
    return false;
  }
  const std::vector<std::pair<int, int>> plan = PlanWindows(observations, window_options);
  if (plan.size() != blended->windows().size()) {
    *error = "the fit's windows do not match the window options";
    return false;
  }
  for (size_t i = 0; i < plan.size(); ++i) {
    auto basis = std::dynamic_pointer_cast<const BasisTrajectory>(blended->windows()[i]);
    if (!basis) {
      *error = "needs a batch fit (method wavelet or bspline)";
      return false;
    }
    pieces->push_back({SliceObservations(observations, plan[i].first, plan[i].second), basis});
  }
  return true;
}

Eigen::MatrixXd RademacherProbes(int size, int count, uint32_t seed) {
  std::mt19937 random(seed);
  Eigen::MatrixXd probes(size, count);
  for (int j = 0; j < count; ++j) {
    for (int i = 0; i < size; ++i) probes(i, j) = (random() & 1u) ? 1.0 : -1.0;
  }
  return probes;
}

}  // namespace wavefit::core
