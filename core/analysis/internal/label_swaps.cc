#include "core/analysis/internal/label_swaps.h"

#include <algorithm>
#include <cmath>
#include <tuple>
#include <utility>

namespace wavefit::core::internal {

namespace {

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

// The per-frame evidence on the labels of one pair of markers (a, b).
struct PairEvidence {
  explicit PairEvidence(int frames)
      : state(frames, 0),
        labelled(frames, 0),
        exchanged(frames, 0),
        rigid_labelled(frames, 0),
        rigid_exchanged(frames, 0),
        count(frames, 0),
        rigid_count(frames, 0),
        partial(frames, false) {}

  std::vector<int> state;  // +1 evidence of a swap, -1 evidence of the labels, 0 neither
  std::vector<double> labelled, exchanged;              // the samples' squared residuals, m^2
  std::vector<double> rigid_labelled, rigid_exchanged;  // their squared rigid errors, m^2
  std::vector<int> count, rigid_count;                  // samples in view, with rigid evidence
  // Frames where both labels are wrong and one of them holds the other's sample: inside three
  // labels in a cycle no exchange of two explains both, and a later pass undoes the rest.
  std::vector<bool> partial;
};

// One pass of the swap search on the labelling a grid holds: for every pair of markers that come
// close, the runs of frames with evidence of their exchange become candidates, and the
// best-supported of those that overlap with a marker in common stand.
class SwapPass {
 public:
  SwapPass(const kinematics::Model& model,
           const Observations& observations,
           const SampleGrid& grid,
           double threshold,
           const DataQualityOptions& options)
      : model_(model),
        observations_(observations),
        grid_(grid),
        options_(options),
        t2_(threshold * threshold),
        rigid_(MakeRigidMates(model, observations, grid)),
        rigid_threshold_(RigidThreshold(observations, grid, rigid_, options)) {}

  // The swaps found; `rejected` gets the candidates that a better-supported one overlapping them
  // with a marker in common kept out.
  std::vector<LabelSwap> Run(std::vector<LabelSwap>* rejected) {
    for (int a = 0; a < grid_.markers; ++a) {
      for (int b = a + 1; b < grid_.markers; ++b) {
        if (!Close(a, b)) continue;
        PairEvidence evidence(grid_.frames);
        for (int k = 0; k < grid_.frames; ++k) FrameEvidence(a, b, k, &evidence);
        AddCandidates(a, b, evidence);
      }
    }
    return Select(rejected);
  }

 private:
  // Whether the fitted markers come within pair_radius_m of each other in some frame.
  bool Close(int a, int b) const {
    for (int k = 0; k < grid_.frames; ++k) {
      if ((grid_.predicted[grid_.at(k, a)] - grid_.predicted[grid_.at(k, b)]).norm() < options_.pair_radius_m) {
        return true;
      }
    }
    return false;
  }

  double Rigid(int k, int j, const Eigen::Vector3d& y, int a, int b, int min_mates = kMinRigidMates) const {
    return RigidError(observations_, grid_, rigid_, k, j, y, a, b, min_mates);
  }

