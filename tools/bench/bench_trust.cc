// The numbers behind README "Can I trust this fit?", on seeded synthetic clips of the shipped
// performer (38 DOF, 41 CMU markers), fitted with wavefit's defaults (the joint soft limits on).
//
// --mode=lambda: per seed and noise level (2 s, 60 Hz, occlusion gaps at 0.5 per marker-second),
// the joint RMS against the truth of fixed-lambda fits on a half-decade grid, and of
// --lambda=auto for each variant of the selection (--variants), with its chosen lambda and its
// cost (CPU seconds of selection and re-solve against those of the default fit). A variant
// meets the targets at a seed when it is within 10 % of the grid's best at all three
// levels and better than the default at two of them; the last table counts the seeds.
//
// --mode=uncertainty: per seed (3 s, 1 mm noise, gaps, one 0.5 s limb dropout) the fraction of
// joint samples whose truth lies within 2 sigma, sigma in the dropout against outside it, and the
// fit with the uncertainty against the fit alone, in CPU seconds.
//
// Not run by ctest (minutes of fits); the tests in tests/core assert the targets on fewer seeds.

#include <gflags/gflags.h>

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <nlohmann/json.hpp>
#include <sstream>
#include <string>
#include <vector>

#include "core/analysis/auto_lambda.h"
#include "core/analysis/uncertainty.h"
#include "core/fit/fit.h"
#include "core/fit/model_files.h"
#include "core/io/marker_matching.h"
#include "core/synth/synth.h"
#include "kinematics/forward_kinematics.h"
#include "kinematics/limbs.h"
#include "kinematics/urdf_loader.h"
#include "residuals/joint_soft_limit.h"
#include "tools/bench/bench_trust_support.h"

DEFINE_string(mode, "lambda", "lambda | uncertainty");
DEFINE_string(seeds, "3,5,7,8,11,21", "Synthetic clip seeds, comma-separated.");
DEFINE_string(noises, "0.5,1,2", "Noise levels, mm (lambda mode).");
DEFINE_string(variants,
              "default",
              "Auto-lambda variants, semicolon-separated, each name=key:value,... with keys criterion "
              "(held_out_spans|held_out_samples|gcv), folds, evaluated (folds held out), span (s), min, max "
              "(lambda range), ppd (points per decade), probes (Hutchinson), iterations (of the final solve), refine "
              "(midpoints|parabola), gamma (GCV's trace factor), amp (the joint step per marker step allowed, deg per "
              "mm), weights (the linearisation's data weights: fit, scale or raw, core::DataWeights); "
              "'default' alone is AutoLambdaOptions().");

DEFINE_bool(per_dof, false, "Uncertainty mode: print each joint's coverage.");
DEFINE_int32(repeats, 1,
             "Uncertainty mode: fit and uncertainty are timed this many times each, interleaved, and the cost "
             "is the ratio of the minima (load from other jobs only adds time).");
DEFINE_string(weights, "fit",
              "Uncertainty mode: the linearisation's data weights, fit | scale | raw (core::DataWeights).");

