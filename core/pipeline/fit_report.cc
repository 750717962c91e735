#include "core/pipeline/fit_report.h"

#include <cmath>
#include <cstdio>
#include <nlohmann/json.hpp>

#include "core/analysis/data_quality.h"
#include "core/analysis/limits_report.h"
#include "core/analysis/physics_report.h"
#include "core/fit/trajectory_json.h"
#include "core/io/atomic_file.h"
#include "core/io/trc.h"
#include "core/pipeline/option_table.h"
#include "kinematics/forward_kinematics.h"
#include "residuals/joint_velocity_limit.h"

namespace wavefit::core {

std::vector<double> OutputTimes(const Observations& observations, double output_rate) {
  if (!(output_rate > 0)) return observations.times;
  std::vector<double> times;
  const double t0 = observations.start_time(), t1 = t0 + observations.duration();
  const long long n = static_cast<long long>(std::floor((t1 - t0) * output_rate + 1e-9)) + 1;
  times.reserve(n);
  for (long long i = 0; i < n; ++i) times.push_back(t0 + i / output_rate);
  return times;
}

double RmsJerk(const Trajectory& trajectory, double rate) {
  const double h = 1.0 / rate;
  std::vector<double> times;
  for (double t = trajectory.start_time() + h; t < trajectory.start_time() + trajectory.duration() - h; t += h) {
    times.push_back(t);
  }
  if (times.empty() || trajectory.num_dofs() <= 6) return 0;
  std::vector<double> before(times), after(times);
  for (size_t i = 0; i < times.size(); ++i) {
    before[i] -= 0.5 * h;
    after[i] += 0.5 * h;
  }
  const Eigen::MatrixXd jerk =
      (trajectory.Evaluate(after, 2) - trajectory.Evaluate(before, 2)) / h;
  const auto joints = jerk.rightCols(trajectory.num_dofs() - 6);
  return std::sqrt(joints.squaredNorm() / joints.size());
}

namespace {

nlohmann::json NumberOrNull(double value) {
  return std::isfinite(value) ? nlohmann::json(value) : nlohmann::json(nullptr);
}

// The sections of --lambda=auto, --self_check and --uncertainty.
void AddTrustSections(const kinematics::Model& model, const FitOutputOptions& output, nlohmann::json* report) {
  if (output.lambda_selection != nullptr) {
    nlohmann::json windows = nlohmann::json::array();
    for (const LambdaSelection& w : output.lambda_selection->windows) {
      windows.push_back({{"start_time_s", w.start_time},
                         {"end_time_s", w.end_time},
                         {"lambda", w.lambda},
                         {"lambdas", w.lambdas},
                         {"criterion_m2", w.criterion},
                         {"rss_m2", w.rss_m2},
                         {"effective_parameters", w.effective_parameters}});
    }
    const LambdaCriterion method = output.lambda_selection->windows.empty()
                                       ? LambdaCriterion::kHeldOutSpans
                                       : output.lambda_selection->windows.front().method;
    (*report)["lambda_selection"] = {
        {"method", LambdaCriterionName(method)},
        {"criterion", method == LambdaCriterion::kGcv ? "n RSS / (n - tr A)^2, tr A by Hutchinson probes"
                      : method == LambdaCriterion::kHeldOutSpans
                          ? "squared prediction error of held-out spans, summed over the folds"
                          : "squared prediction error of held-out single samples, summed over the folds"},
                                     {"seconds", output.lambda_selection->seconds},
                                     {"windows", windows}};
  }
  if (output.self_check != nullptr) {
    const SelfCheckResult& check = *output.self_check;
    nlohmann::json spans = nlohmann::json::array();
    for (const HiddenSpan& span : check.spans) {
      std::vector<std::string> markers;
      for (int j : span.markers) markers.push_back(model.markers()[j].name);
      spans.push_back({{"kind", span.kind},
                       {"name", span.name},
                       {"markers", markers},
                       {"first_frame", span.first_frame},
                       {"last_frame", span.last_frame},
                       {"seconds", span.seconds},
                       {"samples", span.samples},
                       {"fit_rms_m", span.fit_rms_m},
                       {"fit_max_m", span.fit_max_m},
                       {"ik_rms_m", span.ik_rms_m},
                       {"ik_max_m", span.ik_max_m}});
    }
    (*report)["self_check"] = {{"samples", check.samples},
                               {"fit_rms_m", check.fit_rms_m},
                               {"ik_rms_m", check.ik_rms_m},
                               {"seconds", check.seconds},
                               {"spans", spans}};
  }
  if (output.uncertainty != nullptr) {
    const Uncertainty& u = *output.uncertainty;
    nlohmann::json above = nlohmann::json::array();
    for (const UncertainSpan& span : u.above_threshold) {
      above.push_back({{"dof", model.dof_names()[span.dof]},
                       {"start_time_s", u.times[span.first_sample]},
                       {"end_time_s", u.times[span.last_sample]},
                       {"samples", span.last_sample - span.first_sample + 1},
                       {"max_sigma", span.max_sigma}});
    }
    nlohmann::json max_sigma = nlohmann::json::object();
    for (int dof = 0; dof < model.num_dofs(); ++dof) {
      max_sigma[model.dof_names()[dof]] = u.sigma.rows() > 0 ? u.sigma.col(dof).maxCoeff() : 0.0;
    }
    (*report)["uncertainty"] = {{"file", "trajectory_std.csv"},
                                {"units", "rad (base rotation, revolute joints), m (base position, prismatic)"},
                                {"residual_sigma_m", u.residual_sigma_m},
                                {"effective_parameters", u.effective_parameters},
                                {"max_sigma", max_sigma},
                                {"above_threshold", above},
                                {"seconds", u.seconds}};
  }
}

// The "physics" section (core/analysis/physics_report.h), with the physical terms' own settings when
// they ran, so the statistics measure what the terms aimed at.
nlohmann::json PhysicsReportJson(const kinematics::Model& model,
                                 const Observations& observations,
                                 const FitOptions& options,
                                 const FitResult& result,
                                 const Eigen::MatrixXd& frames_q,
                                 const Eigen::MatrixXd (&samples)[3]) {
  PhysicsReportOptions physics_options;
  for (const auto& term : options.terms) {
    if (const auto* contact = dynamic_cast<const residuals::FootContactTerm*>(term.get()))
      physics_options.contact = contact->options();
    if (const auto* collision = dynamic_cast<const residuals::SelfCollisionTerm*>(term.get()))
      physics_options.collision = collision->options();
    if (const auto* velocity = dynamic_cast<const residuals::JointVelocityLimitTerm*>(term.get()))
      physics_options.acceleration_limit = velocity->options().acceleration;
  }
  const PhysicsReport physics = ComputePhysicsReport(model,
                                                     observations,
                                                     frames_q,
                                                     samples[0],
                                                     samples[1],
                                                     samples[2],
                                                     result.term_parameters,
                                                     physics_options);
  nlohmann::json stances = nlohmann::json::array();
  for (const StanceSlide& stance : physics.stances) {
    stances.push_back({{"foot", stance.foot},
                       {"start_s", stance.start_s},
                       {"end_s", stance.end_s},
                       {"slide_cm", 100 * stance.slide_m}});
  }
  nlohmann::json json = {
      {"summary", PhysicsSummaryLine(physics)},
      {"feet", physics.feet_error.empty() ? nlohmann::json("ok") : nlohmann::json(physics.feet_error)},
      {"up", {physics.up.x(), physics.up.y(), physics.up.z()}},
      {"ground_velocity_m_s", {physics.ground_velocity.x(), physics.ground_velocity.y(), physics.ground_velocity.z()}},
      {"ground_height_m", physics.ground_height_m},
      {"ground_source", physics.ground_source},
      {"stances", stances},
      {"mean_stance_slide_cm", 100 * physics.mean_slide_m},
      {"worst_stance_slide_cm", 100 * physics.worst_slide_m},
      {"worst_ground_penetration_mm", 1000 * physics.worst_penetration_m},
      {"worst_stance_floating_mm", 1000 * physics.worst_stance_floating_m},
      {"capsules", physics.capsules},
      {"capsule_pairs", physics.capsule_pairs},
      {"worst_self_penetration_mm", 1000 * physics.worst_self_penetration_m},
      {"self_penetration_pair",
       physics.self_penetration_links[0].empty()
           ? nlohmann::json(nullptr)
           : nlohmann::json({physics.self_penetration_links[0], physics.self_penetration_links[1]})},
      {"velocity_violations", physics.velocity_violations},
      {"worst_velocity_excess", physics.worst_velocity_excess},
      {"worst_velocity_joint", physics.worst_velocity_joint},
      {"acceleration_limit", NumberOrNull(physics.acceleration_limit > 0 ? physics.acceleration_limit : NAN)},
      {"acceleration_violations", physics.acceleration_limit > 0 ? nlohmann::json(physics.acceleration_violations) : nlohmann::json(nullptr)},
      {"worst_acceleration_excess", physics.worst_acceleration_excess},
      {"worst_acceleration_joint", physics.worst_acceleration_joint}};
  return json;
}

// report.json's "options": the option table's values, numbers and booleans as JSON's, then the
// residual terms in use.
nlohmann::json OptionsJson(const FitOptions& options,
                           const std::vector<std::pair<std::string, std::string>>& values) {
  nlohmann::json json = nlohmann::json::object();
  for (const auto& [name, text] : values) {
    const OptionSpec* spec = FindFitOption(name);
    const OptionType type = spec != nullptr ? spec->type : OptionType::kString;
    if (type == OptionType::kBool) json[name] = text == "true";
    else if (type == OptionType::kInt) json[name] = std::stoll(text);
    else if (type == OptionType::kDouble) json[name] = std::stod(text);
    else json[name] = text;
  }
  nlohmann::json terms = nlohmann::json::array();
  for (const auto& term : options.terms) terms.push_back(term->name());
  json["terms"] = terms;
  return json;
}

// The trajectory on the output grid (positions, velocities, accelerations), limit-mapped when
// asked, with the maps used (identity otherwise).
struct OutputSamples {
  std::vector<double> times;
  Eigen::MatrixXd q[3];
  std::vector<DofAffineMap> maps;
};

OutputSamples SampleOutputs(const kinematics::Model& model, const Observations& observations,
                            const Trajectory& trajectory, const FitOutputOptions& output) {
  OutputSamples s;
  s.times = OutputTimes(observations, output.output_rate);
  for (int derivative = 0; derivative <= 2; ++derivative) s.q[derivative] = trajectory.Evaluate(s.times, derivative);
  s.maps.resize(model.num_dofs());
  if (output.limit_mapping == LimitMapping::kScale) {
    s.maps = ComputeLimitMapping(model, s.q[0]);
    for (int derivative = 0; derivative <= 2; ++derivative) ApplyLimitMapping(model, s.maps, derivative, &s.q[derivative]);
  }
  return s;
}

// trajectory*.csv, the exports, coefficients.json and trajectory_std.csv.
bool WriteTrajectoryFiles(const kinematics::Model& model, const Observations& observations,
                          const Trajectory& trajectory, const OutputSamples& s, const FitOutputOptions& output,
                          std::string* error) {
  const std::string dir = output.directory + "/";
  const char* kNames[] = {"trajectory.csv", "trajectory_vel.csv", "trajectory_acc.csv"};
  for (int derivative = 0; derivative <= 2; ++derivative) {
    if (!WriteTrajectoryCsv(dir + kNames[derivative], model.dof_names(), s.times, s.q[derivative], error)) {
      return false;
    }
  }
  const double rate = output.output_rate > 0 ? output.output_rate : observations.rate;
  if (!WriteExports(output.directory, model, s.times, rate, s.q[0], s.q[1], output.exports, error)) return false;
  if (!WriteTrajectoryJson(trajectory, dir + "coefficients.json", error)) return false;
  if (output.uncertainty == nullptr) return true;
  if (output.uncertainty->times != s.times) {
    *error = dir + "trajectory_std.csv: the uncertainty is not on the output times";
    return false;
  }
  // The limit mapping scales each DOF affinely: sigma scales with it.
  Eigen::MatrixXd sigma = output.uncertainty->sigma;
  for (int dof = 0; dof < model.num_dofs(); ++dof) sigma.col(dof) *= std::abs(s.maps[dof].scale);
  return WriteTrajectoryCsv(dir + "trajectory_std.csv", model.dof_names(), s.times, sigma, error);
}

// The model's markers along the fitted trajectory `q`, on the frame times.
bool WriteFittedMarkers(const kinematics::Model& model, const Observations& observations, const Eigen::MatrixXd& q,
                        const std::string& path, std::string* error) {
  io::MarkerData fitted;
  fitted.source = path;
  fitted.source_units = "m";
  fitted.rate = observations.rate;
  fitted.start_time = observations.start_time();
  for (const auto& marker : model.markers()) fitted.names.push_back(marker.name);
  kinematics::ModelData model_data(model);
  for (int k = 0; k < observations.num_frames(); ++k) {
    kinematics::ForwardKinematics(model, q.row(k).transpose(), &model_data);
    for (size_t j = 0; j < model.markers().size(); ++j) {
      fitted.positions.push_back(model_data.p_WM[j]);
      fitted.visible.push_back(1);
    }
  }
  return io::WriteTrc(path, fitted, error);
}

// The clip, the errors and the solve: report.json's top-level figures.
void AddFitFigures(const kinematics::Model& model, const Observations& observations, const FitResult& result,
                   const FitErrors& errors, nlohmann::json* report) {
  nlohmann::json& r = *report;
  r["frames"] = observations.num_frames();
  r["frame_rate_hz"] = observations.rate;
  r["start_time_s"] = observations.start_time();
  r["duration_s"] = observations.duration();
  r["dofs"] = model.num_dofs();
  r["model_markers"] = model.markers().size();
  r["observations"] = errors.observations;
  const double possible = static_cast<double>(observations.num_frames()) * model.markers().size();
  r["missing_fraction"] = possible > 0 ? 1.0 - errors.observations / possible : 0.0;
  r["marker_rms_m"] = errors.marker_rms_m;
  r["max_error_m"] = errors.max_error_m;
  r["per_frame_error_m"] = errors.per_frame_error_m;
  r["per_frame_rms_m"] = errors.per_frame_rms_m;
  nlohmann::json per_marker = nlohmann::json::object();
  for (size_t j = 0; j < model.markers().size(); ++j) {
    per_marker[model.markers()[j].name] = NumberOrNull(errors.per_marker_rms_m[j]);
  }
  r["per_marker_rms_m"] = per_marker;
  r["rms_jerk_rad_s3"] = RmsJerk(*result.trajectory, observations.rate);
  r["tolerance_m"] = result.tolerance_m;
  r["best_round"] = result.best_round;
  r["iterations"] = result.iterations;
  r["termination"] = result.termination;
  r["final_cost"] = result.final_cost;
  r["solver_seconds"] = result.solver_seconds;
  r["total_seconds"] = result.total_seconds;
  r["underdetermined_frames"] = result.underdetermined_frames;
  nlohmann::json term_parameters = nlohmann::json::object();
  for (const auto& [name, values] : result.term_parameters) term_parameters[name] = values;
  r["term_parameters"] = term_parameters;
}

nlohmann::json RoundsJson(const std::vector<RoundSummary>& rounds) {
  nlohmann::json json = nlohmann::json::array();
  for (const RoundSummary& round : rounds) {
    json.push_back({{"round", round.round},
                    {"functions_per_level", round.functions_per_level},
                    {"functions", round.num_functions},
                    {"added", round.added},
                    {"removed", round.removed},
                    {"cost", round.cost},
                    {"marker_rms_m", round.marker_rms_m},
                    {"iterations", round.iterations},
                    {"termination", round.termination},
                    {"seconds", round.seconds}});
    if (!round.stop.empty()) json.back()["stop"] = round.stop;
  }
  return json;
}

// Windowed fits (core/fit/windowed_fit.h): the rounds are every window's, in order.
nlohmann::json WindowsJson(const std::vector<WindowSummary>& window_summaries) {
  nlohmann::json json = nlohmann::json::array();
  for (const WindowSummary& window : window_summaries) {
    json.push_back({{"window", window.index},
                    {"first_frame", window.first_frame},
                    {"last_frame", window.last_frame},
                    {"start_time_s", window.start_time},
                    {"end_time_s", window.end_time},
                    {"rounds", window.rounds},
                    {"iterations", window.iterations},
                    {"functions", window.functions},
                    {"marker_rms_m", window.marker_rms_m},
                    {"seconds", window.seconds}});
  }
  return json;
}

nlohmann::json LimitsJson(const kinematics::Model& model, const Observations& observations, const OutputSamples& s,
                          const Eigen::MatrixXd& q, const FitOutputOptions& output) {
  const LimitsReport limits = ComputeLimitsReport(model, s.q[0], s.q[1], s.q[2]);
  nlohmann::json joints = nlohmann::json::object();
  for (size_t i = 0; i < limits.joints.size(); ++i) {
    const JointLimitStats& joint = limits.joints[i];
    const DofAffineMap& map = s.maps[6 + i];
    joints[joint.name] = {
        {"min_position", joint.min_position},
        {"max_position", joint.max_position},
        {"max_abs_velocity", joint.max_abs_velocity},
        {"max_abs_acceleration", joint.max_abs_acceleration},
        {"lower", joint.has_position_limits ? nlohmann::json(joint.lower) : nlohmann::json(nullptr)},
        {"upper", joint.has_position_limits ? nlohmann::json(joint.upper) : nlohmann::json(nullptr)},
        {"velocity_limit", joint.has_velocity_limit ? nlohmann::json(joint.velocity_limit) : nlohmann::json(nullptr)},
        {"position_violations", joint.position_violations},
        {"worst_position_violation", joint.worst_position_violation},
        {"velocity_violations", joint.velocity_violations},
        {"worst_velocity_violation", joint.worst_velocity_violation},
        {"mapping_scale", map.scale},
        {"mapping_offset", map.offset}};
  }
  // The marker error of the mapped trajectory (the fit's own error is marker_rms_m).
  nlohmann::json mapped_rms(nullptr), mapped_max(nullptr);
  if (output.limit_mapping != LimitMapping::kNone && observations.num_frames() >= 2) {
    Eigen::MatrixXd frames_q = q;
    ApplyLimitMapping(model, s.maps, 0, &frames_q);
    const FitErrors mapped = ComputeFitErrors(model, observations, frames_q);
    mapped_rms = mapped.marker_rms_m;
    mapped_max = mapped.max_error_m;
  }
  return {{"rate_hz", output.output_rate > 0 ? output.output_rate : observations.rate},
          {"samples", s.times.size()},
          {"mapping", LimitMappingName(output.limit_mapping)},
          {"mapped_marker_rms_m", mapped_rms},
          {"mapped_max_error_m", mapped_max},
          {"units", "rad, rad/s, rad/s^2 (m, m/s, m/s^2 for prismatic joints)"},
          {"position_violations", limits.position_violations},
          {"worst_position_violation", limits.worst_position_violation},
          {"worst_joint", limits.worst_joint},
          {"velocity_violations", limits.velocity_violations},
          {"joints", joints}};
}

}  // namespace

bool WriteFitOutputs(const kinematics::Model& model,
                     const Observations& observations,
                     const FitOptions& options,
                     const FitResult& result,
                     const std::vector<WindowSummary>& window_summaries,
                     const FitOutputOptions& output,
                     FitErrors* errors_out,
                     std::string* error) {
  if (!io::MakeDirectories(output.directory, error)) return false;
  const std::string dir = output.directory + "/";
  const OutputSamples samples = SampleOutputs(model, observations, *result.trajectory, output);
  if (!WriteTrajectoryFiles(model, observations, *result.trajectory, samples, output, error)) return false;
  const Eigen::MatrixXd q = result.trajectory->Evaluate(observations.times, 0);
  const FitErrors errors = ComputeFitErrors(model, observations, q);
  if (!WriteFittedMarkers(model, observations, q, dir + "markers_fit.trc", error)) return false;

  nlohmann::json report;
  report["method"] = MethodName(options.method);
  report["markers_file"] = output.markers_path;
  report["model_file"] = output.model_path;
  report["markerset_file"] = output.markerset_path;
  if (!output.options_hash.empty()) report["options_hash"] = output.options_hash;
  AddFitFigures(model, observations, result, errors, &report);
  report["rounds"] = RoundsJson(result.rounds);
  report["windows"] = WindowsJson(window_summaries);
  report["options"] = OptionsJson(options, output.option_values);
  report["limits"] = LimitsJson(model, observations, samples, q, output);
  AddTrustSections(model, output, &report);
  report["data_quality"] = DataQualityJson(
      model, observations, output.data_quality != nullptr ? *output.data_quality : AnalyseDataQuality(model, observations, q));
  report["physics"] = PhysicsReportJson(model, observations, options, result, q, samples.q);
  if (output.edit_report) output.edit_report(&report);
  if (errors_out != nullptr) *errors_out = errors;
  return io::WriteFileAtomically(dir + "report.json", report.dump(1) + "\n", error);
}

bool WriteJacobianText(const std::string& path,
                       const Eigen::SparseMatrix<double, Eigen::RowMajor>& jacobian,
                       std::string* error) {
  std::string text = "# " + std::to_string(jacobian.rows()) + " " + std::to_string(jacobian.cols()) + " " +
                     std::to_string(jacobian.nonZeros()) + "\n";
  char line[96];
  for (int row = 0; row < jacobian.outerSize(); ++row) {
    for (Eigen::SparseMatrix<double, Eigen::RowMajor>::InnerIterator it(jacobian, row); it; ++it) {
      std::snprintf(line, sizeof(line), "%d %d %.6g\n", row, static_cast<int>(it.col()), it.value());
      text += line;
    }
  }
  return io::WriteFileAtomically(path, text, error);
}

}  // namespace wavefit::core
