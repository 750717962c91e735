#include "tools/python/fit_result_dicts.h"

#include <pybind11/stl.h>

#include "core/analysis/auto_lambda.h"

namespace wavefit::python {

py::object LambdaSelectionDict(const PyFitResult& r) {
  if (!r.request.auto_lambda) return py::none();
  const core::AutoLambdaResult& selection = r.fit.lambda_selection;
  py::list windows;
  for (const core::LambdaSelection& w : selection.windows) {
    py::dict d;
    d["start_time_s"] = w.start_time;
    d["end_time_s"] = w.end_time;
    d["lambda"] = w.lambda;
    d["method"] = core::LambdaCriterionName(w.method);
    d["lambdas"] = w.lambdas;
    d["criterion_m2"] = w.criterion;
    d["rss_m2"] = w.rss_m2;
    d["effective_parameters"] = w.effective_parameters;
    d["admissible"] = w.admissible;
    windows.append(d);
  }
  py::dict out;
  // The weight the fit's analyses and report describe (the windows' geometric mean).
  out["lambda"] = r.fit.options.prior.lambda;
  out["seconds"] = selection.seconds;
  out["windows"] = windows;
  return out;
}

py::object SelfCheckDict(const PyFitResult& r) {
  if (r.request.self_check <= 0) return py::none();
  const core::SelfCheckResult& check = r.fit.self_check;
  py::list spans;
  for (const core::HiddenSpan& span : check.spans) {
    std::vector<std::string> markers;
    for (int j : span.markers) markers.push_back(r.fit.model.markers()[j].name);
    py::dict d;
    d["kind"] = span.kind;
    d["name"] = span.name;
    d["markers"] = markers;
    d["first_frame"] = span.first_frame;
    d["last_frame"] = span.last_frame;
    d["seconds"] = span.seconds;
    d["samples"] = span.samples;
    d["fit_rms_m"] = span.fit_rms_m;
    d["fit_max_m"] = span.fit_max_m;
    d["ik_rms_m"] = span.ik_rms_m;
    d["ik_max_m"] = span.ik_max_m;
    spans.append(d);
  }
  py::dict out;
  out["samples"] = check.samples;
  out["fit_rms_m"] = check.fit_rms_m;
  out["ik_rms_m"] = check.ik_rms_m;
  out["seconds"] = check.seconds;
  out["spans"] = spans;
  return out;
}

py::object UncertaintyDict(const PyFitResult& r) {
  if (!r.request.uncertainty) return py::none();
  const core::Uncertainty& u = r.fit.uncertainty;
  const std::vector<std::string>& dofs = r.fit.model.dof_names();
  py::list above;
  for (const core::UncertainSpan& span : u.above_threshold) {
    py::dict d;
    d["dof"] = dofs[span.dof];
    d["first_sample"] = span.first_sample;
    d["last_sample"] = span.last_sample;
    d["start_time_s"] = u.times[span.first_sample];
    d["end_time_s"] = u.times[span.last_sample];
    d["max_sigma"] = span.max_sigma;
    above.append(d);
  }
  py::dict out;
  out["times"] = VectorToArray(u.times);
  out["sigma"] = MatrixToArray(u.sigma);
  out["dof_names"] = dofs;
  out["residual_sigma_m"] = u.residual_sigma_m;
  out["effective_parameters"] = u.effective_parameters;
  out["above_threshold"] = above;
  out["seconds"] = u.seconds;
  return out;
}

py::dict DataQualityDict(const PyFitResult& r) {
  const core::DataQuality& q = r.fit.data_quality;
  py::dict out;
  out["median_residual_m"] = q.median_residual_m;
  out["swap_threshold_m"] = q.threshold_m;
  out["outlier_threshold_m"] = q.outlier_threshold_m;
  out["outliers"] = q.outliers.size();
  out["swaps"] = q.swaps.size();
  out["dropouts"] = q.dropouts.size();
  out["bridged_intervals"] = q.bridged.size();
  return out;
}

}  // namespace wavefit::python
