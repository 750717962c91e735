#include "residuals/contact_schedule.h"

#include "core/io/read_file.h"

#include <algorithm>
#include <cerrno>
#include <cmath>
#include <cstdlib>
#include <limits>
#include <sstream>

namespace wavefit::residuals {
namespace {

std::string Trim(const std::string& s) {
  const size_t begin = s.find_first_not_of(" \t\r");
  if (begin == std::string::npos) return "";
  const size_t end = s.find_last_not_of(" \t\r");
  return s.substr(begin, end - begin + 1);
}

std::vector<std::string> SplitFields(const std::string& line) {
  std::vector<std::string> fields;
  std::string field;
  std::istringstream in(line);
  while (std::getline(in, field, ',')) fields.push_back(Trim(field));
  if (!line.empty() && line.back() == ',') fields.push_back("");
  return fields;
}

bool ParseNumber(const std::string& text, double* value) {
  if (text.empty()) return false;
  errno = 0;
  char* end = nullptr;
  *value = std::strtod(text.c_str(), &end);
  return errno == 0 && end == text.c_str() + text.size() && std::isfinite(*value);
}

bool Positive(double value) { return value > 0 && std::isfinite(value); }

}  // namespace

bool StanceDetectionOptions::IsValid(std::string* error) const {
  if (!Positive(enter_height) || !(exit_height >= enter_height) || !std::isfinite(exit_height)) {
    *error = "enter_height must be > 0 and exit_height >= enter_height";
    return false;
  }
  if (!Positive(enter_speed) || !(exit_speed >= enter_speed) || !std::isfinite(exit_speed)) {
    *error = "enter_speed must be > 0 and exit_speed >= enter_speed";
    return false;
  }
  if (!(min_duration >= 0) || !std::isfinite(min_duration)) {
    *error = "min_duration must be >= 0";
    return false;
  }
  if (!(level_quantile >= 0 && level_quantile < 1)) {
    *error = "level_quantile must be in [0, 1)";
    return false;
  }
  return true;
}

namespace {

// The markers' positions per frame (NaN where occluded), their lowest levels along `up` and
// their velocities.
struct MarkerTracks {
  std::vector<std::vector<Eigen::Vector3d>> p;
  std::vector<double> level;
  const Observations* observations = nullptr;

