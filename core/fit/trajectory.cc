#include "core/fit/trajectory.h"

#include <glog/logging.h>

#include <algorithm>
#include <array>
#include <charconv>
#include <cmath>

#include "core/fit/blend.h"
#include "core/io/atomic_file.h"
#include "core/io/csv.h"

namespace wavefit::core {

namespace {

// Natural cubic spline moments M_i = q''(t_i) per column (Thomas algorithm).
Eigen::MatrixXd NaturalSplineMoments(const std::vector<double>& t, const Eigen::MatrixXd& y) {
  const int n = static_cast<int>(t.size());
  Eigen::MatrixXd m = Eigen::MatrixXd::Zero(n, y.cols());
  if (n < 3) return m;
  std::vector<double> diag(n, 1.0), upper(n, 0.0), lower(n, 0.0);
  Eigen::MatrixXd rhs = Eigen::MatrixXd::Zero(n, y.cols());
  for (int i = 1; i < n - 1; ++i) {
    const double h0 = t[i] - t[i - 1], h1 = t[i + 1] - t[i];
    lower[i] = h0 / 6;
    diag[i] = (h0 + h1) / 3;
    upper[i] = h1 / 6;
    rhs.row(i) = (y.row(i + 1) - y.row(i)) / h1 - (y.row(i) - y.row(i - 1)) / h0;
  }
  for (int i = 1; i < n; ++i) {
    const double w = lower[i] / diag[i - 1];
    diag[i] -= w * upper[i - 1];
    rhs.row(i) -= w * rhs.row(i - 1);
  }
  m.row(n - 1) = rhs.row(n - 1) / diag[n - 1];
  for (int i = n - 2; i >= 0; --i) m.row(i) = (rhs.row(i) - upper[i] * m.row(i + 1)) / diag[i];
  return m;
}

}  // namespace

BasisTrajectory::BasisTrajectory(const basis::MultiresolutionBasis& basis,
                                 const Eigen::MatrixXd& coefficients,
                                 std::vector<std::string> dof_names,
                                 double start_time,
                                 double duration)
    : Trajectory(std::move(dof_names), start_time, duration),
      basis_(basis),
      coefficients_(coefficients) {
  CHECK_EQ(coefficients.rows(), basis.num_active());
  CHECK_EQ(coefficients.cols(), num_dofs());
  CHECK_GT(duration, 0.0);
}

Eigen::MatrixXd BasisTrajectory::Evaluate(const std::vector<double>& times, int derivative) const {
  CHECK(derivative >= 0 && derivative <= 2) << "derivative " << derivative;
  // Splines of degree m (a linear fit, say) have zero derivatives above m almost everywhere;
  // callers ask for velocity and acceleration whatever the degree, so answer them.
  if (derivative > basis_.degree()) return Eigen::MatrixXd::Zero(times.size(), num_dofs());
  Eigen::MatrixXd values(times.size(), num_dofs());
  std::vector<int> functions;
  std::vector<double> phi;
  const double scale = std::pow(1.0 / duration(), derivative);
  for (size_t i = 0; i < times.size(); ++i) {
    const double s = std::clamp((times[i] - start_time()) / duration(), 0.0, 1.0);
    basis_.EvaluateNonzero(s, derivative, &functions, &phi);
    Eigen::RowVectorXd q = Eigen::RowVectorXd::Zero(num_dofs());
    for (size_t a = 0; a < functions.size(); ++a) q += phi[a] * coefficients_.row(functions[a]);
    values.row(i) = scale * q;
  }
  return values;
}

namespace {

double CheckedSpan(const std::vector<double>& times) {
  CHECK_GE(times.size(), 2u);
  return times.back() - times.front();
}

}  // namespace

SampledTrajectory::SampledTrajectory(std::vector<double> times,
                                     const Eigen::MatrixXd& samples,
                                     std::vector<std::string> dof_names)
    : Trajectory(std::move(dof_names), times.empty() ? 0 : times.front(), CheckedSpan(times)),
      times_(std::move(times)),
      samples_(samples),
      second_derivatives_(NaturalSplineMoments(times_, samples)) {
  CHECK_EQ(samples.rows(), static_cast<int>(times_.size()));
  CHECK_EQ(samples.cols(), num_dofs());
}

Eigen::MatrixXd SampledTrajectory::Evaluate(const std::vector<double>& times,
                                            int derivative) const {
  CHECK(derivative >= 0 && derivative <= 2) << "derivative " << derivative;
  Eigen::MatrixXd values(times.size(), num_dofs());
  const int n = static_cast<int>(times_.size());
  for (size_t i = 0; i < times.size(); ++i) {
    const double t = std::clamp(times[i], times_.front(), times_.back());
    const int k = std::clamp(
        static_cast<int>(std::upper_bound(times_.begin(), times_.end(), t) - times_.begin()) - 1,
        0,
        n - 2);
    const double h = times_[k + 1] - times_[k];
    const double a = (times_[k + 1] - t) / h, b = (t - times_[k]) / h;
    const auto& y0 = samples_.row(k);
    const auto& y1 = samples_.row(k + 1);
    const auto& m0 = second_derivatives_.row(k);
    const auto& m1 = second_derivatives_.row(k + 1);
    if (derivative == 0) {
      values.row(i) = a * y0 + b * y1 + ((a * a * a - a) * m0 + (b * b * b - b) * m1) * (h * h / 6);
    } else if (derivative == 1) {
      values.row(i) = (y1 - y0) / h + ((3 * b * b - 1) * m1 - (3 * a * a - 1) * m0) * (h / 6);
    } else {
      values.row(i) = a * m0 + b * m1;
    }
  }
  return values;
}

namespace {

const std::vector<std::string>& FirstDofNames(
    const std::vector<std::shared_ptr<const Trajectory>>& windows) {
  CHECK(!windows.empty() && windows[0] != nullptr);
  return windows[0]->dof_names();
}

}  // namespace

BlendedTrajectory::BlendedTrajectory(std::vector<std::shared_ptr<const Trajectory>> windows,
                                     std::vector<std::pair<double, double>> blends)
    : Trajectory(FirstDofNames(windows),
                 windows.front()->start_time(),
                 windows.back()->end_time() - windows.front()->start_time()),
      windows_(std::move(windows)),
      blends_(std::move(blends)) {
  CHECK_EQ(blends_.size() + 1, windows_.size());
  for (size_t i = 0; i < windows_.size(); ++i) {
    CHECK(windows_[i] != nullptr) << "window " << i;
    CHECK(dynamic_cast<const BlendedTrajectory*>(windows_[i].get()) == nullptr)
        << "window " << i << " is itself blended";
    CHECK(windows_[i]->dof_names() == dof_names()) << "window " << i << " has other DOFs";
  }
  for (size_t i = 0; i < blends_.size(); ++i) {
    CHECK_LT(blends_[i].first, blends_[i].second) << "blend " << i;
    CHECK_GE(blends_[i].first, windows_[i + 1]->start_time() - 1e-9) << "blend " << i;
    CHECK_LE(blends_[i].second, windows_[i]->end_time() + 1e-9) << "blend " << i;
    if (i + 1 < blends_.size()) CHECK_LE(blends_[i].second, blends_[i + 1].first) << "blend " << i;
  }
}

Eigen::MatrixXd BlendedTrajectory::Evaluate(const std::vector<double>& times,
                                            int derivative) const {
  CHECK(derivative >= 0 && derivative <= 2) << "derivative " << derivative;
  Eigen::MatrixXd values(times.size(), num_dofs());
  // Each time is either covered by one window alone or lies in one blend span. Times are
  // gathered per window (alone) and per blend so that each window is evaluated in one call.
  const int n = static_cast<int>(windows_.size());
  std::vector<std::vector<int>> alone(n), blended(n - 1);
  for (size_t i = 0; i < times.size(); ++i) {
    const double t = std::clamp(times[i], start_time(), end_time());
    int lo = 0, hi = n - 1;  // k = the number of blends starting at or before t
    while (lo < hi) {
      const int mid = (lo + hi) / 2;
      if (blends_[mid].first <= t)
        lo = mid + 1;
      else
        hi = mid;
    }
    const int k = lo;
    if (k > 0 && t < blends_[k - 1].second)
      blended[k - 1].push_back(static_cast<int>(i));
    else
      alone[k].push_back(static_cast<int>(i));
  }
  auto pick = [&](const std::vector<int>& indices) {
    std::vector<double> picked(indices.size());
    for (size_t j = 0; j < indices.size(); ++j) picked[j] = times[indices[j]];
    return picked;
  };
  for (int w = 0; w < n; ++w) {
    if (alone[w].empty()) continue;
    const Eigen::MatrixXd v = windows_[w]->Evaluate(pick(alone[w]), derivative);
    for (size_t j = 0; j < alone[w].size(); ++j) values.row(alone[w][j]) = v.row(j);
  }
  for (int b = 0; b + 1 < n; ++b) {
    if (blended[b].empty()) continue;
    const std::vector<double> picked = pick(blended[b]);
    const auto [t0, t1] = blends_[b];
    // Leibniz: (1 - w) qa + w qb = qa + w (qb - qa); the d-th derivative is
    // qa^(d) + sum_j C(d, j) w^(j) (qb - qa)^(d - j).
    Eigen::MatrixXd difference[3];
    for (int d = 0; d <= derivative; ++d) {
      difference[d] = windows_[b + 1]->Evaluate(picked, d) - windows_[b]->Evaluate(picked, d);
    }
    const Eigen::MatrixXd base = windows_[b]->Evaluate(picked, derivative);
    for (size_t j = 0; j < picked.size(); ++j) {
      const std::array<double, 3> w = BlendWeights(picked[j], t0, t1);
      const int binomial[3][3] = {{1, 0, 0}, {1, 1, 0}, {1, 2, 1}};
      Eigen::RowVectorXd row = base.row(j);
      for (int order = 0; order <= derivative; ++order) {
        row += binomial[derivative][order] * w[order] * difference[derivative - order].row(j);
      }
      values.row(blended[b][j]) = row;
    }
  }
  return values;
}

bool WriteTrajectoryCsv(const std::string& path,
                        const std::vector<std::string>& names,
                        const std::vector<double>& times,
                        const Eigen::MatrixXd& values,
                        std::string* error) {
  CHECK_EQ(values.rows(), static_cast<int>(times.size()));
  CHECK_EQ(values.cols(), static_cast<int>(names.size()));
  std::string text = "time";
  for (const auto& name : names) text += "," + name;
  text += "\n";
  // std::to_chars writes what printf's %.9g writes in the C locale, several times faster.
  char buffer[64];
  auto append = [&](double value) {
    const std::to_chars_result end =
        std::to_chars(buffer, buffer + sizeof(buffer), value, std::chars_format::general, 9);
    text.append(buffer, end.ptr);
  };
  text.reserve(text.size() + times.size() * (values.cols() + 1) * 16);
  for (size_t i = 0; i < times.size(); ++i) {
    append(times[i]);
    for (int d = 0; d < values.cols(); ++d) {
      text += ',';
      append(values(i, d));
    }
    text += '\n';
  }
  return io::WriteFileAtomically(path, text, error);
}

bool ReadTrajectoryCsv(const std::string& path,
                       std::vector<std::string>* names,
                       std::vector<double>* times,
                       Eigen::MatrixXd* values,
                       std::string* error) {
  io::CsvTable table;
  if (!io::ReadCsv(path, &table, error)) return false;
  if (table.header.empty() || table.header[0] != "time") {
    *error = path + ": first column must be 'time'";
    return false;
  }
  names->assign(table.header.begin() + 1, table.header.end());
  times->clear();
  values->resize(table.rows.size(), names->size());
  for (size_t r = 0; r < table.rows.size(); ++r) {
    for (size_t c = 0; c < table.header.size(); ++c) {
      double v;
      if (!io::ParseDouble(table.rows[r][c], &v)) {
        *error = table.ErrorAt(
            r, "bad number in column '" + table.header[c] + "': '" + table.rows[r][c] + "'");
        return false;
      }
      if (c == 0)
        times->push_back(v);
      else
        (*values)(r, c - 1) = v;
    }
  }
  return true;
}

}  // namespace wavefit::core
