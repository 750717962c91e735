#include "core/fit/basis_problem.h"

#include <ceres/ceres.h>
#include <glog/logging.h>

#include <cmath>
#include <optional>
#include <vector>

#include "basis/lifting.h"
#include "residuals/coefficient_layout.h"
#include "residuals/frame_kinematics.h"
#include "residuals/frame_residual.h"
#include "residuals/marker_residual.h"
#include "residuals/smoothness_prior.h"

namespace wavefit::core {

namespace {

// The equivalent lifted basis when asked for and some level is complete, else none.
std::optional<basis::LiftedBasis> LiftIfComplete(const basis::MultiresolutionBasis& basis, bool lift) {
  if (!lift) return std::nullopt;
  basis::LiftedBasis lifted(basis);
  if (!lifted.lifts()) return std::nullopt;
  return lifted;
}

}  // namespace

struct BasisProblem::Impl {
  Impl(const kinematics::Model& model,
       const Observations& observations,
       const basis::MultiresolutionBasis& basis,
       const BasisProblemOptions& options)
      : model(model),
        observations(observations),
        basis(basis),
        options(options),
        frame_s(observations.NormalisedTimes()),
        lifted(LiftIfComplete(basis, options.lift_complete_levels)),
        solve_basis(lifted ? &lifted->basis() : &this->basis),
        layout(solve_basis->num_active(), LayoutChains(model, options.block_layout)) {}

