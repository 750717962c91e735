#include "tools/cli/batch/summary.h"

#include <cmath>
#include <cstdio>
#include <fstream>
#include <nlohmann/json.hpp>
#include <sstream>

#include "core/io/csv.h"

namespace wavefit::tools::batch {
namespace {

constexpr int kColumns = 13;

std::string Format(const char* format, double value) {
  char buffer[64];
  std::snprintf(buffer, sizeof(buffer), format, value);
  return buffer;
}

// One line, whatever the error said: a summary row must stay one row.
std::string OneLine(const std::string& text) {
  std::string line = text;
  for (char& c : line) {
    if (c == '\n' || c == '\r') c = ' ';
  }
  return io::Trim(line);
}

std::vector<std::string> Cells(const ClipSummary& clip) {
  if (!clip.ok) {
    return {std::to_string(clip.row), clip.clip, "", "", "", "", "", "", "", "", "", "failed", OneLine(clip.error)};
  }
  return {std::to_string(clip.row),
          clip.clip,
          std::to_string(clip.frames),
          Format("%.3f", clip.duration_s),
          clip.method,
          Format("%.3f", clip.marker_rms_mm),
          clip.worst_marker,
          Format("%.3f", clip.worst_marker_rms_mm),
          std::to_string(clip.limit_violations),
          std::to_string(clip.rounds),
          Format("%.2f", clip.seconds),
          "ok",
          ""};
}

template <typename T>
bool Get(const nlohmann::json& report, const char* key, T* value) {
  const auto it = report.find(key);
  if (it == report.end() || it->is_null()) return false;
  try {
    *value = it->get<T>();
  } catch (const nlohmann::json::exception&) {
    return false;
  }
  return true;
}

}  // namespace

bool ReadClipReport(const std::string& path, ClipSummary* summary, std::string* options_hash, std::string* error) {
  std::ifstream file(path);
  if (!file) {
    *error = path + ": no report (the fit did not finish)";
    return false;
  }
  nlohmann::json report;
  try {
    report = nlohmann::json::parse(file);
  } catch (const nlohmann::json::exception& e) {
    *error = path + ": not valid JSON: " + OneLine(e.what());
    return false;
  }
  double rms_m = 0;
  if (!report.is_object() || !Get(report, "frames", &summary->frames) ||
      !Get(report, "duration_s", &summary->duration_s) || !Get(report, "method", &summary->method) ||
      !Get(report, "marker_rms_m", &rms_m) || !Get(report, "total_seconds", &summary->seconds)) {
    *error = path + ": not a wavefit fit report (frames, duration_s, method, marker_rms_m, total_seconds)";
    return false;
  }
  summary->marker_rms_mm = rms_m * 1e3;
  summary->worst_marker.clear();
  summary->worst_marker_rms_mm = 0;
  const auto markers = report.find("per_marker_rms_m");
  if (markers != report.end() && markers->is_object()) {
    double worst = -1;
    for (const auto& [name, value] : markers->items()) {
      if (value.is_number() && value.get<double>() > worst) {
        worst = value.get<double>();
        summary->worst_marker = name;
      }
    }
    if (worst >= 0) summary->worst_marker_rms_mm = worst * 1e3;
  }
  summary->limit_violations = 0;
  const auto limits = report.find("limits");
  if (limits != report.end() && limits->is_object()) {
    int count = 0;
    if (Get(*limits, "position_violations", &count)) summary->limit_violations += count;
    if (Get(*limits, "velocity_violations", &count)) summary->limit_violations += count;
  }
  const auto rounds = report.find("rounds");
  summary->rounds = rounds != report.end() && rounds->is_array() ? static_cast<int>(rounds->size()) : 0;
  summary->ok = true;
  summary->error.clear();
  if (options_hash != nullptr) {
    options_hash->clear();
    Get(report, "options_hash", options_hash);
  }
  return true;
}

std::string SummaryCsvHeader() {
  return "row,clip,frames,duration_s,method,marker_rms_mm,worst_marker,worst_marker_rms_mm,limit_violations,rounds,"
         "seconds,status,error";
}

std::string SummaryCsv(const std::vector<ClipSummary>& clips) {
  std::string text = SummaryCsvHeader() + "\n";
  for (const ClipSummary& clip : clips) {
    const std::vector<std::string> cells = Cells(clip);
    for (size_t i = 0; i < cells.size(); ++i) text += (i ? "," : "") + cells[i];
    text += "\n";
  }
  return text;
}

std::string SummaryMarkdown(const std::vector<ClipSummary>& clips) {
  std::string text =
      "| row | clip | frames | duration s | method | marker RMS mm | worst marker | worst marker RMS mm | "
      "limit violations | rounds | seconds | status | error |\n"
      "|---:|---|---:|---:|---|---:|---|---:|---:|---:|---:|---|---|\n";
  long long frames = 0;
  double duration = 0;
  for (const ClipSummary& clip : clips) {
    std::vector<std::string> cells = Cells(clip);
    for (std::string& cell : cells) {
      // A '|' would end the cell early.
      for (size_t at = cell.find('|'); at != std::string::npos; at = cell.find('|', at + 2)) cell.replace(at, 1, "\\|");
    }
    text += "|";
    for (const std::string& cell : cells) text += " " + cell + " |";
    text += "\n";
    if (clip.ok) {
      frames += clip.frames;
      duration += clip.duration_s;
    }
  }
  text += "\n" + TotalsLine(clips) + "; " + std::to_string(frames) + " frames, " + Format("%.1f", duration) +
          " s of capture fitted.\n";
  return text;
}

std::string TotalsLine(const std::vector<ClipSummary>& clips) {
  int failed = 0;
  for (const ClipSummary& clip : clips) failed += !clip.ok;
  return std::to_string(clips.size()) + (clips.size() == 1 ? " clip: " : " clips: ") + std::to_string(clips.size() - failed) + " ok, " +
         std::to_string(failed) + " failed";
}

bool ParseSummaryCsv(const std::string& text,
                     const std::string& path,
                     std::vector<ClipSummary>* clips,
                     std::string* error) {
  clips->clear();
  std::istringstream stream(text);
  std::string line;
  int line_number = 0;
  auto at = [&](const std::string& message) { return path + ":" + std::to_string(line_number) + ": " + message; };
  if (!std::getline(stream, line) || io::Trim(line) != SummaryCsvHeader()) {
    line_number = 1;
    *error = at("not a wavefit batch summary (header '" + SummaryCsvHeader() + "')");
    return false;
  }
  ++line_number;
  while (std::getline(stream, line)) {
    ++line_number;
    if (!line.empty() && line.back() == '\r') line.pop_back();
    if (line.empty()) continue;
    // The error, last, keeps any commas it holds.
    std::vector<std::string> cells;
    size_t begin = 0;
    for (int i = 0; i + 1 < kColumns; ++i) {
      const size_t comma = line.find(',', begin);
      if (comma == std::string::npos) break;
      cells.push_back(line.substr(begin, comma - begin));
      begin = comma + 1;
    }
    cells.push_back(line.substr(begin));
    if (cells.size() != kColumns) {
      *error = at(std::to_string(cells.size()) + " fields, expected " + std::to_string(kColumns));
      return false;
    }
    ClipSummary clip;
    long long row = 0;
    if (!io::ParseInt(cells[0], &row) || row < 1 || cells[1].empty()) {
      *error = at("bad row number or clip id");
      return false;
    }
    clip.row = static_cast<int>(row);
    clip.clip = cells[1];
    if (cells[11] == "failed") {
      clip.ok = false;
      clip.error = cells[12];
    } else if (cells[11] == "ok") {
      long long frames = 0, violations = 0, rounds = 0;
      if (!io::ParseInt(cells[2], &frames) || !io::ParseDouble(cells[3], &clip.duration_s) ||
          !io::ParseDouble(cells[5], &clip.marker_rms_mm) || !io::ParseDouble(cells[7], &clip.worst_marker_rms_mm) ||
          !io::ParseInt(cells[8], &violations) || !io::ParseInt(cells[9], &rounds) ||
          !io::ParseDouble(cells[10], &clip.seconds)) {
        *error = at("bad number in clip '" + clip.clip + "'");
        return false;
      }
      clip.ok = true;
      clip.frames = static_cast<int>(frames);
      clip.method = cells[4];
      clip.worst_marker = cells[6];
      clip.limit_violations = static_cast<int>(violations);
      clip.rounds = static_cast<int>(rounds);
    } else {
      *error = at("status must be ok or failed, got '" + cells[11] + "'");
      return false;
    }
    clips->push_back(std::move(clip));
  }
  return true;
}

std::string ShardSummaryName(int shard, int num_shards) {
  return "shard-" + std::to_string(shard) + "-of-" + std::to_string(num_shards) + ".csv";
}

bool ParseShardSummaryName(const std::string& name, int* shard, int* num_shards) {
  int consumed = 0;
  if (std::sscanf(name.c_str(), "shard-%d-of-%d.csv%n", shard, num_shards, &consumed) != 2) return false;
  return consumed == static_cast<int>(name.size()) && name == ShardSummaryName(*shard, *num_shards);
}

}  // namespace wavefit::tools::batch