  // By central differences where both neighbours are seen, one-sided at gaps and ends; NaN
  // where neither neighbour is.
  Eigen::Vector3d Velocity(int m, int k) const {
    const int frames = static_cast<int>(p[m].size());
    const int a = (k > 0 && p[m][k - 1].allFinite()) ? k - 1 : k;
    const int b = (k + 1 < frames && p[m][k + 1].allFinite()) ? k + 1 : k;
    const double dt = observations->times[b] - observations->times[a];
    if (a == b || !(dt > 0)) return Eigen::Vector3d::Constant(std::numeric_limits<double>::quiet_NaN());
    return (p[m][b] - p[m][a]) / dt;
  }
};

MarkerTracks Tracks(const Observations& observations,
                    const std::vector<int>& markers,
                    const Eigen::Vector3d& up,
                    double level_quantile) {
  const int frames = observations.num_frames();
  const int count = static_cast<int>(markers.size());
  const double nan = std::numeric_limits<double>::quiet_NaN();
  MarkerTracks tracks;
  tracks.observations = &observations;
  tracks.p.assign(count, std::vector<Eigen::Vector3d>(frames, Eigen::Vector3d::Constant(nan)));
  for (const Observation& o : observations.list) {
    const auto it = std::find(markers.begin(), markers.end(), o.marker);
    if (it != markers.end() && o.frame >= 0 && o.frame < frames && o.y_W.allFinite())
      tracks.p[it - markers.begin()][o.frame] = o.y_W;
  }
  // Each marker's lowest level: a low quantile of its heights, robust to a stray low sample.
  tracks.level.assign(count, nan);
  for (int m = 0; m < count; ++m) {
    std::vector<double> z;
    for (const auto& y : tracks.p[m])
      if (y.allFinite()) z.push_back(up.dot(y));
    if (z.empty()) continue;
    const size_t k = static_cast<size_t>(level_quantile * (z.size() - 1));
    std::nth_element(z.begin(), z.begin() + k, z.end());
    tracks.level[m] = z[k];
  }
  return tracks;
}

}  // namespace

Eigen::Vector3d EstimateGroundVelocity(const Observations& observations,
                                       const std::vector<int>& markers,
                                       const Eigen::Vector3d& up,
                                       const StanceDetectionOptions& options,
                                       double min_speed) {
  const MarkerTracks tracks = Tracks(observations, markers, up, options.level_quantile);
  std::vector<double> v[3];
  for (size_t m = 0; m < markers.size(); ++m) {
    if (!std::isfinite(tracks.level[m])) continue;
    for (int k = 0; k < observations.num_frames(); ++k) {
      const Eigen::Vector3d& y = tracks.p[m][k];
      if (!y.allFinite() || up.dot(y) - tracks.level[m] > options.enter_height) continue;
      Eigen::Vector3d velocity = tracks.Velocity(static_cast<int>(m), k);
      if (!velocity.allFinite()) continue;
      velocity -= up.dot(velocity) * up;
      for (int i = 0; i < 3; ++i) v[i].push_back(velocity[i]);
    }
  }
  if (v[0].empty()) return Eigen::Vector3d::Zero();
  Eigen::Vector3d median;
  for (int i = 0; i < 3; ++i) {
    std::nth_element(v[i].begin(), v[i].begin() + v[i].size() / 2, v[i].end());
    median[i] = v[i][v[i].size() / 2];
  }
  return median.norm() < min_speed ? Eigen::Vector3d::Zero() : median;
}

std::vector<StanceInterval> DetectStances(const Observations& observations,
                                          const std::vector<int>& markers,
                                          const Eigen::Vector3d& up,
                                          const Eigen::Vector3d& ground_velocity,
                                          const StanceDetectionOptions& options) {
  const int frames = observations.num_frames();
  const int count = static_cast<int>(markers.size());
  std::vector<StanceInterval> stances;
  if (frames == 0 || count == 0) return stances;
  const MarkerTracks tracks = Tracks(observations, markers, up, options.level_quantile);
  const auto& p = tracks.p;
  const auto& level = tracks.level;
  auto speed = [&](int m, int k) { return (tracks.Velocity(m, k) - ground_velocity).norm(); };
  auto some_marker_within = [&](int k, double height, double max_speed) {
    for (int m = 0; m < count; ++m) {
      if (!p[m][k].allFinite() || !std::isfinite(level[m])) continue;
      const double v = speed(m, k);
      if (up.dot(p[m][k]) - level[m] <= height && std::isfinite(v) && v <= max_speed) return true;
    }
    return false;
  };
  bool in_stance = false;
  StanceInterval current;
  for (int k = 0; k < frames; ++k) {
    bool seen = false;
    for (int m = 0; m < count; ++m) seen |= p[m][k].allFinite();
    // A frame where the foot is not seen keeps the state it had.
    bool next = in_stance;
    if (seen) {
      next = in_stance ? some_marker_within(k, options.exit_height, options.exit_speed)
                       : some_marker_within(k, options.enter_height, options.enter_speed);
    }
    if (next && !in_stance) current.first = k;
    if (!next && in_stance) {
      current.last = k - 1;
      stances.push_back(current);
    }
    in_stance = next;
  }
  if (in_stance) {
    current.last = frames - 1;
    stances.push_back(current);
  }
  // Drop the short ones: a foot brushing the floor in a swing, a marker's jitter.
  const double tolerance = 1e-9;
  stances.erase(std::remove_if(stances.begin(),
                               stances.end(),
                               [&](const StanceInterval& s) {
                                 return observations.times[s.last] -
                                            observations.times[s.first] <
                                        options.min_duration - tolerance;
                               }),
                stances.end());
  return stances;
}

bool ParseContactSchedule(const std::string& text,
                          const std::string& source_name,
                          std::vector<ScheduledStance>* stances,
                          std::string* error) {
  std::vector<ScheduledStance> rows;
  std::istringstream in(text);
  std::string line;
  int number = 0;
  bool have_header = false;
  auto fail = [&](const std::string& what) {
    *error = source_name + ":" + std::to_string(number) + ": " + what;
    return false;
  };
  while (std::getline(in, line)) {
    ++number;
    const std::string trimmed = Trim(line);
    if (trimmed.empty() || trimmed[0] == '#') continue;
    if (trimmed.find('\0') != std::string::npos) return fail("contains a NUL byte");
    const std::vector<std::string> fields = SplitFields(trimmed);
    if (!have_header) {
      if (fields != std::vector<std::string>{"foot", "start_s", "end_s"})
        return fail("the header must be 'foot,start_s,end_s'");
      have_header = true;
      continue;
    }
    if (fields.size() != 3)
      return fail("expected 3 fields (foot,start_s,end_s), got " + std::to_string(fields.size()));
    ScheduledStance row;
    row.foot = fields[0];
    if (row.foot.empty()) return fail("empty foot");
    if (!ParseNumber(fields[1], &row.start)) return fail("start_s '" + fields[1] + "' is not a finite number");
    if (!ParseNumber(fields[2], &row.end)) return fail("end_s '" + fields[2] + "' is not a finite number");
    if (row.start > row.end) return fail("start_s is after end_s");
    rows.push_back(row);
  }
  if (!have_header) {
    *error = source_name + ": no header 'foot,start_s,end_s' (empty schedule)";
    return false;
  }
  *stances = std::move(rows);
  return true;
}

bool ReadContactSchedule(const std::string& path,
                         std::vector<ScheduledStance>* stances,
                         std::string* error) {
  std::string text;
  if (!io::ReadTextFile(path, &text, error, "the contact schedule")) return false;
  return ParseContactSchedule(text, path, stances, error);
}

std::vector<StanceInterval> ScheduledIntervals(const std::vector<ScheduledStance>& stances,
                                               const std::string& foot,
                                               const std::vector<double>& frame_times) {
  std::vector<char> in(frame_times.size(), 0);
  for (const ScheduledStance& s : stances) {
    if (s.foot != foot) continue;
    const auto first = std::lower_bound(frame_times.begin(), frame_times.end(), s.start);
    const auto last = std::upper_bound(frame_times.begin(), frame_times.end(), s.end);
    for (auto it = first; it < last; ++it) in[it - frame_times.begin()] = 1;
  }
  std::vector<StanceInterval> intervals;
  for (int k = 0; k < static_cast<int>(in.size()); ++k) {
    if (!in[k]) continue;
    if (!intervals.empty() && intervals.back().last == k - 1) {
      intervals.back().last = k;
    } else {
      intervals.push_back({k, k});
    }
  }
  return intervals;
}

}  // namespace wavefit::residuals