  void FrameEvidence(int a, int b, int k, PairEvidence* e) const {
    const int oa = grid_.observation[grid_.at(k, a)], ob = grid_.observation[grid_.at(k, b)];
    if (oa < 0 && ob < 0) return;
    const Eigen::Vector3d& ha = grid_.predicted[grid_.at(k, a)];
    const Eigen::Vector3d& hb = grid_.predicted[grid_.at(k, b)];
    if (oa >= 0 && ob >= 0) {
      const Eigen::Vector3d& ya = observations_.list[oa].y_W;
      const Eigen::Vector3d& yb = observations_.list[ob].y_W;
      const bool both_wrong = (ya - ha).squaredNorm() > t2_ && (yb - hb).squaredNorm() > t2_;
      e->partial[k] = both_wrong && ((ya - hb).squaredNorm() < t2_ || (yb - ha).squaredNorm() < t2_);
    }
    if (oa >= 0) {
      const Eigen::Vector3d& y = observations_.list[oa].y_W;
      e->labelled[k] += (y - ha).squaredNorm();
      e->exchanged[k] += (y - hb).squaredNorm();
      ++e->count[k];
    }
    if (ob >= 0) {
      const Eigen::Vector3d& y = observations_.list[ob].y_W;
      e->labelled[k] += (y - hb).squaredNorm();
      e->exchanged[k] += (y - ha).squaredNorm();
      ++e->count[k];
    }
    const double mean_labelled = e->labelled[k] / e->count[k], mean_exchanged = e->exchanged[k] / e->count[k];
    if (mean_labelled <= t2_) {
      e->state[k] = -1;
    } else if (mean_exchanged < t2_ && mean_exchanged < 0.25 * mean_labelled) {
      e->state[k] = 1;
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
      const double l = Rigid(k, j, observations_.list[own].y_W, a, b);
      if (l < 0) continue;
      if (l <= rigid_threshold_) {
        rigid_against = true;
      } else if (other >= 0) {
        const double x = Rigid(k, j, observations_.list[other].y_W, a, b);
        e->rigid_labelled[k] += l * l;
        e->rigid_exchanged[k] += x * x;
        ++e->rigid_count[k];
        if (x < rigid_threshold_ && x < 0.5 * l) rigid_for = true;
      }
    }
    // The fit may have bent the pose towards the swapped samples, leaving neither labels nor
    // exchange a good fit; the rigid distances do not depend on it and decide such frames.
    // Where the labels fit, they stand: distances cannot tell a body from its mirror image
    // (on a symmetric head, exchanging the front pair looks like exchanging the back pair).
    if (e->state[k] == 0 && rigid_for && !rigid_against) e->state[k] = 1;
    if (e->state[k] == 0 && exchange_explains && !rigid_against) e->state[k] = 1;
  }

  // The runs of swap evidence of the pair (a, b) as candidates.
  void AddCandidates(int a, int b, const PairEvidence& e) {
    int run_floor = 0;  // frames before it belong to the previous run
    for (int k = 0; k < grid_.frames;) {
      if (e.state[k] != 1) {
        ++k;
        continue;
      }
      // A frame with one of the two labels in view, where that label fits, does not end a
      // run: a fit that followed the swap part of the way (a head turned towards the swapped
      // front marker while the other is hidden) fits one label either way.
      int last = k, evidence = 0;
      int j = k;
      for (; j < grid_.frames && (e.state[j] != -1 || e.count[j] < 2); ++j) {
        if (e.state[j] == 1) last = j, ++evidence;
      }
      if (evidence >= options_.min_swap_frames) {
        LabelSwap swap;
        swap.marker_a = a;
        swap.marker_b = b;
        swap.start = k;
        swap.end = last + 1;
        swap.evidence_frames = evidence;
        Widen(e, run_floor, j, &swap);
        AddCandidate(e, &swap);
      }
      k = std::max(last + 1, j);
      run_floor = k;
    }
  }

  // Next to the evidence, up to the frames against it, the frames where neither labelling fits
  // but the exchange fits better also belong to the swap: the fit has followed one label there
  // (a head turned to the swapped front marker while the back markers are hidden, its other
  // label's sample taken for an outlier), or three labels cycle.
  static bool Belongs(const PairEvidence& e, int f) {
    return e.state[f] == 0 && e.count[f] > 0 && (e.partial[f] || e.exchanged[f] < e.labelled[f]);
  }

  // So do the frames where the fit followed the swap so far that the one label in view fits (a
  // head turned to the swapped front marker while the other front marker is hidden), when that
  // label's sample keeps the other marker's distances to the body's markers in view and not its
  // own. One mate is enough for this: the test chooses between two known distances instead of
  // placing the sample, and mirror pairs differ in it (a front marker of a head is nearer the
  // back marker on its own side). A sample on its own distances holds the labels. It only widens
  // a swap the residuals found, so a body's mirror image (its back pair exchanged instead) is not
  // taken for one.
  bool KeepsOtherDistances(const PairEvidence& e, int a, int b, int f) const {
    if (e.count[f] == 0 || (e.count[f] == 2 && e.state[f] == -1)) return false;
    bool swapped = false;
    for (const int own : {a, b}) {
      const int o = grid_.observation[grid_.at(f, own)];
      if (o < 0) continue;
      const Eigen::Vector3d& y = observations_.list[o].y_W;
      const double l = Rigid(f, own, y, a, b, 1);
      const double x = Rigid(f, own == a ? b : a, y, a, b, 1);
      if (l < 0 || x < 0) continue;
      if (l <= rigid_threshold_) return false;
      if (x < rigid_threshold_ && x < 0.5 * l) swapped = true;
    }
    return swapped;
  }

