#include "core/analysis/data_quality.h"

#include <gtest/gtest.h>

#include <nlohmann/json.hpp>
#include <algorithm>
#include <map>
#include <set>
#include <tuple>

#include "core/fit/fit.h"
#include "core/io/trc.h"
#include "core/synth/synth.h"
#include "kinematics/forward_kinematics.h"
#include "tests/core/fit_test_support.h"

namespace wavefit::core {
namespace {

const kinematics::Model& Model() {
  static const kinematics::Model* model = new kinematics::Model(testing::Performer());
  return *model;
}

SynthCapture Synthesize(const SynthOptions& options) {
  SynthCapture capture;
  std::string error;
  EXPECT_TRUE(SynthesizeCapture(Model(), options, &capture, &error)) << error;
  return capture;
}

SynthOptions Corrupted(uint32_t seed, double outlier_mm) {
  SynthOptions options;
  options.noise_mm = 1;
  options.occlusion_rate = 0.5;
  options.label_swaps = 6;
  options.swap_s = 0.2;
  options.outlier_fraction = 0.01;
  options.outlier_mm = outlier_mm;
  options.seed = seed;
  return options;
}

// A marker alone on its body (the hands' LFIN, RFIN) is all that determines that body's own
// DOFs: a fit may bend them to follow the swapped label, and then nothing is left to detect.
bool AloneOnItsBody(const std::string& name) {
  const int body = Model().markers()[Model().FindMarker(name)].body;
  int count = 0;
  for (const auto& marker : Model().markers()) count += marker.body == body;
  return count == 1;
}

struct Score {
  int swaps_true = 0, swaps_found = 0, swaps_right = 0;
  // The same, and the worst span error, for the swaps of markers not alone on their body.
  int determined_swaps_true = 0, determined_swaps_right = 0, worst_span_error = 0;
  int outliers_true = 0, outliers_found = 0, outliers_right = 0;
};

// Compares the report with the corruption synth.json recorded. A swap is right when it names
// the true pair and overlaps the true span (its frames where either marker is visible); an outlier when its sample was displaced (inside a
// swap the displaced sample is the other marker's).
Score ScoreAgainstTruth(const SynthCapture& capture, const DataQuality& quality) {
  const nlohmann::json truth = nlohmann::json::parse(capture.description_json);
  const auto& markers = Model().markers();
  Score score;
  std::vector<std::tuple<std::set<std::string>, int, int>> swaps;
  std::map<std::pair<std::string, int>, std::string> owner;
  // Swaps of the same pair that overlap cancel: per pair, the frames swapped an odd number of times.
  const int frames = capture.markers.num_frames();
  std::map<std::pair<std::string, std::string>, std::vector<int>> parity;
  for (const auto& s : truth["swaps"]) {
    std::string a = s["markers"][0], b = s["markers"][1];
    if (b < a) std::swap(a, b);
    auto& flips = parity[{a, b}];
    flips.resize(frames, 0);
    for (int f = s["start"]; f < s["end"].get<int>(); ++f) flips[f] ^= 1;
  }
  for (const auto& [pair, flips] : parity) {
    const auto& [a, b] = pair;
    const int ja = Model().FindMarker(a), jb = Model().FindMarker(b);
    // Where both markers are occluded nothing is swapped: a span is that of the swapped samples.
    auto seen = [&](int f) { return capture.markers.is_visible(f, ja) || capture.markers.is_visible(f, jb); };
    for (int f = 0; f < frames; ++f) {
      if (flips[f]) owner[{a, f}] = b, owner[{b, f}] = a;
    }
    for (int f = 0; f < frames;) {
      if (!flips[f]) {
        ++f;
        continue;
      }
      int start = f, end = f;
      while (end < frames && flips[end]) ++end;
      f = end;
      while (start < end && !seen(start)) ++start;
      while (end > start && !seen(end - 1)) --end;
      if (start < end) swaps.emplace_back(std::set<std::string>{a, b}, start, end);
    }
  }
  score.swaps_true = static_cast<int>(swaps.size());
  for (const auto& swap : swaps) {
    const auto& pair = std::get<0>(swap);
    score.determined_swaps_true += std::none_of(pair.begin(), pair.end(), AloneOnItsBody);
  }
  score.swaps_found = static_cast<int>(quality.swaps.size());
  std::vector<bool> used(swaps.size(), false);
  for (const LabelSwap& found : quality.swaps) {
    const std::set<std::string> pair = {markers[found.marker_a].name, markers[found.marker_b].name};
    for (size_t i = 0; i < swaps.size(); ++i) {
      const auto& [true_pair, start, end] = swaps[i];
      if (used[i] || true_pair != pair || found.start >= end || start >= found.end) continue;
      used[i] = true;
      ++score.swaps_right;
      if (std::none_of(pair.begin(), pair.end(), AloneOnItsBody)) {
        ++score.determined_swaps_right;
        score.worst_span_error =
            std::max({score.worst_span_error, std::abs(found.start - start), std::abs(found.end - end)});
      }
      break;
    }
  }
  std::set<std::pair<std::string, int>> displaced;
  for (const auto& o : truth["outliers"]) {
    std::pair<std::string, int> key{o["marker"].get<std::string>(), o["frame"].get<int>()};
    const auto it = owner.find(key);
    if (it != owner.end()) key.first = it->second;
    displaced.insert(key);
  }
  score.outliers_true = static_cast<int>(displaced.size());
  score.outliers_found = static_cast<int>(quality.outliers.size());
  for (const OutlierSample& o : quality.outliers) score.outliers_right += displaced.count({markers[o.marker].name, o.frame});
  return score;
}

double Ratio(int a, int b) { return b > 0 ? static_cast<double>(a) / b : 1.0; }

TEST(DataQuality, AgainstTheTrueTrajectoryFindsEverySwapAndOutlierExactly) {
  const SynthCapture capture = Synthesize(Corrupted(11, 60));
  const Observations observations = testing::ObservationsOf(Model(), capture.markers);
  const DataQuality quality = AnalyseDataQuality(Model(), observations, capture.truth);
  const Score score = ScoreAgainstTruth(capture, quality);
  EXPECT_EQ(score.swaps_right, score.swaps_true);
  EXPECT_EQ(score.swaps_found, score.swaps_true);
  EXPECT_EQ(score.worst_span_error, 0);
  EXPECT_EQ(score.outliers_right, score.outliers_true);
  EXPECT_EQ(score.outliers_found, score.outliers_true);
  EXPECT_GT(score.outliers_true, 50);
  EXPECT_NEAR(quality.threshold_m, 0.02, 1e-12);  // the floor: 8 x a 1.6 mm median is less
}

TEST(DataQuality, SwapsAndOutliersOfTheDefaultFitMeetTheTargets) {
  // Two clips, outliers of 6 and 20 cm: precision and recall >= 0.9, spans within 2 frames
  // (tools/bench/bench_data_quality.sh measures more clips).
  Score total;
  for (const auto& [seed, outlier_mm] : {std::pair<uint32_t, double>{2, 60}, {4, 200}}) {
    const SynthCapture capture = Synthesize(Corrupted(seed, outlier_mm));
    const Observations observations = testing::ObservationsOf(Model(), capture.markers);
    FitOptions options;
    options.terms = testing::DefaultTerms();
    FitResult result;
    std::string error;
    ASSERT_TRUE(FitTrajectory(Model(), observations, options, &result, &error)) << error;
    const DataQuality quality =
        AnalyseDataQuality(Model(), observations, result.trajectory->Evaluate(observations.times, 0));
    const Score score = ScoreAgainstTruth(capture, quality);
    total.swaps_true += score.swaps_true;
    total.swaps_found += score.swaps_found;
    total.swaps_right += score.swaps_right;
    total.determined_swaps_true += score.determined_swaps_true;
    total.determined_swaps_right += score.determined_swaps_right;
    total.worst_span_error = std::max(total.worst_span_error, score.worst_span_error);
    total.outliers_true += score.outliers_true;
    total.outliers_found += score.outliers_found;
    total.outliers_right += score.outliers_right;
  }
  std::printf("swaps: %d true (%d not of a marker alone on its body), %d found, %d right; worst span error %d "
              "frames; outliers: %d true, %d found, %d right\n",
              total.swaps_true, total.determined_swaps_true, total.swaps_found, total.swaps_right,
              total.worst_span_error, total.outliers_true, total.outliers_found, total.outliers_right);
  EXPECT_GE(Ratio(total.swaps_right, total.swaps_found), 0.9);
  EXPECT_GE(Ratio(total.swaps_right, total.swaps_true), 0.9);
  EXPECT_GE(Ratio(total.determined_swaps_right, total.determined_swaps_true), 0.9);
  EXPECT_LE(total.worst_span_error, 2);
  EXPECT_GE(Ratio(total.outliers_right, total.outliers_found), 0.9);
  EXPECT_GE(Ratio(total.outliers_right, total.outliers_true), 0.9);
}

TEST(DataQuality, ASwapWithAMarkerAloneOnItsBodyIsFoundWhereTheFitFollowedIt) {
  // RFIN is all that determines the hand: a fit may bend the wrist (and with it the forearm)
  // towards the swapped labels, so that neither labelling fits it well; a plain least-squares
  // fit does here. The forearm's other markers keep their distances to the true RWRA sample, and
  // that finds the swap.
  SynthOptions synth;
  synth.duration_s = 2;
  synth.noise_mm = 1;
  synth.seed = 5;
  SynthCapture capture = Synthesize(synth);
  const int a = Model().FindMarker("RWRA"), b = Model().FindMarker("RFIN");
  ASSERT_TRUE(AloneOnItsBody("RFIN"));
  const int start = 50, end = 62;  // 0.2 s; synth writes the model's markers in order
  const int m = capture.markers.num_markers();
  for (int k = start; k < end; ++k) {
    std::swap(capture.markers.positions[static_cast<size_t>(k) * m + a],
              capture.markers.positions[static_cast<size_t>(k) * m + b]);
  }
  const Observations observations = testing::ObservationsOf(Model(), capture.markers);
  FitOptions options;
  options.terms = testing::DefaultTerms();
  options.marker_loss.type = LossType::kNone;
  FitResult result;
  std::string error;
  ASSERT_TRUE(FitTrajectory(Model(), observations, options, &result, &error)) << error;
  const Eigen::MatrixXd q = result.trajectory->Evaluate(observations.times, 0);
  // The fit has followed: exchanging the labels explains the samples no better than they are.
  std::vector<Eigen::Vector3d> p_WM;
  double labelled = 0, exchanged = 0;
  for (int k = start; k < end; ++k) {
    kinematics::MarkerPositions(Model(), q.row(k).transpose(), &p_WM);
    const Eigen::Vector3d& ya = capture.markers.position(k, a);
    const Eigen::Vector3d& yb = capture.markers.position(k, b);
    labelled += (ya - p_WM[a]).squaredNorm() + (yb - p_WM[b]).squaredNorm();
    exchanged += (ya - p_WM[b]).squaredNorm() + (yb - p_WM[a]).squaredNorm();
  }
  EXPECT_GT(exchanged, 0.25 * labelled);
  const DataQuality quality = AnalyseDataQuality(Model(), observations, q);
  ASSERT_EQ(quality.swaps.size(), 1u);
  const LabelSwap& swap = quality.swaps[0];
  EXPECT_EQ(std::minmax(swap.marker_a, swap.marker_b), std::minmax(a, b));
  EXPECT_LE(std::abs(swap.start - start), 2);
  EXPECT_LE(std::abs(swap.end - end), 2);
  EXPECT_GT(swap.rigid_samples, 0);
  EXPECT_LT(swap.rigid_rms_exchanged_m, 0.5 * swap.rigid_rms_labelled_m);
  EXPECT_LT(swap.rms_exchanged_m, swap.rms_labelled_m);
}

TEST(DataQuality, LongSwapsOfHandMarkersTheDefaultFitFollowedAreFound) {
  // tools/bench/bench_data_quality.sh's clip 5 with 1 s swaps: RWRA-RFIN and RWRB-RFIN overlap (three
  // labels cycle for 0.1 s), and RFIN-LFIN are each alone on their body, so the fit follows both
  // part of the way and takes many of their samples for outliers.
  SynthOptions synth = Corrupted(5, 250);
  synth.swap_s = 1.0;
  const SynthCapture capture = Synthesize(synth);
  const Observations observations = testing::ObservationsOf(Model(), capture.markers);
  FitOptions options;
  options.terms = testing::DefaultTerms();
  FitResult result;
  std::string error;
  ASSERT_TRUE(FitTrajectory(Model(), observations, options, &result, &error)) << error;
  const DataQuality quality =
      AnalyseDataQuality(Model(), observations, result.trajectory->Evaluate(observations.times, 0));
  const nlohmann::json truth = nlohmann::json::parse(capture.description_json);
  const auto& markers = Model().markers();
  int lone_start = -1, lone_end = -1;
  for (const auto& s : truth["swaps"]) {
    const std::set<std::string> pair = {s["markers"][0].get<std::string>(), s["markers"][1].get<std::string>()};
    if (!pair.count("RFIN")) continue;
    const int start = s["start"], end = s["end"];
    if (pair.count("LFIN")) lone_start = start, lone_end = end;
    const bool found = std::any_of(quality.swaps.begin(), quality.swaps.end(), [&](const LabelSwap& x) {
      return pair == std::set<std::string>{markers[x.marker_a].name, markers[x.marker_b].name} && x.start < end &&
             start < x.end;
    });
    EXPECT_TRUE(found) << *pair.begin() << "-" << *pair.rbegin() << " [" << start << ", " << end << ")";
  }
  // Inside the RFIN-LFIN swap, few of the 120 samples are taken for outliers once it is undone
  // (about 20 when it is not found; the default fit follows the hands' swap in part, which leaves
  // up to about 10).
  ASSERT_GE(lone_start, 0);
  int outliers = 0;
  for (const OutlierSample& o : quality.outliers) {
    const std::string& name = markers[o.marker].name;
    outliers += (name == "RFIN" || name == "LFIN") && o.frame >= lone_start && o.frame < lone_end;
  }
  EXPECT_LE(outliers, 12);
}

TEST(DataQuality, ThreeLabelsInACycleAreDescribedByTwoPassesAndUndone) {
  // Two swaps of 1 s sharing RFIN overlap for 0.5 s: there RWRA holds RFIN's sample, RFIN
  // RWRB's and RWRB RWRA's, which no exchange of two labels undoes. Against the true
  // trajectory, undoing the reported swaps in their order must give every label its own sample
  // back, and none of the cycle's samples may be reported as an outlier.
  SynthOptions synth;
  synth.duration_s = 3;
  synth.noise_mm = 1;
  synth.seed = 3;
  SynthCapture capture = Synthesize(synth);
  const int a = Model().FindMarker("RWRA"), b = Model().FindMarker("RWRB"), f = Model().FindMarker("RFIN");
  const int m = capture.markers.num_markers();  // synth writes the model's markers in order
  auto exchange = [&](int x, int y, int start, int end) {
    for (int k = start; k < end; ++k) {
      std::swap(capture.markers.positions[static_cast<size_t>(k) * m + x],
                capture.markers.positions[static_cast<size_t>(k) * m + y]);
    }
  };
  exchange(a, f, 40, 100);
  exchange(b, f, 70, 130);
  const Observations observations = testing::ObservationsOf(Model(), capture.markers);
  const DataQuality quality = AnalyseDataQuality(Model(), observations, capture.truth);
  EXPECT_TRUE(quality.outliers.empty()) << quality.outliers.size() << " outliers, the first at frame "
                                        << quality.outliers[0].frame;
  for (const LabelSwap& s : quality.swaps) {
    std::printf("swap %s-%s [%d, %d) pass %d\n", Model().markers()[s.marker_a].name.c_str(),
                Model().markers()[s.marker_b].name.c_str(), s.start, s.end, s.pass);
  }
  ASSERT_GE(quality.swaps.size(), 2u);
  EXPECT_TRUE(std::any_of(quality.swaps.begin(), quality.swaps.end(), [](const LabelSwap& s) { return s.pass > 0; }));
  for (size_t i = 1; i < quality.swaps.size(); ++i) EXPECT_LE(quality.swaps[i - 1].pass, quality.swaps[i].pass);
  io::MarkerData cleaned = capture.markers;
  std::vector<int> identity(Model().num_markers());
  for (int j = 0; j < Model().num_markers(); ++j) identity[j] = j;
  CleanMarkerData(quality, identity, &cleaned);
  double worst = 0;
  std::vector<Eigen::Vector3d> p_WM;
  for (int k = 0; k < cleaned.num_frames(); ++k) {
    kinematics::MarkerPositions(Model(), capture.truth.row(k).transpose(), &p_WM);
    for (int j : {a, b, f}) {
      if (cleaned.is_visible(k, j)) worst = std::max(worst, (cleaned.position(k, j) - p_WM[j]).norm());
    }
  }
  EXPECT_LT(worst, 0.01);
}

// Turns the neck of q so that marker `j` lands on `target` (Gauss-Newton on the three neck
// DOFs, as near as they reach): a fit that followed a swapped front head label while the other front marker is hidden.
void TurnHeadOnto(int j, const Eigen::Vector3d& target, Eigen::VectorXd* q) {
  std::vector<int> columns;
  const std::vector<int>& dofs = Model().marker_dofs(j);
  for (size_t c = 0; c < dofs.size(); ++c) {
    if (Model().dof_names()[dofs[c]].rfind("neck_", 0) == 0) columns.push_back(static_cast<int>(c));
  }
  ASSERT_EQ(columns.size(), 3u);
  kinematics::ModelData data(Model());
  for (int iteration = 0; iteration < 20; ++iteration) {
    kinematics::ForwardKinematics(Model(), *q, &data);
    kinematics::MarkerJacobians(Model(), *q, &data);
    Eigen::Matrix3d J;
    for (int c = 0; c < 3; ++c) J.col(c) = data.J_pWM_q[j].col(columns[c]);
    const Eigen::Vector3d step = J.colPivHouseholderQr().solve(target - data.p_WM[j]);
    for (int c = 0; c < 3; ++c) (*q)[dofs[columns[c]]] += step[c];
  }
  kinematics::ForwardKinematics(Model(), *q, &data);
  ASSERT_LT((data.p_WM[j] - target).norm(), 5e-3);  // the 1 mm noise and a reach the neck lacks
}

TEST(DataQuality, ASwapSpanCoversTheFramesWhereTheOneLabelInViewKeepsTheOtherMarkersDistances) {
  // LFHD and RFHD exchanged over [40, 80). In [70, 80) RFHD and RBHD are hidden and the head is
  // turned so that the LFHD label, which holds RFHD's sample, fits: no residual tells the
  // labellings apart there, but the sample's distance to LBHD is RFHD's, not LFHD's. With the
  // labels right in [70, 80) (the swap ends at 70) the same turned head must not extend it.
  SynthOptions synth;
  synth.duration_s = 2;
  synth.noise_mm = 1;
  synth.seed = 7;
  const SynthCapture clean = Synthesize(synth);
  const int lf = Model().FindMarker("LFHD"), rf = Model().FindMarker("RFHD"), rb = Model().FindMarker("RBHD");
  const int m = clean.markers.num_markers();  // synth writes the model's markers in order
  for (const int swap_end : {80, 70}) {
    SynthCapture capture = clean;
    for (int k = 40; k < swap_end; ++k) {
      std::swap(capture.markers.positions[static_cast<size_t>(k) * m + lf],
                capture.markers.positions[static_cast<size_t>(k) * m + rf]);
    }
    Eigen::MatrixXd q = capture.truth;
    for (int k = 70; k < 80; ++k) {
      capture.markers.visible[static_cast<size_t>(k) * m + rf] = 0;
      capture.markers.visible[static_cast<size_t>(k) * m + rb] = 0;
      Eigen::VectorXd qk = q.row(k).transpose();
      TurnHeadOnto(lf, capture.markers.position(k, lf), &qk);
      q.row(k) = qk.transpose();
    }
    const Observations observations = testing::ObservationsOf(Model(), capture.markers);
    const DataQuality quality = AnalyseDataQuality(Model(), observations, q);
    const auto swap = std::find_if(quality.swaps.begin(), quality.swaps.end(), [&](const LabelSwap& s) {
      return std::minmax(s.marker_a, s.marker_b) == std::minmax(lf, rf);
    });
    ASSERT_NE(swap, quality.swaps.end()) << "swap ending at " << swap_end;
    EXPECT_EQ(swap->start, 40) << "swap ending at " << swap_end;
    EXPECT_EQ(swap->end, swap_end);
  }
}

TEST(DataQuality, ACleanClipHasNoSwapsNoOutliersAndNoRankDeficientFrames) {
  SynthOptions options;
  options.noise_mm = 1;
  options.seed = 12;
  const SynthCapture capture = Synthesize(options);
  const Observations observations = testing::ObservationsOf(Model(), capture.markers);
  const DataQuality quality = AnalyseDataQuality(Model(), observations, capture.truth);
  EXPECT_TRUE(quality.swaps.empty());
  EXPECT_TRUE(quality.outliers.empty());
  EXPECT_TRUE(quality.dropouts.empty());
  EXPECT_TRUE(quality.bridged.empty()) << quality.bridged.size() << " intervals, the first of DOF "
                                       << Model().dof_names()[quality.bridged[0].dof];
}

TEST(DataQuality, ALimbDropoutIsBridgedOverItsSpanAndAMarkerNeverSeenIsOneDropout) {
  SynthOptions options;
  options.noise_mm = 1;
  options.limb_dropouts = 1;
  options.dropout_s = 1.0;
  options.seed = 13;
  SynthCapture capture = Synthesize(options);
  const nlohmann::json truth = nlohmann::json::parse(capture.description_json);
  const int start = truth["dropouts"][0]["start"], end = truth["dropouts"][0]["end"];
  const int never = Model().FindMarker("RFHD");
  ASSERT_GE(never, 0);
  for (int k = 0; k < capture.markers.num_frames(); ++k) {
    capture.markers.visible[static_cast<size_t>(k) * capture.markers.num_markers() + never] = 0;
  }
  const Observations observations = testing::ObservationsOf(Model(), capture.markers);
  const DataQuality quality = AnalyseDataQuality(Model(), observations, capture.truth);
  std::set<std::string> dropout_markers;
  bool whole_clip = false;
  for (const io::MarkerSpan& d : quality.dropouts) {
    if (d.marker == never) {
      whole_clip = d.start == 0 && d.end == observations.num_frames();
      continue;
    }
    dropout_markers.insert(Model().markers()[d.marker].name);
    EXPECT_EQ(d.start, start);
    EXPECT_EQ(d.end, end);
  }
  EXPECT_TRUE(whole_clip);
  EXPECT_EQ(dropout_markers.size(), truth["dropouts"][0]["markers"].size());
  // The limb's distal DOFs have no marker in the span: each is bridged over exactly it.
  int bridged_dofs = 0;
  for (const BridgedInterval& b : quality.bridged) {
    EXPECT_EQ(b.start, start) << Model().dof_names()[b.dof];
    EXPECT_EQ(b.end, end) << Model().dof_names()[b.dof];
    EXPECT_EQ(b.unobserved_frames, end - start);
    EXPECT_EQ(b.worst_limit_violation, 0);
    ++bridged_dofs;
  }
  EXPECT_GE(bridged_dofs, 2);
  const nlohmann::json json = DataQualityJson(Model(), observations, quality);
  EXPECT_EQ(json["counts"]["whole_clip_dropouts"], 1);
  EXPECT_EQ(json["counts"]["bridged_intervals"], bridged_dofs);
  EXPECT_NE(DataQualitySummary(Model(), observations, quality).find("never seen (one dropout over the whole clip): RFHD"),
            std::string::npos);
}

TEST(DataQuality, CleaningUndoesTheSwapsAndRemovesTheOutliers) {
  const SynthCapture capture = Synthesize(Corrupted(14, 100));
  const Observations observations = testing::ObservationsOf(Model(), capture.markers);
  const DataQuality quality = AnalyseDataQuality(Model(), observations, capture.truth);
  ASSERT_FALSE(quality.swaps.empty());
  io::MarkerData cleaned = capture.markers;
  std::vector<int> identity(Model().num_markers());
  for (int j = 0; j < Model().num_markers(); ++j) identity[j] = j;  // synth writes the model's markers in order
  CleanMarkerData(quality, identity, &cleaned);
  // Every sample left is where the true trajectory puts its marker, to the noise.
  auto worst_error = [&](const io::MarkerData& data) {
    double worst = 0;
    std::vector<Eigen::Vector3d> p_WM;
    for (int k = 0; k < data.num_frames(); ++k) {
      kinematics::MarkerPositions(Model(), capture.truth.row(k).transpose(), &p_WM);
      for (int j = 0; j < data.num_markers(); ++j) {
        if (data.is_visible(k, j)) worst = std::max(worst, (data.position(k, j) - p_WM[j]).norm());
      }
    }
    return worst;
  };
  EXPECT_GT(worst_error(capture.markers), 0.09);
  EXPECT_LT(worst_error(cleaned), 0.01);
  const std::string path = ::testing::TempDir() + "cleaned.trc";
  std::string error;
  ASSERT_TRUE(io::WriteTrc(path, cleaned, &error)) << error;
  io::MarkerData read;
  ASSERT_TRUE(io::ReadTrc(path, &read, &error)) << error;
  EXPECT_LT(worst_error(read), 0.01);
}

TEST(DataQuality, WriteCleanMarkersNamesAnUnreadableFile) {
  std::string error;
  EXPECT_FALSE(WriteCleanMarkers("/nonexistent/in.trc", {}, Model(), DataQuality{}, ::testing::TempDir() + "out.trc",
                                 &error));
  EXPECT_NE(error.find("/nonexistent/in.trc"), std::string::npos) << error;
}

TEST(DataQualityOptions, NamesTheBadField) {
  DataQualityOptions options;
  std::string error;
  EXPECT_TRUE(options.IsValid(&error));
  options.rank_tolerance = 1.5;
  EXPECT_FALSE(options.IsValid(&error));
  EXPECT_NE(error.find("rank_tolerance"), std::string::npos) << error;
}

}  // namespace
}  // namespace wavefit::core
