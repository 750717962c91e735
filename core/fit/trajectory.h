#pragma once

// A joint-space trajectory q(t) over DOFs named like kinematics::Model::dof_names(): one small
// interface (values and analytic derivatives at any time, the time span) with three
// implementations:
//  - BasisTrajectory: the paper's eq. (9), q(t) = sum_a c_a phi_a(s), s = (t - start) / duration,
//    over the active functions of a MultiresolutionBasis (the batch methods);
//  - SampledTrajectory: per-frame values joined by natural cubic splines (the per-frame IK,
//    "interpolating the recovered joints", paper §2);
//  - BlendedTrajectory: overlapping per-window trajectories (the windowed fit of long clips)
//    stitched by blending: on blend span [a, b] between windows i and i + 1,
//    q = (1 - w) q_i + w q_(i+1), w(x) = 10 x^3 - 15 x^4 + 6 x^5, x = (t - a) / (b - a).
//    w', w'' vanish at x = 0 and 1, so q, q' and q'' are continuous at a and b whenever the
//    windows are C^2 (cubic bases are): the stitched trajectory is exactly C^2.
// Units: radians and metres, times in seconds; derivative d is per s^d. Trajectories are
// immutable, so they are shared as std::shared_ptr<const Trajectory>. coefficients.json is in
// core/fit/trajectory_json.h.

#include <Eigen/Core>
#include <memory>
#include <string>
#include <utility>
#include <vector>

#include "basis/multiresolution_basis.h"

namespace wavefit::core {

class Trajectory {
 public:
  virtual ~Trajectory() = default;

  const std::vector<std::string>& dof_names() const { return dof_names_; }
  int num_dofs() const { return static_cast<int>(dof_names_.size()); }
  double start_time() const { return start_time_; }
  double end_time() const { return start_time_ + duration_; }
  double duration() const { return duration_; }

  /// q, q' or q'' (derivative 0, 1, 2) at each time: rows = times, columns = DOFs. Times outside
  /// [start_time, end_time] are clamped.
  virtual Eigen::MatrixXd Evaluate(const std::vector<double>& times, int derivative) const = 0;

 protected:
  Trajectory(std::vector<std::string> dof_names, double start_time, double duration)
      : dof_names_(std::move(dof_names)), start_time_(start_time), duration_(duration) {}

 private:
  std::vector<std::string> dof_names_;
  double start_time_;
  double duration_;
};

class BasisTrajectory final : public Trajectory {
 public:
  /// @param coefficients basis.num_active() x dof_names.size(). @pre duration > 0.
  BasisTrajectory(const basis::MultiresolutionBasis& basis,
                  const Eigen::MatrixXd& coefficients,
                  std::vector<std::string> dof_names,
                  double start_time,
                  double duration);
  Eigen::MatrixXd Evaluate(const std::vector<double>& times, int derivative) const override;
  const basis::MultiresolutionBasis& basis() const { return basis_; }
  const Eigen::MatrixXd& coefficients() const { return coefficients_; }

 private:
  basis::MultiresolutionBasis basis_;
  Eigen::MatrixXd coefficients_;  // active functions x DOFs
};

class SampledTrajectory final : public Trajectory {
 public:
  /// @param samples one row per time (times strictly increasing, at least 2).
  SampledTrajectory(std::vector<double> times,
                    const Eigen::MatrixXd& samples,
                    std::vector<std::string> dof_names);
  Eigen::MatrixXd Evaluate(const std::vector<double>& times, int derivative) const override;
  const std::vector<double>& times() const { return times_; }
  const Eigen::MatrixXd& samples() const { return samples_; }

 private:
  std::vector<double> times_;
  Eigen::MatrixXd samples_;             // times x DOFs
  Eigen::MatrixXd second_derivatives_;  // natural spline moments, times x DOFs
};

class BlendedTrajectory final : public Trajectory {
 public:
  /// @param windows basis or sampled trajectories over the same DOFs, in time order (at least 1).
  /// @param blends the (a, b) seconds of each seam, windows.size() - 1 of them, with
  ///   window i+1's start <= a < b <= window i's end and each b <= the next seam's a.
  BlendedTrajectory(std::vector<std::shared_ptr<const Trajectory>> windows,
                    std::vector<std::pair<double, double>> blends);
  Eigen::MatrixXd Evaluate(const std::vector<double>& times, int derivative) const override;
  const std::vector<std::shared_ptr<const Trajectory>>& windows() const { return windows_; }
  const std::vector<std::pair<double, double>>& blends() const { return blends_; }

 private:
  std::vector<std::shared_ptr<const Trajectory>> windows_;
  std::vector<std::pair<double, double>> blends_;  // seam spans, s
};

/// Writes `time,<names...>` then one row per time, `%.9g`, atomically.
bool WriteTrajectoryCsv(const std::string& path,
                        const std::vector<std::string>& names,
                        const std::vector<double>& times,
                        const Eigen::MatrixXd& values,
                        std::string* error);

/// Reads a trajectory CSV (header `time,<names>`): times and one row of values per line.
bool ReadTrajectoryCsv(const std::string& path,
                       std::vector<std::string>* names,
                       std::vector<double>* times,
                       Eigen::MatrixXd* values,
                       std::string* error);

}  // namespace wavefit::core
