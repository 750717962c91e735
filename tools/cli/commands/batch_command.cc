// wavefit batch: fit a library of clips, each as its own `wavefit fit` process, N at a time, on
// one machine or as one shard of a Slurm job array; and merge the shards' summaries.

#include <fcntl.h>
#include <gflags/gflags.h>
#include <sched.h>
#include <sys/stat.h>
#include <sys/types.h>
#include <sys/wait.h>
#include <unistd.h>

#include <algorithm>
#include <cerrno>
#include <chrono>
#include <cstdio>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <map>
#include <set>
#include <string>
#include <thread>
#include <vector>

#include "core/io/atomic_file.h"
#include "core/io/csv.h"
#include "tools/cli/batch/fit_process.h"
#include "tools/cli/batch/manifest.h"
#include "tools/cli/batch/summary.h"
#include "tools/cli/command.h"
#include "tools/cli/flags.h"

DEFINE_string(manifest, "", "Manifest CSV of the clips, one a row: markers (required), clip, flagfile, flags; paths relative to the manifest (README, Libraries).");
DEFINE_string(markers_glob, "", "Instead of --manifest: the marker files matching this glob ('*' within a folder, '**' any folders, e.g. 'captures/**/*.c3d'); clip ids are their paths below the glob's fixed folders, '/' as '_'.");
DEFINE_int32(jobs, 0, "Clips fitted at once, each a wavefit fit process; 0: as many as this process has CPUs.");
DEFINE_bool(resume, false, "Skip clips whose outputs in --out are complete and were made with the same options and input files (report.json options_hash).");
DEFINE_string(shard, "", "I/N: fit only every N-th clip of the manifest from the I-th (0-based), and write --out/shard-I-of-N.csv instead of the summary (a Slurm array task; see tools/slurm/wavefit_array.sbatch).");
DEFINE_string(collect, "", "DIR: merge DIR/shard-I-of-N.csv of every shard into DIR/summary.csv and summary.md, in manifest order.");

namespace wavefit::tools {
namespace {

const char kName[] = "batch";

using batch::ClipSummary;
using batch::CurrentOptionsHash;
using batch::FailureReason;
using batch::ManifestRow;
using batch::Spawn;
using batch::WaitFor;

double Now() {
  return std::chrono::duration<double>(std::chrono::steady_clock::now().time_since_epoch()).count();
}

int AvailableCpus() {
  cpu_set_t set;
  if (::sched_getaffinity(0, sizeof(set), &set) == 0 && CPU_COUNT(&set) > 0) return CPU_COUNT(&set);
  return std::max(1u, std::thread::hardware_concurrency());
}

std::string Duration(double seconds) {
  char text[32];
  const long long s = static_cast<long long>(seconds + 0.5);
  if (s >= 3600) std::snprintf(text, sizeof(text), "%lldh%02lldm", s / 3600, (s / 60) % 60);
  else if (s >= 60) std::snprintf(text, sizeof(text), "%lldm%02llds", s / 60, s % 60);
  else std::snprintf(text, sizeof(text), "%llds", s);
  return text;
}

// `wavefit fit` flags given to the batch itself (on its command line or in a --flagfile), passed
// on to every clip before the clip's own flag file and flags.
std::vector<std::string> ForwardedFitFlags() {
  const Command* fit = nullptr;
  for (const Command& command : RegisteredCommands()) {
    if (command.name == "fit") fit = &command;
  }
  std::vector<std::string> forwarded;
  if (fit == nullptr) return forwarded;
  std::vector<gflags::CommandLineFlagInfo> flags;
  gflags::GetAllFlags(&flags);
  for (const auto& flag : flags) {
    if (flag.is_default || flag.name == "out" || flag.name == "markers" || flag.name == "print_options_hash") continue;
    const bool fit_flag = flag.filename == fit->file ||
                          std::find(fit->shared_flags.begin(), fit->shared_flags.end(), flag.name) !=
                              fit->shared_flags.end();
    if (fit_flag) forwarded.push_back("--" + flag.name + "=" + flag.current_value);
  }
  return forwarded;
}

std::vector<std::string> FitArguments(const std::vector<std::string>& forwarded,
                                      const ManifestRow& row,
                                      const std::string& clip_dir) {
  std::vector<std::string> args = {"wavefit", "fit"};
  args.insert(args.end(), forwarded.begin(), forwarded.end());
  if (!row.flagfile.empty()) args.push_back("--flagfile=" + row.flagfile);
  args.insert(args.end(), row.flags.begin(), row.flags.end());
  args.push_back("--markers=" + row.markers);
  args.push_back("--out=" + clip_dir);
  return args;
}

bool IsFile(const std::string& path) {
  struct stat st;
  return ::stat(path.c_str(), &st) == 0 && S_ISREG(st.st_mode);
}

long long FileSize(const std::string& path) {
  struct stat st;
  return ::stat(path.c_str(), &st) == 0 ? static_cast<long long>(st.st_size) : 0;
}

enum class Outcome { kPending, kRunning, kOk, kFailed, kUpToDate };

struct ClipState {
  Outcome outcome = Outcome::kPending;
  std::string error;
  int frames = 0;
  double marker_rms_mm = 0;
  double started = 0;
  long long bytes = 0;  // Of the marker file: the measure of work left for the ETA.
};

class Batch {
 public:
  Batch(std::vector<ManifestRow> rows, std::string out, int jobs, bool resume)
      : rows_(std::move(rows)), out_(std::move(out)), jobs_(jobs), resume_(resume), states_(rows_.size()) {
    forwarded_ = ForwardedFitFlags();
    for (size_t i = 0; i < rows_.size(); ++i) {
      states_[i].bytes = std::max(1LL, FileSize(rows_[i].markers));
      bytes_total_ += states_[i].bytes;
    }
    progress_on_terminal_ = ::isatty(2);
  }

