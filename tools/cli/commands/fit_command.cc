// wavefit fit: recover a robot/performer joint trajectory from a marker capture. The fit itself is
// the library's pipeline (core/pipeline/fit_pipeline.h); this file turns flags into its request
// and its notes into terminal lines.

#include <gflags/gflags.h>

#include <cstdio>
#include <cstring>

#include "core/analysis/physics_report.h"
#include "core/pipeline/fit_pipeline.h"
#include "core/pipeline/fit_report.h"
#include "core/pipeline/option_table.h"
#include "tools/cli/batch/options_hash.h"
#include "tools/cli/command.h"
#include "tools/cli/flags.h"
#include "tools/cli/term_registry.h"

DEFINE_bool(print_options_hash, false, "Print the hash of the options and input files that report.json keeps as options_hash, and exit (how wavefit batch --resume tells current outputs).");

namespace wavefit::tools {
namespace {

// Flags of the residual terms, made at start-up from their registrations.
void RegisterFitFlags() {
  RegisterOptionFlags(__FILE__);
  for (const auto& term : RegisteredTerms()) {
    for (const auto& flag : term.flags) {
      auto* current = new std::string(flag.default_value);
      auto* defaults = new std::string(flag.default_value);
      // gflags keeps the name, help and storage pointers for the life of the program; the
      // registerer itself is only the act of registering.
      gflags::FlagRegisterer registerer(strdup(flag.name.c_str()), strdup(flag.help.c_str()), __FILE__, current,
                                        defaults);
    }
  }
}

// The residual terms' flags set FitOptions::terms.
bool TermsFromFlags(core::FitOptions* options, std::string* error) {
  TermFlagValues values;
  for (const auto& term : RegisteredTerms()) {
    for (const auto& flag : term.flags) gflags::GetCommandLineOption(flag.name.c_str(), &values[flag.name]);
  }
  return CreateTerms(values, &options->terms, error);
}

void PrintRound(const core::RoundSummary& round) {
  std::string levels;
  for (int count : round.functions_per_level) levels += (levels.empty() ? "" : "+") + std::to_string(count);
  const std::string stop = round.stop.empty() ? "" : ", stop: " + round.stop;
  std::fprintf(stderr, "round %d: functions %d (%s), +%d -%d, cost %.6g, marker RMS %.2f mm, %d iterations, %.2f s%s\n",
               round.round, round.num_functions, levels.c_str(), round.added, round.removed, round.cost,
               round.marker_rms_m * 1e3, round.iterations, round.seconds, stop.c_str());
}

void PrintWindow(const core::WindowSummary& window, int num_windows, double seconds_left) {
  std::fprintf(stderr, "window %d/%d: %.2f-%.2f s, %d rounds, %d functions, marker RMS %.2f mm, %.1f s, about %.0f s left\n",
               window.index + 1, num_windows, window.start_time, window.end_time, window.rounds, window.functions,
               window.marker_rms_m * 1e3, window.seconds, seconds_left);
}

core::FitPipelineEvents TerminalEvents(const std::string& command) {
  core::FitPipelineEvents events;
  events.on_round = PrintRound;
  events.on_window = PrintWindow;
  events.on_note = [command](const std::string& line, core::NoteKind kind) {
    if (kind == core::NoteKind::kProgress) std::fprintf(stderr, "%s\n", line.c_str());
    else std::fprintf(stderr, "wavefit %s: %s%s\n", command.c_str(), kind == core::NoteKind::kWarning ? "warning: " : "",
                      line.c_str());
  };
  events.on_summary = [](const std::string& line) { std::printf("%s\n", line.c_str()); };
  return events;
}

void PrintSummary(const core::FitRequest& request, const core::FitPipelineResult& fit) {
  std::fputs(core::DataQualitySummary(fit.model, fit.observations, fit.data_quality).c_str(), stdout);
  const std::string windows = fit.windows.empty() ? "" : " in " + std::to_string(fit.windows.size()) + " windows";
  std::printf("%s: %d frames%s, %d observations, marker RMS %.2f mm, max %.1f mm, %d Ceres iterations, %.2f s -> %s/\n",
              core::MethodName(fit.options.method).c_str(), fit.observations.num_frames(), windows.c_str(),
              fit.errors.observations, fit.errors.marker_rms_m * 1e3, fit.errors.max_error_m * 1e3,
              fit.fit.iterations, fit.fit.total_seconds, request.out.c_str());
  const std::string physics = core::ReadPhysicsSummary(request.out + "/report.json");
  if (!physics.empty()) std::printf("%s\n", physics.c_str());
}

int RunFit(const std::vector<std::string>& args) {
  const std::string kName = "fit";
  if (!args.empty()) return Fail(kName, "unexpected argument '" + args[0] + "'");
  if (FLAGS_markers.empty()) return Fail(kName, "--markers=FILE.c3d|FILE.trc is required");
  if (FLAGS_out.empty()) return Fail(kName, "--out=DIR is required");
  const std::string options_hash = CommandOptionsHash(kName, {"out", "dump_jacobian", "print_options_hash", "clean_markers"});
  if (FLAGS_print_options_hash) return std::printf("%s\n", options_hash.c_str()) > 0 ? 0 : 1;
  std::string error;
  core::FitRequest request;
  if (!FitRequestFromFlags(&request, &error) || !TermsFromFlags(&request.fit, &error)) return Fail(kName, error);
  request.options_hash = options_hash;
  core::FitPipelineResult fit;
  if (!core::RunFitPipeline(request, {}, TerminalEvents(kName), "--", &fit, &error)) return Fail(kName, error);
  PrintSummary(request, fit);
  return 0;
}

WAVEFIT_REGISTER_COMMAND(fit, Command{
    "fit",
    "Fit a joint trajectory to a marker capture (batch wavelet, B-spline or sequential IK).",
    "--markers=FILE.c3d|FILE.trc --model=FILE.urdf --markerset=FILE.csv --out=DIR [flags]",
    __FILE__,
    OptionFlagNames(),
    &RunFit,
    &RegisterFitFlags});

}  // namespace
}  // namespace wavefit::tools
