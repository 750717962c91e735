#pragma once

// What was wrong with a capture, as seen by a fitted trajectory q(t): the data-quality report
// of `wavefit fit` (report.json "data_quality", a printed summary, --clean_markers). Judged
// against the fit rather than the marker paths alone, a swapped label or a ghost marker can be
// told from fast motion, and the report can say where the prior, not the data, chose the pose.
//
// From the residuals r = y - h_j(q(t_k)) of the visible samples (paper eq. 2), with thresholds
// T = max(min_outlier_m, outlier_factor * median |r|) for swaps and T_o likewise from the median
// of d, a residual's distance from the median residual of the marker's neighbouring samples:
//  - label swaps: markers whose fitted positions come within pair_radius_m. A frame is evidence
//    when exchanging the labels explains it or, where the fit followed the swap part of the way,
//    when the capture's own rigid distances to the other markers of the label's body say so. A
//    swap is a run of min_swap_frames evidence frames with none against; two markers of one body
//    must also lower the fit residual when exchanged (distances cannot tell a body from its
//    mirror image). Overlapping swaps that share a marker cycle three labels, so the search runs
//    in passes (LabelSwap::pass).
//  - outliers, swaps undone: |r| > T_o and d > T_o, and more than T_o off the marker's own path
//    through its neighbouring samples (so that a fit that missed a fast movement does not turn
//    good samples into outliers).
//  - dropouts: the runs of frames a model marker is missing (a marker never seen: one dropout).
//  - bridged intervals per DOF: no visible marker depends on it (DeterminedDofs,
//    core/fit/frame_ik.h), or the weighted marker Jacobian leaves it undetermined (its
//    independent fraction below rank_tolerance).
// How well it detects: tools/bench/README.md, "Data quality detection".

#include <Eigen/Core>
#include <nlohmann/json.hpp>
#include <string>
#include <vector>

#include "core/fit/load_observations.h"
#include "core/fit/observations.h"
#include "core/io/marker_data.h"
#include "core/io/marker_quality.h"
#include "kinematics/model.h"

namespace wavefit::core {

struct DataQualityOptions {
  double min_outlier_m = 0.02;       ///< Lower bound of the thresholds T and T_o, m.
  double outlier_factor = 8.0;       ///< T (T_o) is at least this many times the median |r| (d).
  int neighbourhood_frames = 3;      ///< Half-width of an outlier's temporal neighbourhood.
  double pair_radius_m = 0.35;       ///< Markers that never come this close are not swap pairs.
  int min_swap_frames = 3;           ///< Evidence frames a swap needs.
  double rank_tolerance = 1e-3;      ///< Independent fraction below which a DOF is undetermined.
  double min_dropout_s = 0.0;        ///< Shorter missing runs are not listed as dropouts, s.

  /// @returns false with `error` naming the field.
  bool IsValid(std::string* error) const;
};

/// A sample far from its fitted position and from its neighbours (model marker, frame).
struct OutlierSample {
  int marker = -1;  ///< The model marker the sample belongs to once swaps are undone.
  int frame = 0;
  double residual_m = 0;       ///< |y - h(q)|.
  double neighbourhood_m = 0;  ///< d = |r - median of the neighbours' r|.
};

/// Two labels exchanged over frames [start, end).
struct LabelSwap {
  int marker_a = -1;
  int marker_b = -1;
  int start = 0;
  int end = 0;
  /// Swaps are undone in list order, pass by pass: a swap of pass p > 0 exchanges the labels as
  /// the earlier passes left them. Overlapping swaps that share a marker (three labels in a cycle
  /// over their overlap) take two passes.
  int pass = 0;
  int evidence_frames = 0;
  /// RMS marker residual of the pair's visible samples in the span, labels as given and
  /// exchanged, m: the evidence (their difference is the residual drop).
  double rms_labelled_m = 0;
  double rms_exchanged_m = 0;
  /// The model-free evidence: samples in the span whose label's body has enough other markers in
  /// view, and the RMS of how far such a sample (labelled) or the other label's (exchanged) is
  /// from the body's distances to them, m (0 without such samples).
  int rigid_samples = 0;
  double rigid_rms_labelled_m = 0;
  double rigid_rms_exchanged_m = 0;
};

/// Frames [start, end) where the data did not determine one DOF.
struct BridgedInterval {
  int dof = -1;
  int start = 0;
  int end = 0;
  /// Frames in it where no visible marker depends on the DOF (the rest: rank-deficient).
  int unobserved_frames = 0;
  /// Largest excursion of q beyond the joint's limits inside the interval, rad or m (0 inside).
  double worst_limit_violation = 0;
};

struct DataQuality {
  double median_residual_m = 0;
  double threshold_m = 0;          ///< T, of the swaps.
  double outlier_threshold_m = 0;  ///< T_o.
  std::vector<OutlierSample> outliers;  ///< By frame, then marker.
  std::vector<LabelSwap> swaps;         ///< By pass, then start frame (the order they are undone).
  std::vector<io::MarkerSpan> dropouts; ///< Model markers, by marker then start.
  std::vector<BridgedInterval> bridged; ///< By DOF, then start.
};

/// The report for `observations` fitted by `q` (frames x model.num_dofs(), one row per frame).
/// @pre options.IsValid(), q.rows() == observations.num_frames().
DataQuality AnalyseDataQuality(const kinematics::Model& model,
                               const Observations& observations,
                               const Eigen::MatrixXd& q,
                               const DataQualityOptions& options = {});

/// report.json's "data_quality" section: names, frames and times of every event, and counts.
nlohmann::ordered_json DataQualityJson(const kinematics::Model& model,
                                       const Observations& observations,
                                       const DataQuality& quality);

/// A few lines for the terminal: counts, the swaps, the worst outliers, long dropouts, the DOFs
/// with the most bridged frames.
std::string DataQualitySummary(const kinematics::Model& model,
                               const Observations& observations,
                               const DataQuality& quality);

/// Undoes the swaps and removes the outliers (marks them missing) in `data`, whose marker k is
/// model marker j when model_to_data[j] == k and whose frames are the observations' frames.
/// Samples of markers the model does not have are left as they are.
void CleanMarkerData(const DataQuality& quality, const std::vector<int>& model_to_data, io::MarkerData* data);

/// Reads the capture `markers_path` as LoadObservations does (window, renaming, matching),
/// cleans it (CleanMarkerData) and writes it, all its markers, as TRC to `out_path`, atomically.
/// @returns false with a one-line error naming the file.
bool WriteCleanMarkers(const std::string& markers_path,
                       const ObservationLoadOptions& load_options,
                       const kinematics::Model& model,
                       const DataQuality& quality,
                       const std::string& out_path,
                       std::string* error);

}  // namespace wavefit::core