  // Fits every clip; @returns their summaries in manifest order.
  std::vector<ClipSummary> Run() {
    start_ = last_progress_ = Now();
    size_t next = 0;
    while (next < rows_.size() || !running_.empty()) {
      while (next < rows_.size() && static_cast<int>(running_.size()) < jobs_) Launch(next++);
      if (running_.empty()) continue;
      int status = 0;
      const pid_t pid = WaitFor(-1, &status);
      if (pid < 0) break;  // No children left: nothing is running after all.
      const auto it = running_.find(pid);
      if (it == running_.end()) continue;
      const size_t index = it->second;
      running_.erase(it);
      Finish(index, status);
    }
    Progress(/*final=*/true);
    std::vector<ClipSummary> summaries;
    for (size_t i = 0; i < rows_.size(); ++i) summaries.push_back(Summarise(i));
    return summaries;
  }

 private:
  std::string ClipDir(size_t index) const { return out_ + "/" + rows_[index].clip; }

  void Launch(size_t index) {
    ClipState& state = states_[index];
    const ManifestRow& row = rows_[index];
    const std::string dir = ClipDir(index);
    const std::vector<std::string> args = FitArguments(forwarded_, row, dir);
    if (resume_ && UpToDate(index, args)) {
      state.outcome = Outcome::kUpToDate;
      bytes_skipped_ += state.bytes;
      Report(index);
      return;
    }
    std::string error;
    if (!io::MakeDirectories(dir, &error) && !io::MakeDirectories(dir, &error)) {
      Fail(index, error);
      return;
    }
    // A report from an earlier run must not sit beside this run's partial outputs: report.json
    // is written last, so while it is missing the folder is incomplete.
    if (::unlink((dir + "/report.json").c_str()) != 0 && errno != ENOENT) {
      Fail(index, dir + "/report.json: cannot remove the old report: " + std::strerror(errno));
      return;
    }
    const std::string log_path = dir + "/fit.log";
    const int fd = ::open(log_path.c_str(), O_WRONLY | O_CREAT | O_TRUNC | O_CLOEXEC, 0644);
    if (fd < 0) {
      Fail(index, log_path + ": cannot write: " + std::strerror(errno));
      return;
    }
    const pid_t pid = Spawn(args, fd, &error);
    ::close(fd);
    if (pid < 0) {
      Fail(index, error);
      return;
    }
    state.outcome = Outcome::kRunning;
    state.started = Now();
    running_[pid] = index;
  }

