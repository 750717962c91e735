#include "core/export/view_data.h"

#include <algorithm>
#include <cmath>
#include <nlohmann/json.hpp>

#include "kinematics/forward_kinematics.h"

namespace wavefit::core {

namespace {

using nlohmann::json;

// The per-frame arrays are integers in steps of 0.1 mm (positions, errors) and 1e-5
// (quaternions): below what a screen shows, and a third of the size of decimal metres.
constexpr double kLengthStep = 1e-4;
constexpr double kUnitStep = 1e-5;
long long Steps(double value, double step) { return std::llround(value / step); }

void AppendSteps(const Eigen::Vector3d& v, json* out) {
  for (int c = 0; c < 3; ++c) out->push_back(Steps(v[c], kLengthStep));
}

void AppendQuaternion(const Eigen::Matrix3d& R, json* out) {
  Eigen::Quaterniond q(R);
  q.normalize();
  for (double value : {q.x(), q.y(), q.z(), q.w()}) out->push_back(Steps(value, kUnitStep));
}

// Geometry in plain metres (a few numbers per body).
json Vector(const Eigen::Vector3d& v) { return json::array({v.x(), v.y(), v.z()}); }

json Quaternion(const Eigen::Matrix3d& R) {
  Eigen::Quaterniond q(R);
  q.normalize();
  return json::array({q.x(), q.y(), q.z(), q.w()});
}

json BodiesJson(const kinematics::Model& model,
                const std::vector<kinematics::CollisionShape>& shapes,
                double bone_radius) {
  json bodies = json::array();
  for (int b = 0; b < model.num_bodies(); ++b) {
    const kinematics::Body& body = model.body(b);
    json bones = json::array();
    for (int j : body.child_joints) {
      const Eigen::Vector3d p_BC = model.joint(j).X_PC.translation();
      if (p_BC.norm() > 1e-6) {
        bones.push_back({{"a", Vector(Eigen::Vector3d::Zero())}, {"b", Vector(p_BC)}, {"radius", bone_radius}});
      }
    }
    // A leaf (hand, foot, head) has no child joint to reach: its bone runs to its markers'
    // centroid, so it is drawn with its real extent.
    if (body.child_joints.empty()) {
      Eigen::Vector3d centroid = Eigen::Vector3d::Zero();
      int count = 0;
      for (const kinematics::Marker& marker : model.markers()) {
        if (marker.body != b) continue;
        centroid += marker.p_BM;
        ++count;
      }
      if (count > 0 && (centroid / count).norm() > 1e-6) {
        bones.push_back({{"a", Vector(Eigen::Vector3d::Zero())}, {"b", Vector(centroid / count)}, {"radius", bone_radius}});
      }
    }
    json body_shapes = json::array();
    for (const kinematics::CollisionShape& shape : shapes) {
      if (shape.body != b) continue;
      json s = {{"type", kinematics::ShapeTypeName(shape.type)},
                {"link", shape.link},
                {"xyz", Vector(shape.X_BS.translation())},
                {"quat", Quaternion(shape.X_BS.linear())}};
      if (shape.type == kinematics::ShapeType::kBox) {
        s["size"] = Vector(shape.size);
      } else {
        s["radius"] = shape.radius;
        if (shape.type == kinematics::ShapeType::kCylinder) s["length"] = shape.length;
      }
      body_shapes.push_back(s);
    }
    bodies.push_back({{"name", body.name},
                      {"parent", body.parent},
                      {"joint", body.joint >= 0 ? json(model.joint(body.joint).name) : json(nullptr)},
                      {"bones", bones},
                      {"shapes", body_shapes}});
  }
  return bodies;
}

// Runs of shown frames where a joint leaves its URDF position range or exceeds its velocity
// limit, as timeline events; "worst" is the largest excess (rad or m, rad/s or m/s).
json LimitEvents(const kinematics::Model& model,
                 const std::vector<double>& times,
                 const Eigen::MatrixXd& q,
                 const Eigen::MatrixXd& qd) {
  json events = json::array();
  for (int i = 0; i < model.num_joints(); ++i) {
    const kinematics::JointLimits& limits = model.joint(i).limits;
    const int dof = 6 + i;
    for (int kind = 0; kind < 2; ++kind) {
      if (kind == 0 && !limits.has_position) continue;
      if (kind == 1 && !(limits.has_velocity && limits.velocity > 0)) continue;
      int run_start = -1;
      double worst = 0;
      for (int k = 0; k <= static_cast<int>(times.size()); ++k) {
        double excess = 0;
        if (k < static_cast<int>(times.size())) {
          excess = kind == 0 ? std::max(q(k, dof) - limits.upper, limits.lower - q(k, dof))
                             : std::abs(qd(k, dof)) - limits.velocity;
        }
        if (excess > 1e-9) {
          if (run_start < 0) run_start = k, worst = 0;
          worst = std::max(worst, excess);
        } else if (run_start >= 0) {
          events.push_back({{"kind", kind == 0 ? "position_limit" : "velocity_limit"},
                            {"label", model.joint(i).name},
                            {"start_s", times[run_start]},
                            {"end_s", times[k - 1]},
                            {"worst", worst}});
          run_start = -1;
        }
      }
    }
  }
  return events;
}

json ReportSummary(const json& report) {
  json summary = json::object();
  for (const char* key : {"method", "markers_file", "model_file", "markerset_file", "frames", "frame_rate_hz",
                          "marker_rms_m", "max_error_m", "rms_jerk_rad_s3", "total_seconds", "missing_fraction",
                          "events", "data_quality", "contacts", "limits", "windows"}) {
    if (report.contains(key)) summary[key] = report[key];
  }
  // The per-joint statistics are for tables, not for the timeline.
  if (summary.contains("limits") && summary["limits"].is_object()) summary["limits"].erase("joints");
  return summary;
}

}  // namespace

bool ViewDataOptions::IsValid(std::string* error) const {
  if (!(rate >= 0) || !std::isfinite(rate)) {
    *error = "rate must be >= 0 Hz";
    return false;
  }
  if (!(bone_radius > 0) || !std::isfinite(bone_radius)) {
    *error = "bone_radius must be > 0 m";
    return false;
  }
  return true;
}

bool CheckFitMatchesModel(const kinematics::Model& model,
                          const Trajectory& trajectory,
                          const io::MarkerData& fitted,
                          const std::vector<double>& times,
                          double tolerance_m,
                          std::string* error) {
  if (trajectory.dof_names() != model.dof_names()) {
    *error = model.source() + ": the fit's trajectory has " + std::to_string(trajectory.num_dofs()) +
             " DOFs that are not this model's " + std::to_string(model.num_dofs()) +
             ": the fit was made with another model";
    return false;
  }
  if (fitted.num_markers() != model.num_markers()) {
    *error = fitted.source + ": " + std::to_string(fitted.num_markers()) + " fitted markers, the model has " +
             std::to_string(model.num_markers()) + ": the fit was made with another marker set";
    return false;
  }
  for (int j = 0; j < model.num_markers(); ++j) {
    if (fitted.names[j] != model.markers()[j].name) {
      *error = fitted.source + ": fitted marker " + std::to_string(j + 1) + " is '" + fitted.names[j] +
               "', the model's is '" + model.markers()[j].name + "': the fit was made with another marker set";
      return false;
    }
  }
  if (fitted.num_frames() != static_cast<int>(times.size())) {
    *error = fitted.source + ": " + std::to_string(fitted.num_frames()) + " frames, the fit has " +
             std::to_string(times.size());
    return false;
  }
  // A few frames spread over the clip are enough to tell another model's geometry.
  const int frames = fitted.num_frames();
  std::vector<double> check_times;
  std::vector<int> check_frames;
  for (int i = 0; i < 5 && frames > 0; ++i) {
    const int k = static_cast<int>(std::lround(static_cast<double>(i) * (frames - 1) / 4));
    check_frames.push_back(k);
    check_times.push_back(times[k]);
  }
  const Eigen::MatrixXd q = trajectory.Evaluate(check_times, 0);
  std::vector<Eigen::Vector3d> p_WM;
  for (size_t i = 0; i < check_frames.size(); ++i) {
    kinematics::MarkerPositions(model, q.row(i).transpose(), &p_WM);
    for (int j = 0; j < model.num_markers(); ++j) {
      const double distance = (p_WM[j] - fitted.position(check_frames[i], j)).norm();
      if (!(distance <= tolerance_m)) {
        *error = fitted.source + ": marker '" + model.markers()[j].name + "' at " +
                 std::to_string(times[check_frames[i]]) + " s is " + std::to_string(distance * 1e3) +
                 " mm from where " + model.source() +
                 " puts it: the fit was made with another model (or scale)";
        return false;
      }
    }
  }
  return true;
}

bool BuildViewData(const std::vector<ViewFit>& fits,
                   const ViewDataOptions& options,
                   std::string* out,
                   std::string* error) {
  if (!options.IsValid(error)) return false;
  json data = {{"version", 1}, {"length_step_m", kLengthStep}, {"unit_step", kUnitStep}, {"fits", json::array()}};
  for (const ViewFit& fit : fits) {
    if (fit.model == nullptr || fit.observations == nullptr || fit.trajectory == nullptr ||
        fit.observations->num_frames() < 1) {
      *error = "fit '" + fit.label + "': no model, observations or trajectory";
      return false;
    }
    const kinematics::Model& model = *fit.model;
    const Observations& observations = *fit.observations;
    json report = json::object();
    if (!fit.report_json.empty()) {
      report = json::parse(fit.report_json, nullptr, /*allow_exceptions=*/false);
      if (report.is_discarded() || !report.is_object()) {
        *error = "fit '" + fit.label + "': report.json is not a JSON object";
        return false;
      }
    }
    const int stride =
        options.rate > 0 ? std::max(1, static_cast<int>(std::lround(observations.rate / options.rate))) : 1;
    std::vector<int> frames;
    std::vector<double> times;
    for (int k = 0; k < observations.num_frames(); k += stride) {
      frames.push_back(k);
      times.push_back(observations.times[k]);
    }
    const Eigen::MatrixXd q = fit.trajectory->Evaluate(times, 0);
    const Eigen::MatrixXd qd = fit.trajectory->Evaluate(times, 1);
    const int num_markers = model.num_markers();
    json poses = json::array(), measured = json::array(), fitted = json::array(), errors = json::array(),
         frame_rms = json::array();
    kinematics::ModelData model_data(model);
    std::vector<const Eigen::Vector3d*> seen(num_markers);
    for (size_t i = 0; i < frames.size(); ++i) {
      kinematics::ForwardKinematics(model, q.row(i).transpose(), &model_data);
      for (int b = 0; b < model.num_bodies(); ++b) {
        const Eigen::Isometry3d& X_WB = model_data.X_WB[b];
        AppendSteps(X_WB.translation(), &poses);
        AppendQuaternion(X_WB.linear(), &poses);
      }
      std::fill(seen.begin(), seen.end(), nullptr);
      const int k = frames[i];
      for (int o = observations.frame_begin[k]; o < observations.frame_begin[k + 1]; ++o) {
        seen[observations.list[o].marker] = &observations.list[o].y_W;
      }
      double sum = 0;
      int count = 0;
      for (int j = 0; j < num_markers; ++j) {
        AppendSteps(model_data.p_WM[j], &fitted);
        if (seen[j] == nullptr) {
          for (int c = 0; c < 3; ++c) measured.push_back(nullptr);
          errors.push_back(nullptr);
          continue;
        }
        AppendSteps(*seen[j], &measured);
        const double e = (model_data.p_WM[j] - *seen[j]).norm();
        errors.push_back(Steps(e, kLengthStep));
        sum += e * e;
        ++count;
      }
      frame_rms.push_back(count > 0 ? Steps(std::sqrt(sum / count), kLengthStep) : 0);
    }
    json markers = json::array();
    for (const kinematics::Marker& marker : model.markers()) {
      markers.push_back({{"name", marker.name}, {"body", marker.body}, {"link", model.body(marker.body).name}});
    }
    data["fits"].push_back({{"label", fit.label},
                            {"rate_hz", observations.rate / stride},
                            {"times", times},
                            {"bodies", BodiesJson(model, fit.shapes, options.bone_radius)},
                            {"markers", markers},
                            {"poses", poses},
                            {"measured", measured},
                            {"fitted", fitted},
                            {"errors", errors},
                            {"frame_rms", frame_rms},
                            {"limit_events", LimitEvents(model, times, q, qd)},
                            {"report", ReportSummary(report)}});
  }
  *out = data.dump();
  return true;
}

std::string ViewPageHtml(const std::string& title, const std::string& data_json, const std::string& script) {
  std::string escaped_data;
  escaped_data.reserve(data_json.size() + 64);
  for (char c : data_json) {
    // '<' occurs in JSON only inside strings, where \u003c is the same character; without it no
    // "</script" or "<!--" can end or confuse the <script> element.
    if (c == '<') {
      escaped_data += "\\u003c";
    } else {
      escaped_data += c;
    }
  }
  std::string escaped_title;
  for (char c : title) {
    if (c == '<') escaped_title += "&lt;";
    else if (c == '>') escaped_title += "&gt;";
    else if (c == '&') escaped_title += "&amp;";
    else escaped_title += c;
  }
  return "<!DOCTYPE html>\n<html lang=\"en\">\n<head>\n<meta charset=\"utf-8\">\n"
         "<meta name=\"viewport\" content=\"width=device-width, initial-scale=1\">\n<title>" +
         escaped_title + "</title>\n</head>\n<body>\n<script type=\"application/json\" id=\"wavefit-data\">" +
         escaped_data + "</script>\n<script>" + script + "</script>\n</body>\n</html>\n";
}

}  // namespace wavefit::core
