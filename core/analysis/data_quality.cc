#include "core/analysis/data_quality.h"

#include <Eigen/Eigenvalues>
#include <algorithm>
#include <cmath>
#include <cstdio>
#include <limits>
#include <sstream>
#include <tuple>

#include "core/fit/frame_ik.h"
#include "core/io/marker_matching.h"
#include "core/io/trc.h"
#include "kinematics/forward_kinematics.h"

namespace wavefit::core {

bool DataQualityOptions::IsValid(std::string* error) const {
  std::ostringstream message;
  if (!std::isfinite(min_outlier_m) || min_outlier_m <= 0) {
    message << "min_outlier_m must be finite and > 0, got " << min_outlier_m;
  } else if (!std::isfinite(outlier_factor) || outlier_factor < 0) {
    message << "outlier_factor must be finite and >= 0, got " << outlier_factor;
  } else if (neighbourhood_frames < 1) {
    message << "neighbourhood_frames must be >= 1, got " << neighbourhood_frames;
  } else if (!std::isfinite(pair_radius_m) || pair_radius_m < 0) {
    message << "pair_radius_m must be finite and >= 0, got " << pair_radius_m;
  } else if (min_swap_frames < 1) {
    message << "min_swap_frames must be >= 1, got " << min_swap_frames;
  } else if (!std::isfinite(rank_tolerance) || rank_tolerance < 0 || rank_tolerance >= 1) {
    message << "rank_tolerance must be in [0, 1), got " << rank_tolerance;
  } else if (!std::isfinite(min_dropout_s) || min_dropout_s < 0) {
    message << "min_dropout_s must be finite and >= 0, got " << min_dropout_s;
  } else {
    return true;
  }
  *error = message.str();
  return false;
}

namespace {

double Median(std::vector<double> values) {
  if (values.empty()) return 0;
  const size_t middle = values.size() / 2;
  std::nth_element(values.begin(), values.begin() + middle, values.end());
  return values[middle];
}

// The clip's samples laid out by frame and model marker, with the fitted positions.
struct SampleGrid {
  int frames = 0;
  int markers = 0;
  std::vector<int> observation;            // [k * markers + j]: index into observations.list, or -1
  std::vector<Eigen::Vector3d> predicted;  // [k * markers + j]: h_j(q(t_k))