  bool UpToDate(size_t index, const std::vector<std::string>& args) {
    const std::string dir = ClipDir(index);
    for (const char* name : {"trajectory.csv", "coefficients.json", "markers_fit.trc", "report.json"}) {
      if (!IsFile(dir + "/" + name)) return false;
    }
    ClipSummary summary;
    std::string recorded, error;
    if (!batch::ReadClipReport(dir + "/report.json", &summary, &recorded, &error) || recorded.empty()) return false;
    if (CurrentOptionsHash(args) != recorded) return false;
    states_[index].frames = summary.frames;
    states_[index].marker_rms_mm = summary.marker_rms_mm;
    return true;
  }

  void Finish(size_t index, int status) {
    ClipState& state = states_[index];
    const std::string dir = ClipDir(index);
    if (!WIFEXITED(status) || WEXITSTATUS(status) != 0) {
      Fail(index, FailureReason(dir + "/fit.log", status));
      return;
    }
    ClipSummary summary;
    std::string error;
    if (!batch::ReadClipReport(dir + "/report.json", &summary, nullptr, &error)) {
      Fail(index, error);
      return;
    }
    state.outcome = Outcome::kOk;
    state.frames = summary.frames;
    state.marker_rms_mm = summary.marker_rms_mm;
    frames_fitted_ += summary.frames;
    bytes_done_ += state.bytes;
    Report(index);
  }

  void Fail(size_t index, const std::string& error) {
    states_[index].outcome = Outcome::kFailed;
    states_[index].error = error;
    // Failures are quick and say nothing of the time the others need.
    bytes_skipped_ += states_[index].bytes;
    Report(index);
  }

  void Report(size_t index) {
    const ClipState& state = states_[index];
    ++finished_;
    char line[512];
    if (state.outcome == Outcome::kOk) {
      std::snprintf(line, sizeof(line), "%d frames, marker RMS %.2f mm, %.1f s", state.frames, state.marker_rms_mm,
                    Now() - state.started);
    } else if (state.outcome == Outcome::kUpToDate) {
      std::snprintf(line, sizeof(line), "%d frames, marker RMS %.2f mm", state.frames, state.marker_rms_mm);
    }
    const char* what = state.outcome == Outcome::kOk ? "ok" : state.outcome == Outcome::kUpToDate ? "up to date" : "failed";
    ClearProgress();
    std::printf("[%d/%zu] %s: %s: %s\n", finished_, rows_.size(), rows_[index].clip.c_str(), what,
                state.outcome == Outcome::kFailed ? state.error.c_str() : line);
    std::fflush(stdout);
    Progress(/*final=*/false);
  }

  void ClearProgress() {
    if (progress_on_terminal_ && progress_shown_) std::fprintf(stderr, "\r\033[K");
    progress_shown_ = false;
  }

  // Clips done, frames per second of this run and the time left, estimated from the size of
  // the marker files left against those fitted: on a terminal kept on one line, in a log
  // every 10 s and at the end.
  void Progress(bool final) {
    const double now = Now(), elapsed = now - start_;
    if (!progress_on_terminal_ && !final && now - last_progress_ < 10) return;
    last_progress_ = now;
    int failed = 0, up_to_date = 0;
    for (const ClipState& state : states_) {
      failed += state.outcome == Outcome::kFailed;
      up_to_date += state.outcome == Outcome::kUpToDate;
    }
    const long long left = bytes_total_ - bytes_done_ - bytes_skipped_;
    std::string eta = "ETA unknown";
    if (final || left <= 0) eta = "done in " + Duration(elapsed);
    else if (bytes_done_ > 0) eta = "ETA " + Duration(elapsed * static_cast<double>(left) / bytes_done_);
    std::fprintf(stderr, "%sprogress: %d/%zu clips (%d failed, %d up to date), %.0f frames/s, %s%s",
                 progress_on_terminal_ ? "\r\033[K" : "", finished_, rows_.size(), failed, up_to_date,
                 elapsed > 0 ? frames_fitted_ / elapsed : 0.0, eta.c_str(),
                 progress_on_terminal_ && !final ? "" : "\n");
    std::fflush(stderr);
    progress_shown_ = progress_on_terminal_ && !final;
  }

  ClipSummary Summarise(size_t index) const {
    ClipSummary summary;
    const ClipState& state = states_[index];
    std::string error = state.error;
    if (state.outcome == Outcome::kOk || state.outcome == Outcome::kUpToDate) {
      if (batch::ReadClipReport(ClipDir(index) + "/report.json", &summary, nullptr, &error)) error.clear();
    } else if (error.empty()) {
      error = "not run";
    }
    summary.row = rows_[index].index + 1;
    summary.clip = rows_[index].clip;
    summary.ok = error.empty();
    summary.error = error;
    return summary;
  }