namespace wavefit {
namespace {

using bench::CpuSeconds;
using bench::DefaultOptions;
using bench::Die;
using bench::JointRmsDeg;
using bench::MarkerTruthRmsMm;
using bench::Numbers;
using bench::ObservationsOf;
using bench::ParseDataWeights;
using bench::Performer;
using bench::TrueMarkers;

struct Variant {
  std::string name;
  core::AutoLambdaOptions options;
};

std::vector<Variant> ParseVariants(const std::string& text) {
  std::vector<Variant> variants;
  std::stringstream stream(text);
  std::string item;
  while (std::getline(stream, item, ';')) {
    Variant variant;
    const size_t equals = item.find('=');
    variant.name = item.substr(0, equals);
    if (equals != std::string::npos) {
      std::stringstream pairs(item.substr(equals + 1));
      std::string pair;
      while (std::getline(pairs, pair, ',')) {
        const size_t colon = pair.find(':');
        if (colon == std::string::npos) Die("variant " + variant.name + ": '" + pair + "' is not key:value");
        const std::string key = pair.substr(0, colon), value = pair.substr(colon + 1);
        core::AutoLambdaOptions& o = variant.options;
        if (key == "criterion") {
          if (!core::ParseLambdaCriterion(value, &o.criterion)) Die("unknown criterion " + value);
        } else if (key == "folds") {
          o.folds = std::stoi(value);
        } else if (key == "evaluated") {
          o.evaluated_folds = std::stoi(value);
        } else if (key == "span") {
          o.span_s = std::stod(value);
        } else if (key == "min") {
          o.min_lambda = std::stod(value);
        } else if (key == "max") {
          o.max_lambda = std::stod(value);
        } else if (key == "ppd") {
          o.points_per_decade = std::stoi(value);
        } else if (key == "gamma") {
          o.trace_factor = std::stod(value);
        } else if (key == "amp") {
          o.max_joint_per_marker = std::stod(value) * (M_PI / 180) / 1e-3;  // deg per mm
        } else if (key == "weights") {
          if (!ParseDataWeights(value, &o.data_weights)) Die("weights must be fit, scale or raw, got " + value);
        } else if (key == "probes") {
          o.probes = std::stoi(value);
        } else if (key == "iterations") {
          o.final_iterations = std::stoi(value);
        } else if (key == "refine") {
          if (value == "parabola") o.refinement = core::LambdaRefinement::kParabola;
          else if (value == "midpoints") o.refinement = core::LambdaRefinement::kMidpoints;
          else Die("refine must be parabola or midpoints, got " + value);
        } else {
          Die("variant " + variant.name + ": unknown key " + key);
        }
      }
    }
    std::string error;
    if (!variant.options.IsValid(&error)) Die("variant " + variant.name + ": " + error);
    variants.push_back(variant);
  }
  return variants;
}

// The lambda mode's clip: 2 s at 60 Hz, `noise` mm, occlusion gaps at 0.5 per marker-second.
core::SynthCapture LambdaClip(const kinematics::Model& model, uint32_t seed, double noise) {
  core::SynthOptions synth;
  synth.duration_s = 2;
  synth.noise_mm = noise;
  synth.occlusion_rate = 0.5;
  synth.seed = seed;
  core::SynthCapture capture;
  std::string error;
  if (!core::SynthesizeCapture(model, synth, &capture, &error)) Die(error);
  return capture;
}

const std::vector<double> kLambdaGrid = {3.16e-13, 1e-12, 3.16e-12, 1e-11, 3.16e-11, 1e-10};

// The fixed-lambda fits of one clip: the grid's best joint RMS, the marker oracle (the grid's
// lambda whose fit is closest to the noise-free true markers) and the default fit.
struct GridFits {
  double best = INFINITY, best_lambda = 0, at_default = INFINITY;
  double oracle_mm = INFINITY, oracle_rms = 0, oracle_lambda = 0;
  core::FitResult default_fit;
  double default_cpu = 0;
};

GridFits FitGrid(const kinematics::Model& model,
                 const core::Observations& observations,
                 const core::FitOptions& options,
                 const core::SynthCapture& capture,
                 uint32_t seed,
                 double noise) {
  const std::vector<std::vector<Eigen::Vector3d>> true_markers = TrueMarkers(model, capture);
  GridFits fits;
  std::string error;
  for (double lambda : kLambdaGrid) {
    core::FitOptions fixed = options;
    fixed.prior.lambda = lambda;
    core::FitResult fit;
    const double cpu_start = CpuSeconds();
    if (!core::FitTrajectory(model, observations, fixed, &fit, &error)) Die(error);
    if (lambda == options.prior.lambda) fits.default_cpu = CpuSeconds() - cpu_start;
    const double rms = JointRmsDeg(*fit.trajectory, capture);
    const double marker_mm = MarkerTruthRmsMm(model, *fit.trajectory, capture, true_markers);
    std::fprintf(stderr, "fixed %u %.1f %.3g %.5f markers %.5f mm\n", seed, noise, lambda, rms, marker_mm);
    if (marker_mm < fits.oracle_mm) {
      fits.oracle_mm = marker_mm;
      fits.oracle_rms = rms;
      fits.oracle_lambda = lambda;
    }
    if (rms < fits.best) {
      fits.best = rms;
      fits.best_lambda = lambda;
    }
    if (lambda == options.prior.lambda) {
      fits.at_default = rms;
      fits.default_fit = fit;
    }
  }
  return fits;
}

// Counts over the clips (and per seed: `near`, `better`) of the oracle and each variant.
struct LambdaTally {
  explicit LambdaTally(size_t variants)
      : seeds_met(variants, 0), worst_cost(variants, 0), sum_cost(variants, 0), variant_at_oracle(variants, 0) {}
  std::vector<int> seeds_met;
  std::vector<double> worst_cost, sum_cost;
  int cases = 0;
  int oracle_seeds_met = 0, oracle_is_best = 0;
  std::vector<double> oracle_ratios;
  std::vector<int> variant_at_oracle;
  std::vector<int> near, better;  // this seed's clips, per variant
  int oracle_near = 0, oracle_better = 0;
};

// Each variant's --lambda=auto on the default fit: its table cells, tallies and criterion points.
void RunVariants(const kinematics::Model& model,
                 const core::Observations& observations,
                 const core::FitOptions& options,
                 const core::SynthCapture& capture,
                 const GridFits& fits,
                 const std::vector<Variant>& variants,
                 uint32_t seed,
                 double noise,
                 LambdaTally* tally) {
  std::string error;
  for (size_t i = 0; i < variants.size(); ++i) {
    core::FitResult automatic = fits.default_fit;
    core::AutoLambdaResult selection;
    const double cpu_start = CpuSeconds();
    if (!core::ApplyAutoLambda(model, observations, options, core::WindowOptions{}, variants[i].options,
                               &automatic, &selection, &error)) {
      Die(error);
    }
    const double rms = JointRmsDeg(*automatic.trajectory, capture);
    const double cost = 1 + (CpuSeconds() - cpu_start) / fits.default_cpu;
    tally->worst_cost[i] = std::max(tally->worst_cost[i], cost);
    tally->sum_cost[i] += cost;
    if (rms <= 1.1 * fits.best) ++tally->near[i];
    if (rms < fits.at_default) ++tally->better[i];
    std::printf(" %.2g | %.3f | %.2f |", selection.windows[0].lambda, rms, cost);
    // The grid point nearest the pick (within a quarter decade) is the oracle's.
    if (std::abs(std::log10(selection.windows[0].lambda / fits.oracle_lambda)) < 0.25) ++tally->variant_at_oracle[i];
    const core::LambdaSelection& w = selection.windows[0];
    for (size_t p = 0; p < w.lambdas.size(); ++p) {
      std::fprintf(stderr, "point %u %.1f %s %.3g V %.6g trace %.1f dq %.4f dm %.4f rss %.6g n %d\n", seed,
                   noise, variants[i].name.c_str(), w.lambdas[p], w.criterion[p], w.effective_parameters[p],
                   w.joint_change_rad[p] * 180 / M_PI, w.marker_change_m[p] * 1e3, w.rss_m2[p],
                   3 * static_cast<int>(observations.list.size()));
    }
  }
}

// Whether the oracle and each variant met the targets at this seed.
void TallySeed(uint32_t seed, size_t levels, const std::vector<Variant>& variants, LambdaTally* tally) {
  const bool oracle_met = tally->oracle_near == static_cast<int>(levels) && tally->oracle_better >= 2;
  tally->oracle_seeds_met += oracle_met ? 1 : 0;
  std::fprintf(stderr,
               "seed %u marker oracle: within 10 %% of the best at %d of %zu levels, "
               "better than the default at %d%s\n",
               seed, tally->oracle_near, levels, tally->oracle_better, oracle_met ? " (met)" : "");
  for (size_t i = 0; i < variants.size(); ++i) {
    const bool met = tally->near[i] == static_cast<int>(levels) && tally->better[i] >= 2;
    tally->seeds_met[i] += met ? 1 : 0;
    std::fprintf(stderr, "seed %u %s: within 10 %% of the best at %d of %zu levels, better than the default at %d%s\n",
                 seed, variants[i].name.c_str(), tally->near[i], levels, tally->better[i], met ? " (met)" : "");
  }
}

void PrintLambdaSummary(LambdaTally* tally, const std::vector<Variant>& variants, size_t num_seeds) {
  std::vector<double>& ratios = tally->oracle_ratios;
  const int cases = tally->cases;
  std::sort(ratios.begin(), ratios.end());
  const int within = static_cast<int>(std::count_if(ratios.begin(), ratios.end(), [](double r) { return r <= 1.1; }));
  std::printf("\n| marker oracle | seeds meeting both targets | clips within 10 %% | its λ the best | "
              "joint RMS / best: median | 90th percentile | worst |\n|---|---|---|---|---|---|---|\n");
  std::printf("| | %d of %zu | %d of %d | %d of %d | %.3f | %.3f | %.3f |\n", tally->oracle_seeds_met, num_seeds,
              within, cases, tally->oracle_is_best, cases, ratios[ratios.size() / 2],
              ratios[std::min(ratios.size() - 1, ratios.size() * 9 / 10)], ratios.back());
  std::printf("\n| variant | picks at the oracle's λ (±¼ decade) |\n|---|---|\n");
  for (size_t i = 0; i < variants.size(); ++i) {
    std::printf("| %s | %d of %d |\n", variants[i].name.c_str(), tally->variant_at_oracle[i], cases);
  }
  std::printf("\n| variant | seeds meeting both targets | mean cost × | worst cost × |\n|---|---|---|---|\n");
  for (size_t i = 0; i < variants.size(); ++i) {
    std::printf("| %s | %d of %zu | %.2f | %.2f |\n", variants[i].name.c_str(), tally->seeds_met[i], num_seeds,
                tally->sum_cost[i] / cases, tally->worst_cost[i]);
  }
}

void LambdaMode(const kinematics::Model& model) {
  const std::vector<Variant> variants = ParseVariants(FLAGS_variants);
  const std::vector<double> noises = Numbers(FLAGS_noises);
  LambdaTally tally(variants.size());
  std::printf("| seed | noise mm | default ° | best fixed ° (λ) | marker oracle ° (λ, mm) |");
  for (const Variant& v : variants) std::printf(" %s λ | ° | cost × |", v.name.c_str());
  std::printf("\n|---|---|---|---|---|");
  for (size_t i = 0; i < variants.size(); ++i) std::printf("---|---|---|");
  std::printf("\n");
  for (double seed_value : Numbers(FLAGS_seeds)) {
    const uint32_t seed = static_cast<uint32_t>(seed_value);
    tally.near.assign(variants.size(), 0);
    tally.better.assign(variants.size(), 0);
    tally.oracle_near = tally.oracle_better = 0;
    for (double noise : noises) {
      const core::SynthCapture capture = LambdaClip(model, seed, noise);
      const core::Observations observations = ObservationsOf(model, capture.markers);
      const core::FitOptions options = DefaultOptions();
      const GridFits fits = FitGrid(model, observations, options, capture, seed, noise);
      std::printf("| %u | %.1f | %.3f | %.3f (%.2g) | %.3f (%.2g, %.3f) |", seed, noise, fits.at_default, fits.best,
                  fits.best_lambda, fits.oracle_rms, fits.oracle_lambda, fits.oracle_mm);
      if (fits.oracle_rms <= 1.1 * fits.best) ++tally.oracle_near;
      if (fits.oracle_rms < fits.at_default) ++tally.oracle_better;
      if (fits.oracle_lambda == fits.best_lambda) ++tally.oracle_is_best;
      tally.oracle_ratios.push_back(fits.oracle_rms / fits.best);
      RunVariants(model, observations, options, capture, fits, variants, seed, noise, &tally);
      ++tally.cases;
      std::printf("\n");
      std::fflush(stdout);
    }
    TallySeed(seed, noises.size(), variants, &tally);
  }
  PrintLambdaSummary(&tally, variants, Numbers(FLAGS_seeds).size());
}

// Raw curves for choosing a criterion: per clip, the truth error of the fixed-lambda fits, of
// the default fit re-solved on its own basis at each lambda of a quarter-decade grid (what the
// automatic weight can reach), and each variant's criterion over the same grid. Lines:
// "fixed seed noise lambda rms", "resolved seed noise lambda rms", "criterion seed noise name
// lambda value".
void CurvesMode(const kinematics::Model& model) {
  const std::vector<Variant> variants = ParseVariants(FLAGS_variants);
  for (double seed_value : Numbers(FLAGS_seeds)) {
    const uint32_t seed = static_cast<uint32_t>(seed_value);
    for (double noise : Numbers(FLAGS_noises)) {
      const core::SynthCapture capture = LambdaClip(model, seed, noise);
      std::string error;
      const core::Observations observations = ObservationsOf(model, capture.markers);
      const core::FitOptions options = DefaultOptions();
      core::FitResult default_fit;
      for (double lambda : kLambdaGrid) {
        core::FitOptions fixed = options;
        fixed.prior.lambda = lambda;
        core::FitResult fit;
        if (!core::FitTrajectory(model, observations, fixed, &fit, &error)) Die(error);
        std::printf("fixed %u %.1f %.4g %.5f\n", seed, noise, lambda, JointRmsDeg(*fit.trajectory, capture));
        if (lambda == options.prior.lambda) default_fit = fit;
      }
      for (int i = 0; i <= 12; ++i) {
        const double lambda = 1e-13 * std::pow(10.0, i / 4.0);
        core::AutoLambdaOptions one;
        one.criterion = core::LambdaCriterion::kHeldOutSamples;
        one.min_lambda = lambda;
        one.max_lambda = lambda * 1.0001;
        one.full_grid = true;
        core::FitResult resolved = default_fit;
        core::AutoLambdaResult selection;
        if (!core::ApplyAutoLambda(
                model, observations, options, core::WindowOptions{}, one, &resolved, &selection, &error)) {
          Die(error);
        }
        std::printf("resolved %u %.1f %.4g %.5f\n", seed, noise, lambda, JointRmsDeg(*resolved.trajectory, capture));
      }
      const auto& trajectory = dynamic_cast<const core::BasisTrajectory&>(*default_fit.trajectory);
      for (const Variant& variant : variants) {
        core::AutoLambdaOptions full = variant.options;
        full.min_lambda = 1e-13;
        full.max_lambda = 1.0001e-10;
        full.points_per_decade = 4;
        full.full_grid = true;
        core::LambdaSelection selection;
        if (!core::SelectLambda(model, observations, options, trajectory, default_fit.term_parameters, full,
                                &selection, &error)) {
          Die(error);
        }
        for (size_t i = 0; i < selection.lambdas.size(); ++i) {
          std::printf("criterion %u %.1f %s %.4g %.8g\n", seed, noise, variant.name.c_str(), selection.lambdas[i],
                      selection.criterion[i]);
        }
      }
      std::fflush(stdout);
    }
  }
}

void UncertaintyMode(const kinematics::Model& model) {
  std::printf("| seed | within ±2σ | σ dropout / outside | s mm | cost × |\n|---|---|---|---|---|\n");
  for (double seed_value : Numbers(FLAGS_seeds)) {
    const uint32_t seed = static_cast<uint32_t>(seed_value);
    core::SynthOptions synth;
    synth.duration_s = 3;
    synth.noise_mm = 1;
    synth.occlusion_rate = 0.5;
    synth.limb_dropouts = 1;
    synth.dropout_s = 0.5;
    synth.seed = seed;
    core::SynthCapture capture;
    std::string error;
    if (!core::SynthesizeCapture(model, synth, &capture, &error)) Die(error);
    const core::Observations observations = ObservationsOf(model, capture.markers);
    const core::FitOptions options = DefaultOptions();
    core::UncertaintyOptions uncertainty_options;
    if (!ParseDataWeights(FLAGS_weights, &uncertainty_options.data_weights)) Die("--weights must be fit, scale or raw");
    core::FitResult fit;
    core::Uncertainty u;
    double fit_cpu = INFINITY, uncertainty_cpu = INFINITY;
    for (int r = 0; r < std::max(FLAGS_repeats, 1); ++r) {
      const double fit_start = CpuSeconds();
      if (!core::FitTrajectory(model, observations, options, &fit, &error)) Die(error);
      fit_cpu = std::min(fit_cpu, CpuSeconds() - fit_start);
      const double uncertainty_start = CpuSeconds();
      if (!core::ComputeUncertainty(model, observations, options, core::WindowOptions{}, fit, capture.times,
                                    uncertainty_options, &u, &error)) {
        Die(error);
      }
      uncertainty_cpu = std::min(uncertainty_cpu, CpuSeconds() - uncertainty_start);
    }
    const Eigen::MatrixXd q = fit.trajectory->Evaluate(capture.times, 0);
    int inside = 0, total = 0;
    for (int k = 0; k < q.rows(); ++k) {
      for (int dof = 6; dof < q.cols(); ++dof) {
        inside += std::abs(q(k, dof) - capture.truth(k, dof)) <= 2 * u.sigma(k, dof) ? 1 : 0;
        ++total;
      }
    }
    if (FLAGS_per_dof) {
      for (int dof = 6; dof < q.cols(); ++dof) {
        int in = 0;
        double worst = 0;
        for (int k = 0; k < q.rows(); ++k) {
          const double z = std::abs(q(k, dof) - capture.truth(k, dof)) / u.sigma(k, dof);
          in += z <= 2 ? 1 : 0;
          worst = std::max(worst, z);
        }
        std::fprintf(stderr, "seed %u %s: %.1f %% within 2 sigma, worst %.1f sigma, mean sigma %.3f deg\n", seed,
                     model.dof_names()[dof].c_str(), 100.0 * in / q.rows(), worst,
                     u.sigma.col(dof).mean() * 180 / M_PI);
      }
    }
    const nlohmann::json description = nlohmann::json::parse(capture.description_json);
    const auto& dropout = description["dropouts"][0];
    const int start = dropout["start"], end = dropout["end"];
    std::vector<int> dofs;
    for (const kinematics::Limb& limb : kinematics::FindLimbs(model)) {
      if (limb.name == dropout["limb"].get<std::string>()) dofs = limb.dofs;
    }
    double in_sum = 0, out_sum = 0;
    int in_count = 0, out_count = 0;
    const int margin = static_cast<int>(0.5 * observations.rate);
    for (int k = 0; k < q.rows(); ++k) {
      for (int dof : dofs) {
        if (k >= start && k < end) {
          in_sum += u.sigma(k, dof);
          ++in_count;
        } else if (k < start - margin || k >= end + margin) {
          out_sum += u.sigma(k, dof);
          ++out_count;
        }
      }
    }
    std::printf("| %u | %.1f %% | %.1f | %.2f | %.2f |\n", seed, 100.0 * inside / total,
                (in_sum / std::max(in_count, 1)) / (out_sum / std::max(out_count, 1)), u.residual_sigma_m[0] * 1e3,
                1 + uncertainty_cpu / fit_cpu);
    std::fflush(stdout);
  }
}

}  // namespace
}  // namespace wavefit

int main(int argc, char** argv) {
  gflags::ParseCommandLineFlags(&argc, &argv, true);
  const wavefit::kinematics::Model model = wavefit::Performer();
  if (FLAGS_mode == "lambda") wavefit::LambdaMode(model);
  else if (FLAGS_mode == "curves") wavefit::CurvesMode(model);
  else if (FLAGS_mode == "uncertainty") wavefit::UncertaintyMode(model);
  else wavefit::Die("--mode must be lambda or uncertainty, got '" + FLAGS_mode + "'");
  return 0;
}