  const kinematics::Model& model;
  const Observations& observations;
  basis::MultiresolutionBasis basis;
  BasisProblemOptions options;
  std::vector<double> frame_s;
  std::optional<basis::LiftedBasis> lifted;
  const basis::MultiresolutionBasis* solve_basis;  // the lifted basis, or `basis`
  residuals::CoefficientLayout layout;
  std::unique_ptr<residuals::FrameKinematics> cache;
  std::unique_ptr<residuals::FrameCompression> compression;
  std::unique_ptr<ceres::Problem> problem;
  residuals::TermParameters own_parameters;
  residuals::TermParameters* parameters = nullptr;
};

BasisProblem::BasisProblem(const kinematics::Model& model,
                           const Observations& observations,
                           const basis::MultiresolutionBasis& basis,
                           const Eigen::MatrixXd& coefficients,
                           const BasisProblemOptions& options,
                           residuals::TermParameters* parameters)
    : impl_(std::make_unique<Impl>(model, observations, basis, options)) {
  Impl& p = *impl_;
  CHECK_EQ(coefficients.rows(), basis.num_active())
      << "coefficients must have a row per active function";
  CHECK_EQ(coefficients.cols(), model.num_dofs()) << "coefficients must have a column per DOF";
  p.parameters = parameters != nullptr ? parameters : &p.own_parameters;
  p.layout.FromMatrix(p.lifted ? p.lifted->ToLifted(coefficients) : coefficients);
  std::vector<residuals::FrameBasis> frames(observations.num_frames());
  for (int k = 0; k < observations.num_frames(); ++k) {
    p.solve_basis->EvaluateNonzero(p.frame_s[k], 0, &frames[k].functions, &frames[k].values);
  }
  p.cache = std::make_unique<residuals::FrameKinematics>(
      &model, &p.layout, std::move(frames), options.num_threads);

  // Per-frame compression gives Ceres the same Gauss-Newton model from far fewer rows; a robust
  // loss needs the individual marker residuals.
  if (options.compress_frames && options.marker_loss.type == LossType::kNone &&
      options.block_layout == BlockLayout::kChain) {
    std::vector<std::vector<residuals::FrameObservation>> per_frame(observations.num_frames());
    for (const Observation& o : observations.list) per_frame[o.frame].push_back({o.marker, o.y_W, o.weight});
    p.compression =
        std::make_unique<residuals::FrameCompression>(p.cache.get(), std::move(per_frame));
  }
  ceres::Problem::Options problem_options;
  problem_options.evaluation_callback =
      p.compression ? static_cast<ceres::EvaluationCallback*>(p.compression.get())
                    : static_cast<ceres::EvaluationCallback*>(p.cache.get());
  p.problem = std::make_unique<ceres::Problem>(problem_options);
}

BasisProblem::~BasisProblem() = default;

int BasisProblem::AddObservations() {
  Impl& p = *impl_;
  const Observations& observations = p.observations;
  std::vector<double*> blocks;
  int added = 0;
  if (p.compression) {
    std::vector<int> chain_of_dof(p.model.num_dofs());
    for (int c = 0; c < p.layout.num_chains(); ++c) {
      for (int dof : p.layout.chain_dofs(c)) chain_of_dof[dof] = c;
    }
    const int num_chains = p.layout.num_chains();
    // Runs of consecutive frames with the same nonzero functions, each frame on the chains that
    // some visible marker of it depends on (the others carry no data); one block per run and
    // chain, or per frame and chain without grouping.
    std::vector<std::vector<int>> run(num_chains);
    auto flush = [&]() {
      for (int c = 0; c < num_chains; ++c) {
        if (run[c].empty()) continue;
        auto cost = residuals::FrameResidual::Create(p.compression.get(), &p.layout, std::move(run[c]), c, &blocks);
        p.problem->AddResidualBlock(cost.release(), nullptr, blocks);
        run[c].clear();
        ++added;
      }
    };
    std::vector<bool> seen(num_chains);
    for (int k = 0; k < observations.num_frames(); ++k) {
      if (!p.options.group_frames ||
          (k > 0 && p.cache->basis(k).functions != p.cache->basis(k - 1).functions)) {
        flush();
      }
      const int begin = observations.frame_begin[k], end = observations.frame_begin[k + 1];
      if (begin == end) continue;
      std::fill(seen.begin(), seen.end(), false);
      seen[0] = true;
      for (int i = begin; i < end; ++i) {
        for (int dof : p.model.marker_dofs(observations.list[i].marker))
          seen[chain_of_dof[dof]] = true;
      }
      for (int c = 0; c < num_chains; ++c) {
        if (seen[c]) run[c].push_back(k);
      }
    }
    flush();
    return added;
  }
  // One loss shared by every marker residual; the problem owns it once used.
  ceres::LossFunction* loss = MakeLossFunction(p.options.marker_loss);
  for (const Observation& o : observations.list) {
    auto cost = residuals::MarkerResidual::Create(
        p.cache.get(), &p.layout, o.frame, o.marker, o.y_W, &blocks);
    p.problem->AddResidualBlock(cost.release(), loss, blocks);
    ++added;
  }
  if (added == 0) delete loss;
  return added;
}

int BasisProblem::AddSmoothnessPrior(int order, double lambda) {
  Impl& p = *impl_;
  // lambda/2 rate int |q^(m)(t)|^2 dt = lambda/2 rate T^(1-2m) int |f^(m)(s)|^2 ds.
  const double weight =
      lambda * p.observations.rate * std::pow(p.observations.duration(), 1 - 2 * order);
  if (!(weight > 0)) return 0;
  int added = 0;
  std::vector<double*> blocks;
  for (const auto& node : residuals::SmoothnessQuadrature(*p.solve_basis, order)) {
    for (int c = 0; c < p.layout.num_chains(); ++c) {
      auto cost = residuals::SmoothnessPrior::Create(node, weight, c, &p.layout, &blocks);
      p.problem->AddResidualBlock(cost.release(), nullptr, blocks);
      ++added;
    }
  }
  return added;
}

int BasisProblem::AddTerm(const residuals::ResidualTerm& term) {
  Impl& p = *impl_;
  residuals::TermContext context;
  context.model = &p.model;
  context.observations = &p.observations;
  context.basis = p.solve_basis;
  context.layout = &p.layout;
  context.kinematics = p.cache.get();
  context.start_time = p.observations.start_time();
  context.duration = p.observations.duration();
  context.frame_rate = p.observations.rate;
  context.frame_s = p.frame_s;
  context.problem = p.problem.get();
  context.parameters = p.parameters;
  return term.AddTo(context);
}

void BasisProblem::Solve(const ceres::Solver::Options& solver, SolveSummary* summary) {
  Impl& p = *impl_;
  ceres::Solver::Options options = solver;
  // Ceres' threads would sum the cost and gradient of the residual blocks in an order that
  // depends on their scheduling, and the trust region's radius follows the cost's last bits: the
  // trajectory would change with the thread count. The per-frame work (kinematics, compression)
  // runs on num_threads in the evaluation callback instead, split the same way every time.
  options.num_threads = 1;
  ceres::Solver::Summary ceres_summary;
  ceres::Solve(options, p.problem.get(), &ceres_summary);
  VLOG(1) << ceres_summary.FullReport();
  summary->initial_cost = ceres_summary.initial_cost;
  summary->cost = ceres_summary.final_cost;
  summary->iterations = static_cast<int>(ceres_summary.iterations.size()) - 1;
  summary->seconds = ceres_summary.total_time_in_seconds;
  summary->termination = ceres::TerminationTypeToString(ceres_summary.termination_type);
}

Eigen::MatrixXd BasisProblem::coefficients() const {
  const Impl& p = *impl_;
  const Eigen::MatrixXd solved = p.layout.ToMatrix();
  return p.lifted ? p.lifted->FromLifted(solved) : solved;
}

BasisTrajectory BasisProblem::trajectory() const {
  const Impl& p = *impl_;
  return BasisTrajectory(p.basis,
                         coefficients(),
                         p.model.dof_names(),
                         p.observations.start_time(),
                         p.observations.duration());
}

Eigen::SparseMatrix<double, Eigen::RowMajor> BasisProblem::Jacobian() {
  ceres::CRSMatrix crs;
  impl_->problem->Evaluate(ceres::Problem::EvaluateOptions(), nullptr, nullptr, nullptr, &crs);
  std::vector<Eigen::Triplet<double>> entries;
  entries.reserve(crs.values.size());
  for (int row = 0; row < crs.num_rows; ++row) {
    for (int i = crs.rows[row]; i < crs.rows[row + 1]; ++i)
      entries.emplace_back(row, crs.cols[i], crs.values[i]);
  }
  Eigen::SparseMatrix<double, Eigen::RowMajor> jacobian(crs.num_rows, crs.num_cols);
  jacobian.setFromTriplets(entries.begin(), entries.end());
  return jacobian;
}

const basis::MultiresolutionBasis& BasisProblem::solve_basis() const { return *impl_->solve_basis; }
const residuals::TermParameters& BasisProblem::parameters() const { return *impl_->parameters; }
ceres::Problem* BasisProblem::mutable_problem() { return impl_->problem.get(); }

}  // namespace wavefit::core