  std::vector<ManifestRow> rows_;
  std::string out_;
  int jobs_;
  bool resume_;
  std::vector<ClipState> states_;
  std::vector<std::string> forwarded_;
  std::map<pid_t, size_t> running_;
  double start_ = 0, last_progress_ = 0;
  int finished_ = 0;
  long long frames_fitted_ = 0;
  long long bytes_total_ = 0, bytes_done_ = 0, bytes_skipped_ = 0;
  bool progress_on_terminal_ = false, progress_shown_ = false;
};

bool WriteSummaries(const std::string& dir, const std::vector<ClipSummary>& clips, std::string* error) {
  return io::WriteFileAtomically(dir + "/summary.csv", batch::SummaryCsv(clips), error) &&
         io::WriteFileAtomically(dir + "/summary.md", batch::SummaryMarkdown(clips), error);
}

int Collect(const std::string& dir) {
  namespace fs = std::filesystem;
  std::error_code ec;
  if (!fs::is_directory(dir, ec)) return Fail(kName, dir + ": no such folder to collect");
  std::map<int, std::map<int, std::string>> shards;  // N -> I -> path
  for (const auto& entry : fs::directory_iterator(dir, ec)) {
    int shard = 0, num_shards = 0;
    if (batch::ParseShardSummaryName(entry.path().filename().string(), &shard, &num_shards)) {
      shards[num_shards][shard] = entry.path().string();
    }
  }
  if (ec) return Fail(kName, dir + ": cannot list: " + ec.message());
  if (shards.empty()) {
    return Fail(kName, dir + ": no shard summaries (shard-I-of-N.csv, written by wavefit batch --shard=I/N)");
  }
  if (shards.size() > 1) {
    std::string counts;
    for (const auto& [n, files] : shards) counts += (counts.empty() ? "" : ", ") + std::to_string(n);
    return Fail(kName, dir + ": shard summaries of different splits (N = " + counts +
                           "); remove those of the old run");
  }
  const int num_shards = shards.begin()->first;
  const auto& files = shards.begin()->second;
  std::string missing;
  int num_missing = 0;
  for (int i = 0; i < num_shards; ++i) {
    if (files.count(i) == 0 && num_missing++ < 8) missing += (missing.empty() ? "" : ", ") + std::to_string(i);
  }
  if (num_missing > 0) {
    return Fail(kName, dir + ": " + std::to_string(num_missing) + " of " + std::to_string(num_shards) +
                           " shards have no summary (" + missing + (num_missing > 8 ? ", ..." : "") +
                           "): their array tasks failed or are still running");
  }
  std::vector<ClipSummary> clips;
  std::map<int, std::string> row_file;
  std::set<std::string> ids;
  for (const auto& [shard, path] : files) {
    std::ifstream file(path);
    std::string text((std::istreambuf_iterator<char>(file)), std::istreambuf_iterator<char>()), error;
    std::vector<ClipSummary> rows;
    if (!file || !batch::ParseSummaryCsv(text, path, &rows, &error)) {
      return Fail(kName, error.empty() ? path + ": cannot read" : error);
    }
    for (ClipSummary& clip : rows) {
      if ((clip.row - 1) % num_shards != shard) {
        return Fail(kName, path + ": row " + std::to_string(clip.row) + " does not belong to shard " +
                               std::to_string(shard) + " of " + std::to_string(num_shards));
      }
      if (!row_file.emplace(clip.row, path).second || !ids.insert(clip.clip).second) {
        return Fail(kName, path + ": clip '" + clip.clip + "' (row " + std::to_string(clip.row) +
                               ") is also in " + row_file[clip.row]);
      }
      clips.push_back(std::move(clip));
    }
  }
  std::sort(clips.begin(), clips.end(), [](const ClipSummary& a, const ClipSummary& b) { return a.row < b.row; });
  for (size_t i = 0; i < clips.size(); ++i) {
    if (clips[i].row != static_cast<int>(i) + 1) {
      return Fail(kName, dir + ": manifest row " + std::to_string(i + 1) + " is in no shard summary");
    }
  }
  std::string error;
  if (!WriteSummaries(dir, clips, &error)) return Fail(kName, error);
  int failed = 0;
  for (const ClipSummary& clip : clips) {
    failed += !clip.ok;
    if (!clip.ok) std::printf("%s: failed: %s\n", clip.clip.c_str(), clip.error.c_str());
  }
  std::printf("%s from %d shards -> %s/summary.csv\n", batch::TotalsLine(clips).c_str(), num_shards, dir.c_str());
  return failed > 0 ? 1 : 0;
}

int RunBatch(const std::vector<std::string>& args) {
  if (!args.empty()) return Fail(kName, "unexpected argument '" + args[0] + "'");
  if (!FLAGS_collect.empty()) {
    if (!FLAGS_manifest.empty() || !FLAGS_markers_glob.empty() || !FLAGS_shard.empty()) {
      return Fail(kName, "--collect=DIR merges finished shards; it takes no --manifest, --markers_glob or --shard");
    }
    return Collect(FLAGS_collect);
  }
  if (FLAGS_manifest.empty() == FLAGS_markers_glob.empty()) {
    return Fail(kName, "give one of --manifest=FILE.csv and --markers_glob=PATTERN (or --collect=DIR)");
  }
  if (!FLAGS_markers.empty()) {
    return Fail(kName, "--markers is set per clip; list the clips with --manifest or --markers_glob");
  }
  if (FLAGS_out.empty()) return Fail(kName, "--out=DIR is required");
  if (FLAGS_jobs < 0 || FLAGS_jobs > 4096) return Fail(kName, "--jobs must be 0 (the CPUs) to 4096");
  int shard = 0, num_shards = 1;
  std::string error;
  if (!FLAGS_shard.empty() && !batch::ParseShard(FLAGS_shard, &shard, &num_shards, &error)) return Fail(kName, error);

  batch::Manifest manifest;
  if (!FLAGS_manifest.empty() ? !batch::ReadManifest(FLAGS_manifest, &manifest, &error)
                              : !batch::MakeManifestFromGlob(FLAGS_markers_glob, "", &manifest, &error)) {
    return Fail(kName, error);
  }
  if (!io::MakeDirectories(FLAGS_out, &error)) return Fail(kName, error);
  std::vector<ManifestRow> rows = batch::ShardRows(manifest.rows, shard, num_shards);
  const int jobs = std::max(1, std::min(FLAGS_jobs > 0 ? FLAGS_jobs : AvailableCpus(), static_cast<int>(rows.size())));
  const char* plural = rows.size() == 1 ? "" : "s";
  if (num_shards > 1) {
    std::printf("shard %d of %d: %zu clip%s of %zu, %d at a time\n", shard, num_shards, rows.size(), plural,
                manifest.rows.size(), jobs);
  } else {
    std::printf("%zu clip%s, %d at a time\n", rows.size(), plural, jobs);
  }
  std::fflush(stdout);
  Batch batch(std::move(rows), FLAGS_out, jobs, FLAGS_resume);
  const std::vector<ClipSummary> clips = batch.Run();
  std::string written;
  if (num_shards > 1) {
    written = FLAGS_out + "/" + batch::ShardSummaryName(shard, num_shards);
    if (!io::WriteFileAtomically(written, batch::SummaryCsv(clips), &error)) return Fail(kName, error);
  } else {
    written = FLAGS_out + "/summary.csv";
    if (!WriteSummaries(FLAGS_out, clips, &error)) return Fail(kName, error);
  }
  int failed = 0;
  for (const ClipSummary& clip : clips) failed += !clip.ok;
  std::printf("%s -> %s\n", batch::TotalsLine(clips).c_str(), written.c_str());
  return failed > 0 ? 1 : 0;
}

WAVEFIT_REGISTER_COMMAND(batch, Command{
    "batch",
    "Fit a library of clips (a manifest or a glob), each by wavefit fit, N at a time; --shard for a Slurm array, --collect to merge.",
    "--manifest=M.csv|--markers_glob=PATTERN --out=DIR [--jobs=N] [--resume] [--shard=I/N] [fit flags] | --collect=DIR",
    __FILE__,
    {"out"},
    &RunBatch,
    nullptr,
    "fit"});

}  // namespace
}  // namespace wavefit::tools
