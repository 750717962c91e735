#include "core/setup/internal/calibration_frames.h"

#include <algorithm>
#include <cctype>
#include <cmath>
#include <limits>
#include <map>
#include <sstream>

#include "kinematics/forward_kinematics.h"

namespace wavefit::core::internal {
namespace {

constexpr double kNaN = std::numeric_limits<double>::quiet_NaN();

// The name with its side token (l, r, left, right between underscores, any case) replaced by
// "<side>", or "" when it has none.
std::string SideFreeKey(const std::string& name) {
  std::vector<std::string> tokens;
  std::string token;
  std::istringstream in(name);
  while (std::getline(in, token, '_')) tokens.push_back(token);
  bool found = false;
  for (std::string& t : tokens) {
    std::string lower = t;
    std::transform(lower.begin(), lower.end(), lower.begin(), [](unsigned char c) { return std::tolower(c); });
    if (!found && (lower == "l" || lower == "r" || lower == "left" || lower == "right")) {
      t = "<side>";
      found = true;
    }
  }
  if (!found) return "";
  std::string key;
  for (size_t i = 0; i < tokens.size(); ++i) key += (i ? "_" : "") + tokens[i];
  return key;
}

}  // namespace

std::vector<ScaleGroup> MakeGroups(const kinematics::Model& model, bool symmetric) {
  std::vector<ScaleGroup> groups;
  std::map<std::string, int> by_key;
  for (int j = 0; j < model.num_joints(); ++j) {
    const double length = model.joint(j).X_PC.translation().norm();
    if (!(length > 1e-6)) continue;
    const std::string key = symmetric ? SideFreeKey(model.joint(j).name) : "";
    auto it = key.empty() ? by_key.end() : by_key.find(key);
    if (it != by_key.end()) {
      ScaleGroup& group = groups[it->second];
      group.name += "+" + model.joint(j).name;
      group.joints.push_back(j);
      group.length_before_m = std::hypot(group.length_before_m, length);
      continue;
    }
    if (!key.empty()) by_key[key] = static_cast<int>(groups.size());
    ScaleGroup group;
    group.name = model.joint(j).name;
    group.joints = {j};
    group.length_before_m = length;
    groups.push_back(group);
  }
  return groups;
}

void MarkerErrors(const kinematics::Model& model,
                  const Observations& obs,
                  const std::vector<Eigen::VectorXd>& poses,
                  double* rms,
                  double* mean_frame_rms,
                  std::vector<double>* marker_rms) {
  std::vector<Eigen::Vector3d> p_WM;
  double total = 0;
  int count = 0, frames = 0;
  double frame_sum = 0;
  std::vector<double> sum(model.num_markers(), 0.0);
  std::vector<int> n(model.num_markers(), 0);
  for (int k = 0; k < obs.num_frames(); ++k) {
    const int begin = obs.frame_begin[k], end = obs.frame_begin[k + 1];
    if (begin == end) continue;
    kinematics::MarkerPositions(model, poses[k], &p_WM);
    double frame_total = 0;
    for (int i = begin; i < end; ++i) {
      const Observation& o = obs.list[i];
      const double e2 = (p_WM[o.marker] - o.y_W).squaredNorm();
      frame_total += e2;
      sum[o.marker] += e2;
      n[o.marker]++;
    }
    total += frame_total;
    count += end - begin;
    frame_sum += std::sqrt(frame_total / (end - begin));
    ++frames;
  }
  *rms = count > 0 ? std::sqrt(total / count) : 0;
  *mean_frame_rms = frames > 0 ? frame_sum / frames : 0;
  marker_rms->assign(model.num_markers(), kNaN);
  for (int j = 0; j < model.num_markers(); ++j) {
    if (n[j] > 0) (*marker_rms)[j] = std::sqrt(sum[j] / n[j]);
  }
}

std::vector<int> CalibrationFrames(const Observations& observations, int max_frames) {
  std::vector<int> candidates, frames;
  for (int k = 0; k < observations.num_frames(); ++k) {
    if (observations.frame_begin[k + 1] - observations.frame_begin[k] >= 3) candidates.push_back(k);
  }
  const int n = std::min<int>(max_frames, static_cast<int>(candidates.size()));
  for (int i = 0; i < n; ++i) {
    const size_t index =
        n == 1 ? 0 : static_cast<size_t>(std::llround(static_cast<double>(i) * (candidates.size() - 1) / (n - 1)));
    frames.push_back(candidates[index]);
  }
  return frames;
}

Observations SubsetOfFrames(const Observations& observations, const std::vector<int>& frames) {
  Observations sub;
  sub.rate = observations.rate;
  sub.num_model_markers = observations.num_model_markers;
  sub.frame_begin.push_back(0);
  for (int k : frames) {
    sub.times.push_back(observations.times[k]);
    for (int i = observations.frame_begin[k]; i < observations.frame_begin[k + 1]; ++i) {
      Observation o = observations.list[i];
      o.frame = static_cast<int>(sub.times.size()) - 1;
      sub.list.push_back(o);
    }
    sub.frame_begin.push_back(static_cast<int>(sub.list.size()));
  }
  return sub;
}

void AverageStandingFrame(const kinematics::Model& model,
                          const Observations& sub,
                          const std::vector<Eigen::VectorXd>& poses,
                          Observations* one,
                          Eigen::VectorXd* pose) {
  const int num_frames = sub.num_frames();
  std::vector<Eigen::Vector3d> sum(model.num_markers(), Eigen::Vector3d::Zero());
  std::vector<int> count(model.num_markers(), 0);
  std::vector<Eigen::Isometry3d> X_WR(num_frames);
  for (int k = 0; k < num_frames; ++k) {
    X_WR[k] = kinematics::BasePose(poses[k].head<3>(), poses[k].segment<3>(3));
  }
  for (const Observation& o : sub.list) {
    sum[o.marker] += X_WR[o.frame].inverse() * o.y_W;
    count[o.marker]++;
  }
  *one = Observations();
  one->rate = sub.rate;
  one->num_model_markers = sub.num_model_markers;
  one->times = {sub.times[num_frames / 2]};
  one->frame_begin = {0};
  for (int j = 0; j < model.num_markers(); ++j) {
    if (count[j] == 0) continue;
    Observation o;
    o.frame = 0;
    o.marker = j;
    o.y_W = X_WR[num_frames / 2] * (sum[j] / count[j]);
    one->list.push_back(o);
  }
  one->frame_begin.push_back(static_cast<int>(one->list.size()));
  *pose = poses[num_frames / 2];
}

double JointRange(const kinematics::Model& model, const std::vector<Eigen::VectorXd>& poses) {
  std::vector<double> ranges;
  for (int dof = 6; dof < model.num_dofs(); ++dof) {
    std::vector<double> values;
    for (const Eigen::VectorXd& q : poses) values.push_back(q[dof]);
    std::sort(values.begin(), values.end());
    const size_t low = values.size() / 20, high = values.size() - 1 - values.size() / 20;
    ranges.push_back(values[high] - values[low]);
  }
  if (ranges.empty()) return 0;
  std::sort(ranges.begin(), ranges.end());
  return ranges[std::min(ranges.size() - 1, ranges.size() * 9 / 10)];
}

bool CheckObservations(const kinematics::Model& model,
                       const Observations& observations,
                       const std::string& what,
                       std::string* error) {
  if (observations.num_model_markers != model.num_markers() ||
      static_cast<int>(observations.frame_begin.size()) != observations.num_frames() + 1) {
    *error = what + " observations do not belong to this model's marker set";
    return false;
  }
  for (const Observation& o : observations.list) {
    if (o.marker < 0 || o.marker >= model.num_markers() || !o.y_W.allFinite()) {
      *error = what + " observations hold a bad marker index or a non-finite position";
      return false;
    }
  }
  return true;
}

}  // namespace wavefit::core::internal
