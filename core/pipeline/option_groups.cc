#include <ceres/types.h>

#include "core/pipeline/internal/option_builders.h"

namespace wavefit::core::internal {
namespace {

std::string LossName(LossType type) { return LossTypeName(type); }
std::string CriterionName(LambdaCriterion criterion) { return LambdaCriterionName(criterion); }

}  // namespace

std::vector<OptionSpec> InputOptions() {
  return {
      String("markers", "Marker file to read: a .c3d or .trc capture.", "", [](FitRequest& r) -> std::string& { return r.markers; }),
      String("model", "Kinematic model of the performer or robot: a URDF file.", "urdf",
             [](FitRequest& r) -> std::string& { return r.model_files.urdf; }),
      String("markerset", "Marker set CSV with header marker,link,x,y,z[,weight] (metres, link frame).", "",
             [](FitRequest& r) -> std::string& { return r.model_files.markerset; }),
      Double("scale", "", "Uniform scale of the model to the performer (joint origins and marker offsets).", "scale",
             [](FitRequest& r) -> double& { return r.model_files.scale; }, 1e-6),
      String("link_scales", "Per-link scale CSV with header link,scale; scales that link's subtree.", "",
             [](FitRequest& r) -> std::string& { return r.model_files.link_scales; }),
      String("marker_map", "CSV with header file_label,model_marker renaming the capture's labels.", "",
             [](FitRequest& r) -> std::string& { return r.marker_map; }),
      Double("start", "s", "Start of the time window to use, seconds from the first frame.", "start",
             [](FitRequest& r) -> double& { return r.start; }),
      Double("end", "s", "End of the time window to use, seconds from the first frame (negative: to the end).", "end",
             [](FitRequest& r) -> double& { return r.end; }),
      Custom("seed", OptionType::kInt, "Seed of the random number generator (per-frame IK restarts, self-check spans).",
             "frame_ik.seed",
             [](const std::string& text, FitRequest* r, std::string* error) {
               int seed = 0;
               if (!ParseInt("seed", text, &seed, error)) return false;
               if (seed < 0) return *error = "seed must be >= 0, got " + text, false;
               r->fit.frame_ik.seed = static_cast<uint32_t>(seed);
               return true;
             },
             [](const FitRequest& r) { return std::to_string(r.fit.frame_ik.seed); }),
      String("out", "Output file or directory (fit: the directory of its outputs).", "", [](FitRequest& r) -> std::string& { return r.out; }),
  };
}

std::vector<OptionSpec> BasisAndPriorOptions() {
  return {
      Choice<Method>("method", "wavelet (adaptive B-spline wavelets, the paper's method) | bspline (fixed B-splines at --level) | sequential (per-frame IK baseline).",
                     "method", [](FitRequest& r) -> Method& { return r.fit.method; }, ParseMethod, MethodName,
                     "wavelet, bspline or sequential"),
      Int("degree", "Degree m of the B-splines, 1..5.", "basis.degree", [](FitRequest& r) -> int& { return r.fit.basis.degree; }),
      Int("coarse_level", "Coarse level L: V^L holds 2^L + degree B-splines (11 cubic at L = 3), for clips (windows) of up to 5 s, one more per doubling of that; -1: the coarsest level whose knots are at most 0.08 s apart (6 for 5 s).",
          "basis.coarse_level", [](FitRequest& r) -> int& { return r.fit.basis.coarse_level; }),
      Int("max_level", "Wavelets of levels coarse_level <= j < max_level may be added.", "basis.max_level",
          [](FitRequest& r) -> int& { return r.fit.basis.max_level; }),
      Int("level", "Resolution level j (V^j has 2^j + degree B-splines); for fit, the level of --method=bspline.", "basis.bspline_level",
          [](FitRequest& r) -> int& { return r.fit.basis.bspline_level; }),
      Bool("lift_levels", "Solve complete wavelet levels as the equivalent finer B-splines (same subspace and minimum, sparser J^T J; off with --dump_jacobian).",
           "basis.lift_complete_levels", [](FitRequest& r) -> bool& { return r.fit.basis.lift_complete_levels; }),
      Custom("lambda", OptionType::kString,
             "Smoothness weight: lambda/2 * rate * integral of |d^m q/dt^m|^2 dt (physical time, per frame); auto: chosen per clip (per window) by --lambda_criterion, reported in report.json lambda_selection.",
             "prior.lambda",
             [](const std::string& text, FitRequest* r, std::string* error) {
               r->auto_lambda = text == "auto";
               if (r->auto_lambda) return true;
               char* end = nullptr;
               r->fit.prior.lambda = std::strtod(text.c_str(), &end);
               if (!text.empty() && *end == '\0') return true;
               *error = "lambda must be a number or auto, got '" + text + "'";
               return false;
             },
             [](const FitRequest& r) { return r.auto_lambda ? std::string("auto") : DoubleText(r.fit.prior.lambda); }),
      Choice<LambdaCriterion>("lambda_criterion", "With --lambda=auto: gcv (generalised cross-validation, Hutchinson trace) | held_out_spans (cross-validation over held-out 0.2 s spans of one marker, 1 fold of 10) | held_out_samples (interleaved single samples).",
                              "", [](FitRequest& r) -> LambdaCriterion& { return r.lambda.criterion; }, ParseLambdaCriterion,
                              CriterionName, "held_out_spans, held_out_samples or gcv"),
      Int("smooth_order", "Order m of the smoothness prior: 2 (acceleration) or 3 (jerk).", "prior.order",
          [](FitRequest& r) -> int& { return r.fit.prior.order; }),
      Double("velocity_lambda", "", "Weight of a weak velocity prior (per frame, physical time) that holds joints unseen at a clip's ends; 0: none.",
             "prior.velocity_lambda", [](FitRequest& r) -> double& { return r.fit.prior.velocity_lambda; }),
  };
}

std::vector<OptionSpec> LoopAndLossOptions() {
  return {
      Double("coefficient_threshold", "rad or m", "Remove wavelets whose scaled coefficients are all below this.",
             "refinement.coefficient_threshold", [](FitRequest& r) -> double& { return r.fit.refinement.coefficient_threshold; }),
      Double("tolerance_mm", "mm", "Add wavelets where a frame's marker RMS exceeds this; 0: derived from the data's noise.",
             "refinement.tolerance_m", [](FitRequest& r) -> double& { return r.fit.refinement.tolerance_m; },
             -std::numeric_limits<double>::infinity(), std::numeric_limits<double>::infinity(), 1e-3),
      Double("min_improvement", "", "Stop refining an interval whose error fell by less than this fraction in a round.",
             "refinement.min_improvement", [](FitRequest& r) -> double& { return r.fit.refinement.min_improvement; }),
      Int("max_rounds", "Maximum rounds of the adaptive loop.", "refinement.max_rounds",
          [](FitRequest& r) -> int& { return r.fit.refinement.max_rounds; }),
      Double("min_gain", "", "Wavelet method: add a wavelet only where it is predicted to lower the cost of the frames it spans by this fraction, and stop when a round lowered the cost by less than this per doubling of the functions; 0: refine every poor frame.",
             "refinement.min_gain", [](FitRequest& r) -> double& { return r.fit.refinement.min_gain; }),
      Int("round_iterations", "Wavelet method: Ceres iterations per round while the active set changes (0: no cap); a last capped round is re-solved to convergence.",
          "refinement.round_iterations", [](FitRequest& r) -> int& { return r.fit.refinement.round_iterations; }),
      Bool("refine_initial_guess", "Wavelet method: refine the basis on the projected sequential guess before the first solve (fewer rounds on clean captures; less robust under heavy occlusion).",
           "refinement.refine_initial_guess", [](FitRequest& r) -> bool& { return r.fit.refinement.refine_initial_guess; }),
      Custom("robust_loss", OptionType::kString,
             "none | huber | cauchy: the batch fit's loss on the marker residuals (by reweighting the compressed frames, scaled from the capture's noise and each marker's residuals); given explicitly, also the per-frame IK's.",
             "marker_loss.type frame_ik.loss.type",
             [](const std::string& text, FitRequest* r, std::string* error) {
               if (!ParseLossType(text, &r->fit.marker_loss.type)) {
                 *error = "robust_loss must be none, huber or cauchy, got '" + text + "'";
                 return false;
               }
               // The per-frame IK keeps its plain least squares unless a loss is asked for: the
               // sequential baseline is the per-frame IK of the paper.
               r->fit.frame_ik.loss.type = r->fit.marker_loss.type;
               return true;
             },
             [](const FitRequest& r) { return LossName(r.fit.marker_loss.type); }),
      Custom("robust_scale_mm", OptionType::kDouble,
             "Scale of the per-frame IK's robust loss (and of the batch fit's with --compress_frames=false), mm.",
             "marker_loss.scale_m frame_ik.loss.scale_m",
             [](const std::string& text, FitRequest* r, std::string* error) {
               double mm = 0;
               if (!ParseDouble("robust_scale_mm", text, &mm, error)) return false;
               r->fit.marker_loss.scale_m = r->fit.frame_ik.loss.scale_m = mm * 1e-3;
               return true;
             },
             [](const FitRequest& r) { return DoubleText(r.fit.marker_loss.scale_m * 1e3); }),
      Choice<InitialGuess>("initial_guess", "Start of the batch solve: sequential (per-frame IK with limb restarts, projected) | rigid (the paper's: rigid-fit base, joints at zero).",
                           "initial_guess", [](FitRequest& r) -> InitialGuess& { return r.fit.initial_guess; },
                           ParseInitialGuess, InitialGuessName, "sequential or rigid"),
      Int("restarts", "Random restarts of each limb chain in per-frame IK (first frame and frames whose error jumps); 0: none.",
          "frame_ik.restarts", [](FitRequest& r) -> int& { return r.fit.frame_ik.restarts; }),
      Double("window_seconds", "s", "Clips longer than this are fitted in overlapping windows of at most this length, stitched C^2 (bounded memory, flat time per frame); 0: one window.",
             "window_seconds", [](FitRequest& r) -> double& { return r.window.window_seconds; }),
      Double("window_overlap_seconds", "s", "Overlap of neighbouring windows, over which they are blended; > 0 and < --window_seconds / 2.",
             "overlap_seconds", [](FitRequest& r) -> double& { return r.window.overlap_seconds; }),
  };
}

std::vector<OptionSpec> SolverOptionsTable() {
  auto ceres_choice = [](const std::string& name, const std::string& doc, const std::string& field, auto parse,
                         auto format, const std::string& choices) {
    return Custom(name, OptionType::kString, doc, field,
                  [=](const std::string& text, FitRequest* r, std::string* error) {
                    if (parse(Upper(text), r)) return true;
                    *error = name + " must be " + choices + ", got '" + text + "'";
                    return false;
                  },
                  [=](const FitRequest& r) { return Lower(format(r)); });
  };
  return {
      ceres_choice("trust_region", "levenberg_marquardt | dogleg.", "solver.ceres.trust_region_strategy_type frame_ik.solver.trust_region_strategy_type",
                   [](const std::string& t, FitRequest* r) {
                     ceres::TrustRegionStrategyType type;
                     if (!ceres::StringToTrustRegionStrategyType(t, &type)) return false;
                     BothSolvers(r, [&](ceres::Solver::Options* s) { s->trust_region_strategy_type = type; });
                     return true;
                   },
                   [](const FitRequest& r) { return std::string(ceres::TrustRegionStrategyTypeToString(r.fit.solver.ceres.trust_region_strategy_type)); },
                   "levenberg_marquardt or dogleg"),
      ceres_choice("dogleg", "traditional | subspace (with --trust_region=dogleg).", "solver.ceres.dogleg_type frame_ik.solver.dogleg_type",
                   [](const std::string& t, FitRequest* r) {
                     ceres::DoglegType type;
                     if (!ceres::StringToDoglegType(t + "_DOGLEG", &type)) return false;
                     BothSolvers(r, [&](ceres::Solver::Options* s) { s->dogleg_type = type; });
                     return true;
                   },
                   [](const FitRequest& r) {
                     const std::string name = ceres::DoglegTypeToString(r.fit.solver.ceres.dogleg_type);
                     return name.substr(0, name.find("_DOGLEG"));
                   },
                   "traditional or subspace"),
      ceres_choice("linear_solver", "sparse_normal_cholesky | dense_qr | dense_normal_cholesky | cgnr | iterative_schur | sparse_schur.",
                   "solver.ceres.linear_solver_type",
                   [](const std::string& t, FitRequest* r) {
                     return t != "DENSE_SCHUR" && ceres::StringToLinearSolverType(t, &r->fit.solver.ceres.linear_solver_type);
                   },
                   [](const FitRequest& r) { return std::string(ceres::LinearSolverTypeToString(r.fit.solver.ceres.linear_solver_type)); },
                   "sparse_normal_cholesky, dense_qr, dense_normal_cholesky, cgnr, iterative_schur or sparse_schur"),
      ceres_choice("sparse_backend", "suite_sparse | eigen_sparse | cx_sparse.", "solver.ceres.sparse_linear_algebra_library_type",
                   [](const std::string& t, FitRequest* r) {
                     return t != "NO_SPARSE" && ceres::StringToSparseLinearAlgebraLibraryType(
                                                    t, &r->fit.solver.ceres.sparse_linear_algebra_library_type);
                   },
                   [](const FitRequest& r) {
                     return std::string(ceres::SparseLinearAlgebraLibraryTypeToString(r.fit.solver.ceres.sparse_linear_algebra_library_type));
                   },
                   "suite_sparse, eigen_sparse or cx_sparse"),
      Custom("max_iterations", OptionType::kInt, "Maximum Ceres iterations per solve.", "solver.ceres.max_num_iterations frame_ik.solver.max_num_iterations",
             [](const std::string& text, FitRequest* r, std::string* error) {
               int n = 0;
               if (!ParseInt("max_iterations", text, &n, error)) return false;
               if (n < 1) return *error = "max_iterations must be >= 1, got " + text, false;
               BothSolvers(r, [&](ceres::Solver::Options* s) { s->max_num_iterations = n; });
               return true;
             },
             [](const FitRequest& r) { return std::to_string(r.fit.solver.ceres.max_num_iterations); }),
      Custom("function_tolerance", OptionType::kDouble, "Ceres function tolerance.", "solver.ceres.function_tolerance frame_ik.solver.function_tolerance",
             [](const std::string& text, FitRequest* r, std::string* error) {
               double x = 0;
               if (!ParseDouble("function_tolerance", text, &x, error)) return false;
               BothSolvers(r, [&](ceres::Solver::Options* s) { s->function_tolerance = x; });
               return true;
             },
             [](const FitRequest& r) { return DoubleText(r.fit.solver.ceres.function_tolerance); }),
      Custom("gradient_tolerance", OptionType::kDouble, "Ceres gradient tolerance.", "solver.ceres.gradient_tolerance frame_ik.solver.gradient_tolerance",
             [](const std::string& text, FitRequest* r, std::string* error) {
               double x = 0;
               if (!ParseDouble("gradient_tolerance", text, &x, error)) return false;
               BothSolvers(r, [&](ceres::Solver::Options* s) { s->gradient_tolerance = x; });
               return true;
             },
             [](const FitRequest& r) { return DoubleText(r.fit.solver.ceres.gradient_tolerance); }),
      Custom("parameter_tolerance", OptionType::kDouble, "Ceres parameter tolerance.", "solver.ceres.parameter_tolerance frame_ik.solver.parameter_tolerance",
             [](const std::string& text, FitRequest* r, std::string* error) {
               double x = 0;
               if (!ParseDouble("parameter_tolerance", text, &x, error)) return false;
               BothSolvers(r, [&](ceres::Solver::Options* s) { s->parameter_tolerance = x; });
               return true;
             },
             [](const FitRequest& r) { return DoubleText(r.fit.solver.ceres.parameter_tolerance); }),
      Int("num_threads", "Threads for the kinematics and Ceres.", "solver.num_threads",
          [](FitRequest& r) -> int& { return r.fit.solver.num_threads; }),
      Choice<BlockLayout>("block_layout", "Ceres parameter blocks: chain (per basis function and kinematic chain) | function (all DOFs of a function) | dof.",
                          "solver.block_layout", [](FitRequest& r) -> BlockLayout& { return r.fit.solver.block_layout; },
                          ParseBlockLayout, BlockLayoutName, "chain, function or dof"),
      Bool("compress_frames", "Compress each frame's marker residuals to one per chain (same cost, gradient and Gauss-Newton matrix; faster); off with a robust loss or a non-chain layout.",
           "solver.compress_frames", [](FitRequest& r) -> bool& { return r.fit.solver.compress_frames; }),
  };
}

}  // namespace wavefit::core::internal