  size_t at(int k, int j) const { return static_cast<size_t>(k) * markers + j; }
  bool visible(int k, int j) const { return observation[at(k, j)] >= 0; }
};

SampleGrid MakeGrid(const kinematics::Model& model, const Observations& observations, const Eigen::MatrixXd& q) {
  SampleGrid grid;
  grid.frames = observations.num_frames();
  grid.markers = model.num_markers();
  grid.observation.assign(static_cast<size_t>(grid.frames) * grid.markers, -1);
  grid.predicted.resize(grid.observation.size());
  for (size_t i = 0; i < observations.list.size(); ++i) {
    const Observation& o = observations.list[i];
    grid.observation[grid.at(o.frame, o.marker)] = static_cast<int>(i);
  }
  std::vector<Eigen::Vector3d> p_WM;
  for (int k = 0; k < grid.frames; ++k) {
    kinematics::MarkerPositions(model, q.row(k).transpose(), &p_WM);
    std::copy(p_WM.begin(), p_WM.end(), grid.predicted.begin() + grid.at(k, 0));
  }
  return grid;
}

// The capture's own rigid-body distances: for each marker, the other markers on its body and the
// median distance to each over the frames where both are seen. A label swap moves a sample off
// its body's distances whatever the fit did, so this evidence holds where the fit has partly
// followed the swapped labels.
struct RigidMates {
  std::vector<std::vector<std::pair<int, double>>> mates;  // [j]: (mate, median distance, m)
};

RigidMates MakeRigidMates(const kinematics::Model& model, const Observations& observations, const SampleGrid& grid) {
  RigidMates rigid;
  rigid.mates.resize(grid.markers);
  const auto& markers = model.markers();
  std::vector<double> distances;
  for (int a = 0; a < grid.markers; ++a) {
    for (int b = a + 1; b < grid.markers; ++b) {
      if (markers[a].body != markers[b].body) continue;
      distances.clear();
      for (int k = 0; k < grid.frames; ++k) {
        const int oa = grid.observation[grid.at(k, a)], ob = grid.observation[grid.at(k, b)];
        if (oa >= 0 && ob >= 0) distances.push_back((observations.list[oa].y_W - observations.list[ob].y_W).norm());
      }
      if (distances.empty()) continue;
      const double d = Median(distances);
      rigid.mates[a].push_back({b, d});
      rigid.mates[b].push_back({a, d});
    }
  }
  return rigid;
}

// A frame the fit followed part of the way is evidence of a swap when the exchanged RMS is below
// this fraction of the labelled one.
constexpr double kFollowedRatio = 0.5;

constexpr int kMinRigidMates = 2;  // one mate's distance leaves a whole sphere of places

// RMS over the visible mates of marker j at frame k, except `skip_a` and `skip_b`, of how far the
// point y is from each mate's distance; -1 with fewer than `min_mates` mates.
double RigidError(const Observations& observations,
                  const SampleGrid& grid,
                  const RigidMates& rigid,
                  int k,
                  int j,
                  const Eigen::Vector3d& y,
                  int skip_a,
                  int skip_b,
                  int min_mates = kMinRigidMates) {
  double sum = 0;
  int count = 0;
  for (const auto& [i, d] : rigid.mates[j]) {
    if (i == skip_a || i == skip_b) continue;
    const int o = grid.observation[grid.at(k, i)];
    if (o < 0) continue;
    const double e = (y - observations.list[o].y_W).norm() - d;
    sum += e * e;
    ++count;
  }
  return count >= min_mates ? std::sqrt(sum / count) : -1.0;
}

// The swap threshold of the rigid evidence: max(min_outlier_m, outlier_factor * the median rigid
// error of every sample with enough mates).
double RigidThreshold(const Observations& observations,
                      const SampleGrid& grid,
                      const RigidMates& rigid,
                      const DataQualityOptions& options) {
  std::vector<double> errors;
  for (int k = 0; k < grid.frames; ++k) {
    for (int j = 0; j < grid.markers; ++j) {
      const int o = grid.observation[grid.at(k, j)];
      if (o < 0) continue;
      const double e = RigidError(observations, grid, rigid, k, j, observations.list[o].y_W, j, j);
      if (e >= 0) errors.push_back(e);
    }
  }
  return std::max(options.min_outlier_m, options.outlier_factor * Median(errors));
}

// One pass of the swap search on the labelling `grid` holds. `rejected` gets the candidates that
// a better-supported one overlapping them with a marker in common kept out.
std::vector<LabelSwap> FindSwapsOnce(const kinematics::Model& model,
                                     const Observations& observations,
                                     const SampleGrid& grid,
                                     double threshold,
                                     const DataQualityOptions& options,
                                     std::vector<LabelSwap>* rejected) {
  const double t2 = threshold * threshold;
  const RigidMates rigid = MakeRigidMates(model, observations, grid);
  const double rigid_threshold = RigidThreshold(observations, grid, rigid, options);
  std::vector<LabelSwap> candidates;
  std::vector<double> drops;
  for (int a = 0; a < grid.markers; ++a) {
    for (int b = a + 1; b < grid.markers; ++b) {
      bool close = false;
      for (int k = 0; k < grid.frames && !close; ++k) {
        close = (grid.predicted[grid.at(k, a)] - grid.predicted[grid.at(k, b)]).norm() < options.pair_radius_m;
      }
      if (!close) continue;
      // Per frame: +1 evidence of a swap, -1 evidence of the labels, 0 neither.
      std::vector<int> state(grid.frames, 0);
      std::vector<double> labelled(grid.frames, 0), exchanged(grid.frames, 0);
      std::vector<double> rigid_labelled(grid.frames, 0), rigid_exchanged(grid.frames, 0);
      std::vector<int> count(grid.frames, 0), rigid_count(grid.frames, 0);
      // Frames where both labels are wrong and one of them holds the other's sample: inside three
      // labels in a cycle no exchange of two explains both, and a later pass undoes the rest.
      std::vector<bool> partial(grid.frames, false);
      for (int k = 0; k < grid.frames; ++k) {
        const int oa = grid.observation[grid.at(k, a)], ob = grid.observation[grid.at(k, b)];
        if (oa < 0 && ob < 0) continue;
        const Eigen::Vector3d& ha = grid.predicted[grid.at(k, a)];
        const Eigen::Vector3d& hb = grid.predicted[grid.at(k, b)];
        if (oa >= 0 && ob >= 0) {
          const Eigen::Vector3d& ya = observations.list[oa].y_W;
          const Eigen::Vector3d& yb = observations.list[ob].y_W;
          const bool both_wrong = (ya - ha).squaredNorm() > t2 && (yb - hb).squaredNorm() > t2;
          partial[k] = both_wrong && ((ya - hb).squaredNorm() < t2 || (yb - ha).squaredNorm() < t2);
        }
        if (oa >= 0) {
          const Eigen::Vector3d& y = observations.list[oa].y_W;
          labelled[k] += (y - ha).squaredNorm();
          exchanged[k] += (y - hb).squaredNorm();
          ++count[k];
        }
        if (ob >= 0) {
          const Eigen::Vector3d& y = observations.list[ob].y_W;
          labelled[k] += (y - hb).squaredNorm();
          exchanged[k] += (y - ha).squaredNorm();
          ++count[k];
        }
        const double mean_labelled = labelled[k] / count[k], mean_exchanged = exchanged[k] / count[k];
        if (mean_labelled <= t2) {
          state[k] = -1;
        } else if (mean_exchanged < t2 && mean_exchanged < 0.25 * mean_labelled) {
          state[k] = 1;
        }
        // Where the fit followed the swapped labels part of the way on both sides (two markers
        // each alone on its body, the hands' LFIN and RFIN: the robust loss keeps some of their
        // samples), neither labelling fits, but the exchange still explains the samples far
        // better; the fit's outliers there are the swap's samples.
        const bool exchange_explains = mean_exchanged < kFollowedRatio * kFollowedRatio * mean_labelled;
        // The rigid evidence, per label whose body has enough other markers in view: does the
        // label's own sample keep the body's distances, or the other label's sample?
        bool rigid_for = false, rigid_against = false;
        for (const auto& [own, other] : {std::pair<int, int>{oa, ob}, std::pair<int, int>{ob, oa}}) {
          if (own < 0) continue;
          const int j = own == oa ? a : b;
          const double l = RigidError(observations, grid, rigid, k, j, observations.list[own].y_W, a, b);
          if (l < 0) continue;
          if (l <= rigid_threshold) {
            rigid_against = true;
          } else if (other >= 0) {
            const double x = RigidError(observations, grid, rigid, k, j, observations.list[other].y_W, a, b);
            rigid_labelled[k] += l * l;
            rigid_exchanged[k] += x * x;
            ++rigid_count[k];
            if (x < rigid_threshold && x < 0.5 * l) rigid_for = true;
          }
        }
        // The fit may have bent the pose towards the swapped samples, leaving neither labels nor
        // exchange a good fit; the rigid distances do not depend on it and decide such frames.
        // Where the labels fit, they stand: distances cannot tell a body from its mirror image
        // (on a symmetric head, exchanging the front pair looks like exchanging the back pair).
        if (state[k] == 0 && rigid_for && !rigid_against) state[k] = 1;
        if (state[k] == 0 && exchange_explains && !rigid_against) state[k] = 1;
      }
      int run_floor = 0;  // frames before it belong to the previous run
      for (int k = 0; k < grid.frames;) {
        if (state[k] != 1) {
          ++k;
          continue;
        }
        // A frame with one of the two labels in view, where that label fits, does not end a
        // run: a fit that followed the swap part of the way (a head turned towards the swapped
        // front marker while the other is hidden) fits one label either way.
        int last = k, evidence = 0;
        int j = k;
        for (; j < grid.frames && (state[j] != -1 || count[j] < 2); ++j) {
          if (state[j] == 1) last = j, ++evidence;
        }
        if (evidence >= options.min_swap_frames) {
          LabelSwap swap;
          swap.marker_a = a;
          swap.marker_b = b;
          swap.start = k;
          swap.end = last + 1;
          // Next to the evidence, up to the frames against it, the frames where neither labelling
          // fits but the exchange fits better also belong to the swap: the fit has followed one
          // label there (a head turned to the swapped front marker while the back markers are
          // hidden, its other label's sample taken for an outlier), or three labels cycle.
          auto belongs = [&](int f) {
            return state[f] == 0 && count[f] > 0 && (partial[f] || exchanged[f] < labelled[f]);
          };
          // So do the frames where the fit followed the swap so far that the one label in view
          // fits (a head turned to the swapped front marker while the other front marker is
          // hidden), when that label's sample keeps the other marker's distances to the body's
          // markers in view and not its own. One mate is enough for this: the test chooses
          // between two known distances instead of placing the sample, and mirror pairs differ in
          // it (a front marker of a head is nearer the back marker on its own side). A sample on
          // its own distances holds the labels. It only widens a swap the residuals found, so
          // a body's mirror image (its back pair exchanged instead) is not taken for one.
          auto keeps_other_distances = [&](int f) {
            if (count[f] == 0 || (count[f] == 2 && state[f] == -1)) return false;
            bool swapped = false;
            for (const int own : {a, b}) {
              const int o = grid.observation[grid.at(f, own)];
              if (o < 0) continue;
              const Eigen::Vector3d& y = observations.list[o].y_W;
              const double l = RigidError(observations, grid, rigid, f, own, y, a, b, 1);
              const double x = RigidError(observations, grid, rigid, f, own == a ? b : a, y, a, b, 1);
              if (l < 0 || x < 0) continue;
              if (l <= rigid_threshold) return false;
              if (x < rigid_threshold && x < 0.5 * l) swapped = true;
            }
            return swapped;
          };
          for (int f = swap.end; f < j && (count[f] == 0 || belongs(f) || keeps_other_distances(f)); ++f) {
            if (count[f] > 0) swap.end = f + 1;
          }
          for (int f = swap.start - 1;
               f >= run_floor && (count[f] == 0 || (state[f] != -1 && belongs(f)) || keeps_other_distances(f));
               --f) {
            if (count[f] > 0) swap.start = f;
          }
          swap.evidence_frames = evidence;
          double sum_labelled = 0, sum_exchanged = 0, sum_rigid_labelled = 0, sum_rigid_exchanged = 0;
          int samples = 0, rigid_samples = 0;
          for (int f = swap.start; f < swap.end; ++f) {
            sum_labelled += labelled[f];
            sum_exchanged += exchanged[f];
            samples += count[f];
            sum_rigid_labelled += rigid_labelled[f];
            sum_rigid_exchanged += rigid_exchanged[f];
            rigid_samples += rigid_count[f];
          }
          swap.rms_labelled_m = std::sqrt(sum_labelled / samples);
          swap.rms_exchanged_m = std::sqrt(sum_exchanged / samples);
          swap.rigid_samples = rigid_samples;
          if (rigid_samples > 0) {
            swap.rigid_rms_labelled_m = std::sqrt(sum_rigid_labelled / rigid_samples);
            swap.rigid_rms_exchanged_m = std::sqrt(sum_rigid_exchanged / rigid_samples);
          }
          // Distances cannot tell a body from its mirror image: exchanging two markers of one
          // body (the front pair of a head) keeps them as exchanging their mirror pair (the back
          // pair) does, so such a swap must also lower the fit's residual. Across bodies the fit
          // may have followed a long swap so far that the exchange raises it.
          const bool one_body = model.markers()[a].body == model.markers()[b].body;
          if (!one_body || sum_exchanged < sum_labelled) {
            candidates.push_back(swap);
            drops.push_back(sum_labelled - sum_exchanged + sum_rigid_labelled - sum_rigid_exchanged);
          }
        }
        k = std::max(last + 1, j);
        run_floor = k;
      }
    }
  }
  // A marker takes part in at most one swap of a pass at a time: a candidate stands only if no
  // better-supported one overlaps it with a marker in common, even one that lost in turn (its
  // samples may be that one's, which comes back in a later pass once the winner is undone).
  std::vector<size_t> order(candidates.size());
  for (size_t i = 0; i < order.size(); ++i) order[i] = i;
  std::sort(order.begin(), order.end(), [&](size_t x, size_t y) { return drops[x] > drops[y]; });
  std::vector<LabelSwap> swaps;
  std::vector<LabelSwap> better;
  for (size_t i : order) {
    const LabelSwap& c = candidates[i];
    bool conflict = false;
    for (const LabelSwap& s : better) {
      const bool shares = c.marker_a == s.marker_a || c.marker_a == s.marker_b || c.marker_b == s.marker_a ||
                          c.marker_b == s.marker_b;
      if (shares && c.start < s.end && s.start < c.end) conflict = true;
    }
    (conflict ? rejected : &swaps)->push_back(c);
    better.push_back(c);
  }
  std::sort(swaps.begin(), swaps.end(), [](const LabelSwap& x, const LabelSwap& y) {
    return std::tie(x.start, x.marker_a, x.marker_b) < std::tie(y.start, y.marker_a, y.marker_b);
  });
  return swaps;
}

// The labelling with `swaps` undone, in their order.
void UndoSwaps(const std::vector<LabelSwap>& swaps, SampleGrid* grid) {
  for (const LabelSwap& swap : swaps) {
    for (int k = swap.start; k < swap.end; ++k) {
      std::swap(grid->observation[grid->at(k, swap.marker_a)], grid->observation[grid->at(k, swap.marker_b)]);
    }
  }
}

// Swaps that overlap and share a marker compose: two of them leave three labels in a cycle over
// their overlap, which no exchange of two labels undoes, so a single pass finds at most one of
// them. Each pass searches the labelling the earlier passes left, and its swaps are undone after
// theirs.
constexpr int kMaxSwapPasses = 3;

std::vector<LabelSwap> FindSwaps(const kinematics::Model& model,
                                 const Observations& observations,
                                 const SampleGrid& grid,
                                 double threshold,
                                 const DataQualityOptions& options,
                                 SampleGrid* undone) {
  *undone = grid;
  std::vector<LabelSwap> swaps, rejected;
  for (int pass = 0; pass < kMaxSwapPasses; ++pass) {
    std::vector<LabelSwap> found = FindSwapsOnce(model, observations, *undone, threshold, options, &rejected);
    if (pass > 0) {
      // Only the other half of a composition: a swap overlapping an earlier one with one marker in
      // common, or a candidate an earlier pass set aside for one. Anything else a later pass
      // finds re-exchanges what an earlier pass undid (a span the fit had followed) or would have
      // been found in the first pass.
      auto overlaps = [](const LabelSwap& x, const LabelSwap& y) { return x.start < y.end && y.start < x.end; };
      auto shared = [](const LabelSwap& x, const LabelSwap& y) {
        return (x.marker_a == y.marker_a || x.marker_a == y.marker_b) +
               (x.marker_b == y.marker_a || x.marker_b == y.marker_b);
      };
      found.erase(std::remove_if(found.begin(),
                                 found.end(),
                                 [&](const LabelSwap& c) {
                                   for (const LabelSwap& s : swaps) {
                                     if (shared(c, s) == 2 && overlaps(c, s)) return true;
                                   }
                                   for (const LabelSwap& s : swaps) {
                                     if (shared(c, s) == 1 && overlaps(c, s)) return false;
                                   }
                                   for (const LabelSwap& r : rejected) {
                                     if (shared(c, r) == 2 && overlaps(c, r)) return false;
                                   }
                                   return true;
                                 }),
                  found.end());
    }
    if (found.empty()) break;
    for (LabelSwap& swap : found) swap.pass = pass;
    UndoSwaps(found, undone);
    swaps.insert(swaps.end(), found.begin(), found.end());
  }
  return swaps;
}

std::vector<OutlierSample> FindOutliers(const Observations& observations,
                                        const SampleGrid& grid,
                                        const DataQualityOptions& options,
                                        double* outlier_threshold) {
  // The residual of each sample against the marker it belongs to once the swaps are undone
  // (`grid` holds that labelling).
  std::vector<Eigen::Vector3d> residual(grid.observation.size(), Eigen::Vector3d::Zero());
  std::vector<bool> valid(grid.observation.size(), false);
  std::vector<Eigen::Vector3d> position(grid.observation.size(), Eigen::Vector3d::Zero());
  for (int k = 0; k < grid.frames; ++k) {
    for (int j = 0; j < grid.markers; ++j) {
      const int o = grid.observation[grid.at(k, j)];
      if (o < 0) continue;
      const size_t target = grid.at(k, j);
      position[target] = observations.list[o].y_W;
      residual[target] = observations.list[o].y_W - grid.predicted[target];
      valid[target] = true;
    }
  }
  // How far each sample is from its own path, interpolated from its neighbours (cubic from two
  // on each side, else the midpoint of one on each side, else extrapolated linearly from two on
  // one side): a fit that misses a fast movement, or a clip's poorly held ends, leaves large
  // residuals on samples that lie on a smooth path.
  auto off_path = [&](int k, int j) {
    auto ok = [&](int f) { return f >= 0 && f < grid.frames && valid[grid.at(f, j)]; };
    auto y = [&](int f) -> const Eigen::Vector3d& { return position[grid.at(f, j)]; };
    if (!ok(k - 1) || !ok(k + 1)) {
      // At a gap or the clip's ends, extrapolated from one side.
      if (ok(k - 1) && ok(k - 2)) return (y(k) - (2 * y(k - 1) - y(k - 2))).norm();
      if (ok(k + 1) && ok(k + 2)) return (y(k) - (2 * y(k + 1) - y(k + 2))).norm();
      return std::numeric_limits<double>::infinity();
    }
    if (ok(k - 2) && ok(k + 2)) {
      return (y(k) - (-y(k - 2) + 4 * y(k - 1) + 4 * y(k + 1) - y(k + 2)) / 6).norm();
    }
    return (y(k) - 0.5 * (y(k - 1) + y(k + 1))).norm();
  };
  // Each sample's distance from the median residual of its neighbours.
  const int w = options.neighbourhood_frames;
  std::vector<double> deviation(grid.observation.size(), -1.0);
  std::vector<double> deviations;
  std::vector<double> component[3];
  for (int k = 0; k < grid.frames; ++k) {
    for (int j = 0; j < grid.markers; ++j) {
      const size_t i = grid.at(k, j);
      if (!valid[i]) continue;
      for (auto& c : component) c.clear();
      for (int f = std::max(0, k - w); f <= std::min(grid.frames - 1, k + w); ++f) {
        if (f == k || !valid[grid.at(f, j)]) continue;
        for (int c = 0; c < 3; ++c) component[c].push_back(residual[grid.at(f, j)][c]);
      }
      Eigen::Vector3d median = Eigen::Vector3d::Zero();
      if (component[0].size() >= 2) {
        for (int c = 0; c < 3; ++c) median[c] = Median(component[c]);
      }
      deviation[i] = (residual[i] - median).norm();
      deviations.push_back(deviation[i]);
    }
  }
  // A model that does not match the performer leaves residuals that are large but steady: the
  // threshold of an outlier comes from how far samples stray from their neighbours.
  *outlier_threshold = std::max(options.min_outlier_m, options.outlier_factor * Median(deviations));
  std::vector<OutlierSample> outliers;
  for (int k = 0; k < grid.frames; ++k) {
    for (int j = 0; j < grid.markers; ++j) {
      const size_t i = grid.at(k, j);
      if (!valid[i] || residual[i].norm() <= *outlier_threshold || deviation[i] <= *outlier_threshold) continue;
      if (off_path(k, j) <= *outlier_threshold) continue;
      outliers.push_back({j, k, residual[i].norm(), deviation[i]});
    }
  }
  return outliers;
}

std::vector<BridgedInterval> FindBridged(const kinematics::Model& model,
                                         const Observations& observations,
                                         const Eigen::MatrixXd& q,
                                         const DataQualityOptions& options) {
  const int n = model.num_dofs();
  const std::vector<std::vector<bool>> observed = DeterminedDofs(model, observations);
  std::vector<std::vector<bool>> determined = observed;
  kinematics::ModelData data(model);
  Eigen::MatrixXd normal(n, n);
  for (int k = 0; k < observations.num_frames(); ++k) {
    if (std::find(observed[k].begin(), observed[k].end(), true) == observed[k].end()) continue;
    const Eigen::VectorXd qk = q.row(k).transpose();
    kinematics::ForwardKinematics(model, qk, &data);
    kinematics::MarkerJacobians(model, qk, &data);
    normal.setZero();
    for (int i = observations.frame_begin[k]; i < observations.frame_begin[k + 1]; ++i) {
      const int j = observations.list[i].marker;
      const std::vector<int>& dofs = model.marker_dofs(j);
      const double w2 = model.markers()[j].weight * model.markers()[j].weight;
      const Eigen::MatrixXd block = w2 * data.J_pWM_q[j].transpose() * data.J_pWM_q[j];
      for (size_t r = 0; r < dofs.size(); ++r) {
        for (size_t c = 0; c < dofs.size(); ++c) normal(dofs[r], dofs[c]) += block(r, c);
      }
    }
    // Columns scaled to unit length, so that angles and lengths compare.
    Eigen::VectorXd scale = Eigen::VectorXd::Zero(n);
    for (int i = 0; i < n; ++i) {
      if (normal(i, i) > 0) scale[i] = 1.0 / std::sqrt(normal(i, i));
    }
    const Eigen::MatrixXd scaled = scale.asDiagonal() * normal * scale.asDiagonal();
    Eigen::SelfAdjointEigenSolver<Eigen::MatrixXd> eigen(scaled);
    const Eigen::VectorXd lambda = eigen.eigenvalues().cwiseMax(1e-14);
    const Eigen::MatrixXd& v = eigen.eigenvectors();
    for (int i = 0; i < n; ++i) {
      if (!determined[k][i]) continue;
      const double inverse_diagonal = (v.row(i).array().square() / lambda.transpose().array()).sum();
      if (1.0 / inverse_diagonal < options.rank_tolerance) determined[k][i] = false;
    }
  }
  std::vector<BridgedInterval> bridged;
  for (int i = 0; i < n; ++i) {
    std::vector<bool> flags(observations.num_frames());
    for (int k = 0; k < observations.num_frames(); ++k) flags[k] = determined[k][i];
    for (const io::MarkerSpan& run : io::MissingRuns(flags, i, 1)) {
      BridgedInterval interval;
      interval.dof = i;
      interval.start = run.start;
      interval.end = run.end;
      const kinematics::JointLimits* limits = i >= 6 ? &model.joints()[i - 6].limits : nullptr;
      for (int k = run.start; k < run.end; ++k) {
        if (!observed[k][i]) ++interval.unobserved_frames;
        if (limits != nullptr && limits->has_position) {
          const double excess = std::max(q(k, i) - limits->upper, limits->lower - q(k, i));
          interval.worst_limit_violation = std::max(interval.worst_limit_violation, excess);
        }
      }
      bridged.push_back(interval);
    }
  }
  return bridged;
}

}  // namespace

DataQuality AnalyseDataQuality(const kinematics::Model& model,
                               const Observations& observations,
                               const Eigen::MatrixXd& q,
                               const DataQualityOptions& options) {
  DataQuality quality;
  const SampleGrid grid = MakeGrid(model, observations, q);
  std::vector<double> norms;
  norms.reserve(observations.list.size());
  for (size_t i = 0; i < observations.list.size(); ++i) {
    const Observation& o = observations.list[i];
    norms.push_back((o.y_W - grid.predicted[grid.at(o.frame, o.marker)]).norm());
  }
  quality.median_residual_m = Median(norms);
  quality.threshold_m = std::max(options.min_outlier_m, options.outlier_factor * quality.median_residual_m);
  SampleGrid undone;
  quality.swaps = FindSwaps(model, observations, grid, quality.threshold_m, options, &undone);
  quality.outliers = FindOutliers(observations, undone, options, &quality.outlier_threshold_m);
  const int min_frames = std::max(1, static_cast<int>(std::lround(options.min_dropout_s * observations.rate)));
  for (int j = 0; j < grid.markers; ++j) {
    std::vector<bool> visible(grid.frames);
    for (int k = 0; k < grid.frames; ++k) visible[k] = grid.visible(k, j);
    for (const io::MarkerSpan& run : io::MissingRuns(visible, j, min_frames)) quality.dropouts.push_back(run);
  }
  quality.bridged = FindBridged(model, observations, q, options);
  return quality;
}

namespace {

// Frame span [start, end) as JSON: frames, the times of its first and last frame, duration.
void AddSpan(const Observations& observations, int start, int end, nlohmann::ordered_json* entry) {
  (*entry)["start_frame"] = start;
  (*entry)["end_frame"] = end;
  (*entry)["start_time_s"] = observations.times[start];
  (*entry)["end_time_s"] = observations.times[end - 1];
  (*entry)["duration_s"] = (end - start) / observations.rate;
}

}  // namespace

nlohmann::ordered_json DataQualityJson(const kinematics::Model& model,
                                       const Observations& observations,
                                       const DataQuality& quality) {
  using Json = nlohmann::ordered_json;
  const auto& markers = model.markers();
  Json outliers = Json::array();
  for (const OutlierSample& o : quality.outliers) {
    outliers.push_back({{"marker", markers[o.marker].name},
                        {"frame", o.frame},
                        {"time_s", observations.times[o.frame]},
                        {"residual_m", o.residual_m},
                        {"neighbourhood_m", o.neighbourhood_m}});
  }
  Json swaps = Json::array();
  for (const LabelSwap& s : quality.swaps) {
    Json entry = {{"markers", {markers[s.marker_a].name, markers[s.marker_b].name}}};
    AddSpan(observations, s.start, s.end, &entry);
    entry["pass"] = s.pass;
    entry["evidence_frames"] = s.evidence_frames;
    entry["rms_labelled_m"] = s.rms_labelled_m;
    entry["rms_exchanged_m"] = s.rms_exchanged_m;
    entry["residual_drop_m"] = s.rms_labelled_m - s.rms_exchanged_m;
    entry["rigid_samples"] = s.rigid_samples;
    entry["rigid_rms_labelled_m"] = s.rigid_rms_labelled_m;
    entry["rigid_rms_exchanged_m"] = s.rigid_rms_exchanged_m;
    swaps.push_back(entry);
  }
  Json dropouts = Json::array();
  int whole_clip = 0;
  for (const io::MarkerSpan& d : quality.dropouts) {
    Json entry = {{"marker", markers[d.marker].name}};
    AddSpan(observations, d.start, d.end, &entry);
    const bool whole = d.start == 0 && d.end == observations.num_frames();
    whole_clip += whole;
    entry["whole_clip"] = whole;
    dropouts.push_back(entry);
  }
  Json bridged = Json::array();
  long long bridged_frames = 0;
  for (const BridgedInterval& b : quality.bridged) {
    Json entry = {{"dof", model.dof_names()[b.dof]}};
    AddSpan(observations, b.start, b.end, &entry);
    entry["unobserved_frames"] = b.unobserved_frames;
    entry["rank_deficient_frames"] = b.end - b.start - b.unobserved_frames;
    entry["worst_limit_violation"] = b.worst_limit_violation;
    bridged.push_back(entry);
    bridged_frames += b.end - b.start;
  }
  return Json{{"median_residual_m", quality.median_residual_m},
              {"swap_threshold_m", quality.threshold_m},
              {"outlier_threshold_m", quality.outlier_threshold_m},
              {"counts",
               {{"outliers", quality.outliers.size()},
                {"swaps", quality.swaps.size()},
                {"dropouts", quality.dropouts.size()},
                {"whole_clip_dropouts", whole_clip},
                {"bridged_intervals", quality.bridged.size()},
                {"bridged_dof_frames", bridged_frames}}},
              {"outliers", outliers},
              {"swaps", swaps},
              {"dropouts", dropouts},
              {"bridged", bridged}};
}

std::string DataQualitySummary(const kinematics::Model& model,
                               const Observations& observations,
                               const DataQuality& quality) {
  const auto& markers = model.markers();
  const int frames = observations.num_frames();
  char line[256];
  std::string text;
  std::vector<std::string> never_seen;
  for (const io::MarkerSpan& d : quality.dropouts) {
    if (d.start == 0 && d.end == frames) never_seen.push_back(markers[d.marker].name);
  }
  std::vector<int> bridged_frames(model.num_dofs(), 0);
  int bridged_dofs = 0;
  for (const BridgedInterval& b : quality.bridged) {
    bridged_dofs += bridged_frames[b.dof] == 0;
    bridged_frames[b.dof] += b.end - b.start;
  }
  std::snprintf(line, sizeof(line),
                "data quality: %zu outliers, %zu label swaps, %zu dropouts (%zu markers never seen), %d DOFs "
                "bridged by the prior (thresholds: swaps %.1f mm, outliers %.1f mm)\n",
                quality.outliers.size(), quality.swaps.size(), quality.dropouts.size(), never_seen.size(),
                bridged_dofs, quality.threshold_m * 1e3, quality.outlier_threshold_m * 1e3);
  text += line;
  for (size_t i = 0; i < quality.swaps.size() && i < 8; ++i) {
    const LabelSwap& s = quality.swaps[i];
    std::snprintf(line, sizeof(line), "  swap %s <-> %s: %.3f-%.3f s (residual %.1f -> %.1f mm)\n",
                  markers[s.marker_a].name.c_str(), markers[s.marker_b].name.c_str(), observations.times[s.start],
                  observations.times[s.end - 1], s.rms_labelled_m * 1e3, s.rms_exchanged_m * 1e3);
    text += line;
  }
  if (quality.swaps.size() > 8) text += "  ... (" + std::to_string(quality.swaps.size() - 8) + " more swaps)\n";
  if (!quality.outliers.empty()) {
    std::vector<OutlierSample> worst = quality.outliers;
    std::sort(worst.begin(), worst.end(),
              [](const OutlierSample& x, const OutlierSample& y) { return x.residual_m > y.residual_m; });
    std::string list;
    for (size_t i = 0; i < worst.size() && i < 5; ++i) {
      std::snprintf(line, sizeof(line), "%s%s %.0f mm at %.3f s", i == 0 ? "" : ", ",
                    markers[worst[i].marker].name.c_str(), worst[i].residual_m * 1e3, observations.times[worst[i].frame]);
      list += line;
    }
    text += "  worst outliers: " + list + "\n";
  }
  if (!never_seen.empty()) {
    std::string list;
    for (const std::string& name : never_seen) list += (list.empty() ? "" : ", ") + name;
    text += "  never seen (one dropout over the whole clip): " + list + "\n";
  }
  if (bridged_dofs > 0) {
    std::vector<int> order;
    for (int i = 0; i < model.num_dofs(); ++i) {
      if (bridged_frames[i] > 0) order.push_back(i);
    }
    std::sort(order.begin(), order.end(), [&](int x, int y) { return bridged_frames[x] > bridged_frames[y]; });
    std::string list;
    for (size_t i = 0; i < order.size() && i < 5; ++i) {
      std::snprintf(line, sizeof(line), "%s%s %.2f s", i == 0 ? "" : ", ", model.dof_names()[order[i]].c_str(),
                    bridged_frames[order[i]] / observations.rate);
      list += line;
    }
    text += "  most bridged DOFs: " + list + "\n";
  }
  return text;
}

void CleanMarkerData(const DataQuality& quality, const std::vector<int>& model_to_data, io::MarkerData* data) {
  const int m = data->num_markers();
  const int frames = data->num_frames();
  auto index = [m](int k, int marker) { return static_cast<size_t>(k) * m + marker; };
  for (const LabelSwap& s : quality.swaps) {
    const int a = model_to_data[s.marker_a], b = model_to_data[s.marker_b];
    if (a < 0 || b < 0) continue;
    for (int k = s.start; k < s.end && k < frames; ++k) {
      std::swap(data->positions[index(k, a)], data->positions[index(k, b)]);
      std::swap(data->visible[index(k, a)], data->visible[index(k, b)]);
    }
  }
  for (const OutlierSample& o : quality.outliers) {
    const int marker = model_to_data[o.marker];
    if (marker < 0 || o.frame >= frames) continue;
    data->visible[index(o.frame, marker)] = 0;
    data->positions[index(o.frame, marker)].setZero();
  }
}

bool WriteCleanMarkers(const std::string& markers_path,
                       const ObservationLoadOptions& load_options,
                       const kinematics::Model& model,
                       const DataQuality& quality,
                       const std::string& out_path,
                       std::string* error) {
  if (!load_options.IsValid(error)) return false;
  io::MarkerData data;
  if (!io::ReadMarkers(markers_path, &data, error)) return false;
  if (!io::SelectTimeWindow(load_options.start, load_options.end, &data, error)) return false;
  std::vector<std::string> names;
  for (const kinematics::Marker& marker : model.markers()) names.push_back(marker.name);
  io::MarkerMatch match;
  if (!io::MatchMarkers(data, names, load_options.file_to_model, &match, error)) return false;
  CleanMarkerData(quality, match.model_to_data, &data);
  return io::WriteTrc(out_path, data, error);
}

}  // namespace wavefit::core
