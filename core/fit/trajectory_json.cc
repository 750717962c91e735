#include "core/fit/trajectory_json.h"

#include <climits>
#include <cstdint>
#include <fstream>
#include <iterator>
#include <nlohmann/json.hpp>
#include <stdexcept>

#include "core/io/atomic_file.h"

namespace wavefit::core {

namespace {

// A field that holds the wrong kind of value; its message names the field.
struct FieldError : std::runtime_error {
  using std::runtime_error::runtime_error;
};

// An int field: nlohmann's conversion of a float such as 1e30 to int is undefined behaviour, so
// only JSON integers within int's range are accepted.
int IntField(const nlohmann::json& json, const char* key) {
  const nlohmann::json& value = json.at(key);
  const bool fits = (value.is_number_unsigned() && value.get<std::uint64_t>() <= INT_MAX) ||
                    (value.is_number_integer() && !value.is_number_unsigned() &&
                     value.get<std::int64_t>() >= INT_MIN && value.get<std::int64_t>() <= INT_MAX);
  if (!fits) throw FieldError(std::string("'") + key + "' must be an integer");
  return static_cast<int>(value.get<std::int64_t>());
}

// coefficients.json of each implementation; a window of a blended file is written and read as a
// whole single-window object without "format".
nlohmann::json Write(const Trajectory& t) {
  nlohmann::json json;
  json["dof_names"] = t.dof_names();
  json["start_time_s"] = t.start_time();
  json["duration_s"] = t.duration();
  json["units"] = "radians, metres, seconds; base_r* is a rotation vector";
  if (const auto* basis_trajectory = dynamic_cast<const BasisTrajectory*>(&t)) {
    const basis::MultiresolutionBasis& basis = basis_trajectory->basis();
    const Eigen::MatrixXd& coefficients = basis_trajectory->coefficients();
    json["representation"] = "multiresolution";
    json["time_normalisation"] = "s = (t - start_time_s) / duration_s";
    json["degree"] = basis.degree();
    json["coarse_level"] = basis.coarse_level();
    json["max_level"] = basis.max_level();
    json["wavelet_scaling"] = "2^(coarse_level - level)";
    nlohmann::json functions = nlohmann::json::array();
    for (int a = 0; a < basis.num_active(); ++a) {
      const auto& id = basis.active()[a];
      std::vector<double> row(t.num_dofs());
      for (int d = 0; d < t.num_dofs(); ++d) row[d] = coefficients(a, d);
      functions.push_back({{"type", id.is_wavelet ? "wavelet" : "bspline"},
                           {"level", id.level},
                           {"index", id.index},
                           {"coefficients", row}});
    }
    json["functions"] = functions;
  } else if (const auto* sampled = dynamic_cast<const SampledTrajectory*>(&t)) {
    json["representation"] = "natural_cubic_spline";
    json["times_s"] = sampled->times();
    nlohmann::json rows = nlohmann::json::array();
    for (int i = 0; i < sampled->samples().rows(); ++i) {
      std::vector<double> row(t.num_dofs());
      for (int d = 0; d < t.num_dofs(); ++d) row[d] = sampled->samples()(i, d);
      rows.push_back(row);
    }
    json["samples"] = rows;
  } else {
    const auto& blended = dynamic_cast<const BlendedTrajectory&>(t);
    json["representation"] = "windows";
    json["blend"] =
        "on blends_s[i] = [a, b]: q = (1 - w) q_i + w q_(i+1), w = 10 x^3 - 15 x^4 + 6 x^5, "
        "x = (t - a) / (b - a); elsewhere the one window covering t";
    nlohmann::json blends = nlohmann::json::array();
    for (const auto& [a, b] : blended.blends()) blends.push_back({a, b});
    json["blends_s"] = blends;
    nlohmann::json windows = nlohmann::json::array();
    for (const auto& window : blended.windows()) windows.push_back(Write(*window));
    json["windows"] = windows;
  }
  return json;
}

bool Read(const nlohmann::json& json,
          const std::string& path,
          bool nested,
          std::shared_ptr<const Trajectory>* trajectory,
          std::string* error) {
  auto names = json.at("dof_names").get<std::vector<std::string>>();
  if (json.at("representation") == "multiresolution") {
    const int degree = IntField(json, "degree"), coarse = IntField(json, "coarse_level"),
              max = IntField(json, "max_level");
    if (degree < 1 || degree > 5 || coarse < 0 || max < coarse || max > 14) {
      *error = path + ": degree or levels out of range";
      return false;
    }
    basis::MultiresolutionBasis basis(degree, coarse, max);
    const auto& functions = json.at("functions");
    for (const auto& f : functions) {
      if (f.at("type") == "wavelet" && !basis.AddWavelet(IntField(f, "level"), IntField(f, "index"))) {
        *error = path + ": invalid or repeated wavelet in the active set";
        return false;
      }
    }
    if (basis.num_active() != static_cast<int>(functions.size())) {
      *error = path + ": active set does not match the coarse level";
      return false;
    }
    Eigen::MatrixXd coefficients(basis.num_active(), names.size());
    std::vector<bool> filled(basis.num_active(), false);
    for (const auto& f : functions) {
      const int row = f.at("type") == "wavelet" ? basis.ActiveIndex(IntField(f, "level"), IntField(f, "index"))
                                                : IntField(f, "index");
      const auto c = f.at("coefficients").get<std::vector<double>>();
      if (c.size() != names.size() || row < 0 || row >= basis.num_active()) {
        *error = path + ": coefficient row has the wrong size";
        return false;
      }
      // A function listed twice would leave another row unset.
      if (filled[row]) {
        *error = path + ": function " + std::to_string(row) + " of the active set is listed twice";
        return false;
      }
      filled[row] = true;
      for (size_t d = 0; d < c.size(); ++d) coefficients(row, d) = c[d];
    }
    const double duration = json.at("duration_s");
    if (!(duration > 0)) {
      *error = path + ": duration_s must be positive";
      return false;
    }
    *trajectory = std::make_shared<BasisTrajectory>(
        basis, coefficients, names, json.at("start_time_s"), duration);
    return true;
  }
  if (json.at("representation") == "windows") {
    if (nested) {
      *error = path + ": a window cannot itself be windowed";
      return false;
    }
    std::vector<std::shared_ptr<const Trajectory>> windows;
    for (const auto& w : json.at("windows")) {
      windows.emplace_back();
      if (!Read(w, path, /*nested=*/true, &windows.back(), error)) return false;
      if (windows.back()->dof_names() != names) {
        *error = path + ": a window's dof_names differ from the file's";
        return false;
      }
    }
    std::vector<std::pair<double, double>> blends;
    for (const auto& b : json.at("blends_s"))
      blends.push_back({b.at(0).get<double>(), b.at(1).get<double>()});
    if (windows.empty() || blends.size() + 1 != windows.size()) {
      *error = path + ": windows need one blend span between each two";
      return false;
    }
    for (size_t i = 0; i < blends.size(); ++i) {
      const auto& [a, b] = blends[i];
      const double end = windows[i]->end_time();
      if (!(a < b) || a < windows[i + 1]->start_time() - 1e-9 || b > end + 1e-9 ||
          (i + 1 < blends.size() && b > blends[i + 1].first)) {
        *error = path + ": blend span " + std::to_string(i) +
                 " is not inside the overlap of its windows";
        return false;
      }
    }
    *trajectory = std::make_shared<BlendedTrajectory>(std::move(windows), std::move(blends));
    return true;
  }
  auto times = json.at("times_s").get<std::vector<double>>();
  const auto& rows = json.at("samples");
  if (times.size() < 2 || rows.size() != times.size()) {
    *error = path + ": samples and times_s differ in length";
    return false;
  }
  Eigen::MatrixXd samples(times.size(), names.size());
  for (size_t i = 0; i < times.size(); ++i) {
    const auto row = rows[i].get<std::vector<double>>();
    if (row.size() != names.size() || (i > 0 && !(times[i] > times[i - 1]))) {
      *error = path + ": bad sample row " + std::to_string(i);
      return false;
    }
    for (size_t d = 0; d < row.size(); ++d) samples(i, d) = row[d];
  }
  *trajectory = std::make_shared<SampledTrajectory>(times, samples, names);
  return true;
}

}  // namespace

bool WriteTrajectoryJson(const Trajectory& trajectory,
                         const std::string& path,
                         std::string* error) {
  nlohmann::json json = Write(trajectory);
  json["format"] = "wavefit-trajectory-1";
  return io::WriteFileAtomically(path, json.dump(1) + "\n", error);
}

bool ReadTrajectoryJson(const std::string& path,
                        std::shared_ptr<const Trajectory>* trajectory,
                        std::string* error) {
  std::ifstream in(path, std::ios::binary);
  if (!in) {
    *error = path + ": cannot open file";
    return false;
  }
  const std::string text((std::istreambuf_iterator<char>(in)), std::istreambuf_iterator<char>());
  if (in.bad()) {
    *error = path + ": cannot read file";
    return false;
  }
  return ParseTrajectoryJson(text, path, trajectory, error);
}

bool ParseTrajectoryJson(const std::string& text,
                         const std::string& name,
                         std::shared_ptr<const Trajectory>* trajectory,
                         std::string* error) {
  try {
    const nlohmann::json json = nlohmann::json::parse(text);
    if (json.value("format", "") != "wavefit-trajectory-1") {
      *error = name + ": not a wavefit coefficients file (format field)";
      return false;
    }
    return Read(json, name, /*nested=*/false, trajectory, error);
  } catch (const FieldError& e) {
    *error = name + ": " + e.what();
    return false;
  } catch (const std::exception& e) {
    *error = name + ": invalid JSON: " + e.what();
    return false;
  }
}

}  // namespace wavefit::core