  // `swap` widened over the frames that belong to it, after its evidence up to `run_end` and
  // before it down to `run_floor`.
  void Widen(const PairEvidence& e, int run_floor, int run_end, LabelSwap* swap) const {
    const int a = swap->marker_a, b = swap->marker_b;
    for (int f = swap->end; f < run_end && (e.count[f] == 0 || Belongs(e, f) || KeepsOtherDistances(e, a, b, f));
         ++f) {
      if (e.count[f] > 0) swap->end = f + 1;
    }
    for (int f = swap->start - 1;
         f >= run_floor && (e.count[f] == 0 || (e.state[f] != -1 && Belongs(e, f)) || KeepsOtherDistances(e, a, b, f));
         --f) {
      if (e.count[f] > 0) swap->start = f;
    }
  }

  // The swap's residuals as labelled and exchanged; a candidate, with the drop that ranks it,
  // unless it is on one body and does not lower the fit's residual.
  void AddCandidate(const PairEvidence& e, LabelSwap* swap) {
    double sum_labelled = 0, sum_exchanged = 0, sum_rigid_labelled = 0, sum_rigid_exchanged = 0;
    int samples = 0, rigid_samples = 0;
    for (int f = swap->start; f < swap->end; ++f) {
      sum_labelled += e.labelled[f];
      sum_exchanged += e.exchanged[f];
      samples += e.count[f];
      sum_rigid_labelled += e.rigid_labelled[f];
      sum_rigid_exchanged += e.rigid_exchanged[f];
      rigid_samples += e.rigid_count[f];
    }
    swap->rms_labelled_m = std::sqrt(sum_labelled / samples);
    swap->rms_exchanged_m = std::sqrt(sum_exchanged / samples);
    swap->rigid_samples = rigid_samples;
    if (rigid_samples > 0) {
      swap->rigid_rms_labelled_m = std::sqrt(sum_rigid_labelled / rigid_samples);
      swap->rigid_rms_exchanged_m = std::sqrt(sum_rigid_exchanged / rigid_samples);
    }
    // Distances cannot tell a body from its mirror image: exchanging two markers of one
    // body (the front pair of a head) keeps them as exchanging their mirror pair (the back
    // pair) does, so such a swap must also lower the fit's residual. Across bodies the fit
    // may have followed a long swap so far that the exchange raises it.
    const bool one_body = model_.markers()[swap->marker_a].body == model_.markers()[swap->marker_b].body;
    if (!one_body || sum_exchanged < sum_labelled) {
      candidates_.push_back(*swap);
      drops_.push_back(sum_labelled - sum_exchanged + sum_rigid_labelled - sum_rigid_exchanged);
    }
  }

  // A marker takes part in at most one swap of a pass at a time: a candidate stands only if no
  // better-supported one overlaps it with a marker in common, even one that lost in turn (its
  // samples may be that one's, which comes back in a later pass once the winner is undone).
  std::vector<LabelSwap> Select(std::vector<LabelSwap>* rejected) const {
    std::vector<size_t> order(candidates_.size());
    for (size_t i = 0; i < order.size(); ++i) order[i] = i;
    std::sort(order.begin(), order.end(), [&](size_t x, size_t y) { return drops_[x] > drops_[y]; });
    std::vector<LabelSwap> swaps;
    std::vector<LabelSwap> better;
    for (size_t i : order) {
      const LabelSwap& c = candidates_[i];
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

  const kinematics::Model& model_;
  const Observations& observations_;
  const SampleGrid& grid_;
  const DataQualityOptions& options_;
  const double t2_;  // the squared swap threshold, m^2
  const RigidMates rigid_;
  const double rigid_threshold_;
  std::vector<LabelSwap> candidates_;
  std::vector<double> drops_;  // of each candidate: the residual it removes, m^2
};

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

}  // namespace

std::vector<LabelSwap> FindSwaps(const kinematics::Model& model,
                                 const Observations& observations,
                                 const SampleGrid& grid,
                                 double threshold,
                                 const DataQualityOptions& options,
                                 SampleGrid* undone) {
  *undone = grid;
  std::vector<LabelSwap> swaps, rejected;
  for (int pass = 0; pass < kMaxSwapPasses; ++pass) {
    std::vector<LabelSwap> found = SwapPass(model, observations, *undone, threshold, options).Run(&rejected);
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

}  // namespace wavefit::core::internal
