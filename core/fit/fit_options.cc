#include "core/fit/fit_options.h"

#include <algorithm>
#include <cmath>

namespace wavefit::core {

namespace {

bool Fail(std::string* error, const std::string& message) {
  *error = message;
  return false;
}

// A sub-struct's error, named by the field that holds it.
bool Nested(const char* field, bool valid, std::string* error) {
  if (!valid) *error = std::string(field) + "." + *error;
  return valid;
}

// Ceres' defaults changed where the batch problem is measured to want otherwise.
ceres::Solver::Options BatchSolverDefaults() {
  ceres::Solver::Options solver;
  solver.trust_region_strategy_type = ceres::LEVENBERG_MARQUARDT;
  solver.linear_solver_type = ceres::SPARSE_NORMAL_CHOLESKY;
  solver.sparse_linear_algebra_library_type = ceres::SUITE_SPARSE;
  solver.max_num_iterations = 50;
  solver.function_tolerance = 1e-5;
  solver.gradient_tolerance = 1e-10;
  solver.parameter_tolerance = 1e-8;
  solver.logging_type = ceres::SILENT;
  solver.minimizer_progress_to_stdout = false;
  return solver;
}

bool CeresOptionsValid(const ceres::Solver::Options& solver, std::string* error) {
  std::string ceres_error;
  if (!solver.IsValid(&ceres_error)) return Fail(error, "ceres: " + ceres_error);
  if ((solver.linear_solver_type == ceres::SPARSE_NORMAL_CHOLESKY ||
       solver.linear_solver_type == ceres::SPARSE_SCHUR) &&
      !ceres::IsSparseLinearAlgebraLibraryTypeAvailable(
          solver.sparse_linear_algebra_library_type)) {
    return Fail(error,
                std::string("ceres.sparse_linear_algebra_library_type: ") +
                    ceres::SparseLinearAlgebraLibraryTypeToString(
                        solver.sparse_linear_algebra_library_type) +
                    " is not available in this Ceres build");
  }
  return true;
}

}  // namespace

bool ParseMethod(const std::string& text, Method* method) {
  if (text == "wavelet")
    *method = Method::kWavelet;
  else if (text == "bspline")
    *method = Method::kBSpline;
  else if (text == "sequential")
    *method = Method::kSequential;
  else
    return false;
  return true;
}

std::string MethodName(Method method) {
  switch (method) {
    case Method::kWavelet:
      return "wavelet";
    case Method::kBSpline:
      return "bspline";
    case Method::kSequential:
      return "sequential";
  }
  return "unknown";
}

bool ParseBlockLayout(const std::string& text, BlockLayout* layout) {
  if (text == "function")
    *layout = BlockLayout::kFunction;
  else if (text == "chain")
    *layout = BlockLayout::kChain;
  else if (text == "dof")
    *layout = BlockLayout::kDof;
  else
    return false;
  return true;
}

std::string BlockLayoutName(BlockLayout layout) {
  switch (layout) {
    case BlockLayout::kFunction:
      return "function";
    case BlockLayout::kChain:
      return "chain";
    case BlockLayout::kDof:
      return "dof";
  }
  return "unknown";
}

std::vector<std::vector<int>> LayoutChains(const kinematics::Model& model, BlockLayout layout) {
  if (layout == BlockLayout::kChain) return model.dof_chains();
  std::vector<std::vector<int>> chains;
  for (int dof = 0; dof < model.num_dofs(); ++dof) {
    if (layout == BlockLayout::kDof || chains.empty()) chains.emplace_back();
    chains.back().push_back(dof);
  }
  return chains;
}

bool ParseInitialGuess(const std::string& text, InitialGuess* guess) {
  if (text == "sequential")
    *guess = InitialGuess::kSequential;
  else if (text == "rigid")
    *guess = InitialGuess::kRigid;
  else
    return false;
  return true;
}

std::string InitialGuessName(InitialGuess guess) {
  return guess == InitialGuess::kSequential ? "sequential" : "rigid";
}

bool ParseLossType(const std::string& text, LossType* type) {
  if (text == "none")
    *type = LossType::kNone;
  else if (text == "huber")
    *type = LossType::kHuber;
  else if (text == "cauchy")
    *type = LossType::kCauchy;
  else
    return false;
  return true;
}

std::string LossTypeName(LossType type) {
  switch (type) {
    case LossType::kNone:
      return "none";
    case LossType::kHuber:
      return "huber";
    case LossType::kCauchy:
      return "cauchy";
  }
  return "unknown";
}

bool RobustLossOptions::IsValid(std::string* error) const {
  if (!(scale_m > 0) || !std::isfinite(scale_m)) return Fail(error, "scale_m must be > 0");
  return true;
}

ceres::LossFunction* MakeLossFunction(const RobustLossOptions& options) {
  switch (options.type) {
    case LossType::kNone:
      return nullptr;
    case LossType::kHuber:
      return new ceres::HuberLoss(options.scale_m);
    case LossType::kCauchy:
      return new ceres::CauchyLoss(options.scale_m);
  }
  return nullptr;
}

bool BasisOptions::IsValid(std::string* error) const {
  if (degree < 1 || degree > 5)
    return Fail(error, "degree must be 1..5, got " + std::to_string(degree));
  if ((coarse_level < 0 && coarse_level != kCoarseLevelFromDuration) || coarse_level > 12)
    return Fail(error, "coarse_level must be 0..12, got " + std::to_string(coarse_level));
  // With the level from the duration, max_level is for a 5 s clip like an explicit level: at
  // least the 6 that a 5 s clip starts from.
  const int coarse = coarse_level == kCoarseLevelFromDuration ? 6 : coarse_level;
  if (max_level < coarse || max_level > 14)
    return Fail(error,
                "max_level must be between coarse_level and 14, got " + std::to_string(max_level));
  if (bspline_level < 0 || bspline_level > 14)
    return Fail(error, "bspline_level must be 0..14, got " + std::to_string(bspline_level));
  return true;
}

bool PriorOptions::IsValid(std::string* error) const {
  if (!(lambda >= 0) || !std::isfinite(lambda)) return Fail(error, "lambda must be >= 0");
  if (!(velocity_lambda >= 0) || !std::isfinite(velocity_lambda))
    return Fail(error, "velocity_lambda must be >= 0");
  if (order != 2 && order != 3) return Fail(error, "order must be 2 or 3");
  return true;
}

bool RefinementOptions::IsValid(std::string* error) const {
  if (!(coefficient_threshold >= 0)) return Fail(error, "coefficient_threshold must be >= 0");
  if (!std::isfinite(tolerance_m)) return Fail(error, "tolerance_m must be finite");
  if (!(min_improvement >= 0 && min_improvement < 1))
    return Fail(error, "min_improvement must be in [0, 1)");
  if (max_rounds < 1) return Fail(error, "max_rounds must be >= 1");
  if (!(min_gain >= 0 && min_gain < 1)) return Fail(error, "min_gain must be in [0, 1)");
  if (round_iterations < 0) return Fail(error, "round_iterations must be >= 0");
  return true;
}

FrameIkOptions::FrameIkOptions() : solver(BatchSolverDefaults()) {
  solver.linear_solver_type = ceres::DENSE_NORMAL_CHOLESKY;
}

bool FrameIkOptions::IsValid(std::string* error) const {
  if (restarts < 0 || restarts > 1000)
    return Fail(error, "restarts must be 0..1000, got " + std::to_string(restarts));
  if (!Nested("loss", loss.IsValid(error), error)) return false;
  return Nested("solver", CeresOptionsValid(solver, error), error);
}

SolverOptions::SolverOptions() : ceres(BatchSolverDefaults()) {}

bool SolverOptions::IsValid(std::string* error) const {
  if (num_threads < 1) return Fail(error, "num_threads must be >= 1");
  return CeresOptionsValid(ceres, error);
}

bool FitOptions::IsValid(std::string* error) const {
  if (!Nested("basis", basis.IsValid(error), error) ||
      !Nested("prior", prior.IsValid(error), error) ||
      !Nested("refinement", refinement.IsValid(error), error) ||
      !Nested("frame_ik", frame_ik.IsValid(error), error) ||
      !Nested("solver", solver.IsValid(error), error) ||
      !Nested("marker_loss", marker_loss.IsValid(error), error)) {
    return false;
  }
  if (prior.order > basis.degree) return Fail(error, "prior.order must not exceed basis.degree");
  for (const auto& term : terms) {
    if (term == nullptr) return Fail(error, "terms: a null term");
  }
  return true;
}

}  // namespace wavefit::core
