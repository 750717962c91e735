#pragma once

// The per-clip rows of a batch's summary.csv and summary.md.

#include <string>
#include <vector>

namespace wavefit::tools::batch {

/// One clip of a batch, as summarised from its report.json (or its error).
struct ClipSummary {
  int row = 0;            ///< 1-based position in the manifest: the order of the summary.
  std::string clip;
  bool ok = false;        ///< Fitted; otherwise `error` says why not.
  std::string error;      ///< One line.
  int frames = 0;
  double duration_s = 0;
  std::string method;
  double marker_rms_mm = 0;
  std::string worst_marker;        ///< The marker of the largest per-marker RMS error.
  double worst_marker_rms_mm = 0;
  int limit_violations = 0;        ///< Samples of joints outside their position or velocity limits.
  int rounds = 0;                  ///< Rounds of the adaptive loop, over every window.
  double seconds = 0;              ///< The fit's own time (report.json total_seconds); a time field.
};

/// Reads a fit's report.json into `summary` (all but row, clip and seconds' meaning as above);
/// `options_hash` (may be null) receives its "options_hash" ("" when absent). @returns false
/// with "PATH: ..." when the file is missing, not JSON or lacks a field.
bool ReadClipReport(const std::string& path, ClipSummary* summary, std::string* options_hash, std::string* error);

/// The CSV header of summary.csv: row,clip,frames,duration_s,method,marker_rms_mm,worst_marker,
/// worst_marker_rms_mm,limit_violations,rounds,seconds,status,error. `seconds` is the only time
/// field; `error` is last and may hold commas.
std::string SummaryCsvHeader();

/// summary.csv: the header, then one line per clip in the order given.
std::string SummaryCsv(const std::vector<ClipSummary>& clips);

/// summary.md: a Markdown table of the same columns, then a line of totals.
std::string SummaryMarkdown(const std::vector<ClipSummary>& clips);

/// The last line of a batch: "N clips: K ok, M failed" ("1 clip: ...").
std::string TotalsLine(const std::vector<ClipSummary>& clips);

/// Parses a summary.csv (or a shard's) written by SummaryCsv. @returns false with
/// "PATH:LINE: ..." on a wrong header or a malformed row.
bool ParseSummaryCsv(const std::string& text,
                     const std::string& path,
                     std::vector<ClipSummary>* clips,
                     std::string* error);

/// File name of shard I of N's summary in the batch folder: "shard-I-of-N.csv".
std::string ShardSummaryName(int shard, int num_shards);

/// Parses a name made by ShardSummaryName; false for any other name.
bool ParseShardSummaryName(const std::string& name, int* shard, int* num_shards);

}  // namespace wavefit::tools::batch
