#include "core/io/trc.h"

#include <charconv>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <sstream>

#include "core/io/read_file.h"
#include "core/io/atomic_file.h"
#include "core/io/csv.h"

namespace wavefit::io {
namespace {

// Splits `text` into lines, dropping a trailing CR from each.
std::vector<std::string> Lines(const std::string& text) {
  std::vector<std::string> lines;
  size_t begin = 0;
  while (begin < text.size()) {
    size_t end = text.find('\n', begin);
    if (end == std::string::npos) end = text.size();
    std::string line = text.substr(begin, end - begin);
    if (!line.empty() && line.back() == '\r') line.pop_back();
    lines.push_back(std::move(line));
    begin = end + 1;
  }
  return lines;
}

bool IsBlank(const std::string& line) { return Trim(line).empty(); }

bool IsNan(const std::string& field) {
  if (field.size() < 3) return false;
  std::string lower;
  for (char c : field) lower += static_cast<char>(std::tolower(static_cast<unsigned char>(c)));
  return lower == "nan" || lower == "-nan" || lower == "+nan" || lower.rfind("nan(", 0) == 0 ||
         lower.rfind("-nan(", 0) == 0 || lower == "1.#qnan" || lower == "-1.#ind";
}

// A marker name as a TRC field: tabs, line breaks and other control characters (possible in a
// C3D label) would break the layout, so they become '_'.
std::string TrcField(const std::string& name) {
  std::string out = name;
  for (char& c : out) {
    if (static_cast<unsigned char>(c) < 32 || c == 127) c = '_';
  }
  return out;
}

std::string FileName(const std::string& path) {
  const size_t slash = path.find_last_of("/\\");
  return slash == std::string::npos ? path : path.substr(slash + 1);
}

// Errors as "NAME:LINE: message" (line 0: "NAME: message").
struct TrcFail {
  const std::string& name;
  std::string* error;
  bool operator()(size_t line, const std::string& message) const {
    *error = name + (line > 0 ? ":" + std::to_string(line) : std::string()) + ": " + message;
    return false;
  }
};

// What lines 1-3 say: the DataRate, NumFrames, NumMarkers and Units columns (matched by name).
struct TrcHeader {
  double rate = 0;
  long long num_frames = 0, num_markers = 0;
  std::string units;  // canonical: "mm", "cm" or "m"
  double to_metres = 0;
};

bool ReadTrcHeader(const std::vector<std::string>& lines,
                   size_t text_size,
                   const TrcFail& fail,
                   TrcHeader* header) {
  if (lines.empty()) return fail(0, "empty file");
  if (lines[0].rfind("PathFileType", 0) != 0) {
    return fail(1, "not a TRC file (first line does not start with PathFileType)");
  }
  if (lines.size() < 5) return fail(lines.size(), "truncated TRC header (needs 5 lines)");
  const std::vector<std::string> keys = SplitAndTrim(lines[1], '\t');
  const std::vector<std::string> values = SplitAndTrim(lines[2], '\t');
  auto value_of = [&](const std::string& key, std::string* value) {
    for (size_t i = 0; i < keys.size(); ++i) {
      if (keys[i] == key) {
        *value = i < values.size() ? values[i] : std::string();
        return true;
      }
    }
    return false;
  };
  std::string field;
  if (!value_of("DataRate", &field)) return fail(2, "header has no DataRate");
  if (!ParseDouble(field, &header->rate) || !(header->rate > 0) || header->rate > 1e7) {
    return fail(3, "DataRate '" + field + "' is not a positive number");
  }
  long long& num_frames = header->num_frames;
  long long& num_markers = header->num_markers;
  if (!value_of("NumFrames", &field)) return fail(2, "header has no NumFrames");
  if (!ParseInt(field, &num_frames) || num_frames < 0) return fail(3, "NumFrames '" + field + "' is not a count");
  if (!value_of("NumMarkers", &field)) return fail(2, "header has no NumMarkers");
  if (!ParseInt(field, &num_markers) || num_markers <= 0) {
    return fail(3, "NumMarkers '" + field + "' is not a positive count");
  }
  if (!value_of("Units", &field)) return fail(2, "header has no Units");
  header->to_metres = UnitsToMetres(field, &header->units);
  if (header->to_metres == 0) return fail(3, "unknown Units '" + field + "' (expected mm, cm or m)");
  // Absurd counts: each marker needs at least 3 tab characters on every row and in the header.
  if (static_cast<unsigned long long>(num_markers) > text_size / 3 + 1) {
    return fail(3, "absurd NumMarkers " + std::to_string(num_markers) + " for a " +
                       std::to_string(text_size) + "-byte file");
  }
  // Every data row holds at least 3 * NumMarkers + 1 tabs, so a NumFrames that cannot fit is a
  // truncated file (and bounds the allocation of the rows by the file size).
  if (static_cast<unsigned long long>(num_frames) * (3 * static_cast<unsigned long long>(num_markers) + 1) >
      text_size) {
    return fail(3, "truncated file: NumFrames " + std::to_string(num_frames) + " x NumMarkers " +
                       std::to_string(num_markers) + " cannot fit in " + std::to_string(text_size) + " bytes");
  }
  return true;
}

// The marker-name row (line 4): "Frame#", "Time", then names; empty fields are layout, not names.
bool ReadMarkerNames(const std::string& line, const TrcHeader& header, const TrcFail& fail, MarkerData* out) {
  std::vector<std::string> name_fields = SplitAndTrim(line, '\t');
  if (name_fields.size() < 2 || name_fields[0] != "Frame#") {
    return fail(4, "expected the marker-name row starting with Frame#");
  }
  for (size_t i = 2; i < name_fields.size(); ++i) {
    if (!name_fields[i].empty()) out->names.push_back(name_fields[i]);
  }
  if (static_cast<long long>(out->names.size()) != header.num_markers) {
    return fail(4, "NumMarkers is " + std::to_string(header.num_markers) + " but the name row has " +
                       std::to_string(out->names.size()) + " names");
  }
  for (size_t i = 0; i < out->names.size(); ++i) {
    for (size_t j = 0; j < i; ++j) {
      if (out->names[i] == out->names[j]) return fail(4, "duplicate marker name '" + out->names[i] + "'");
    }
  }
  return true;
}

// One data row's fields: Frame#, Time and exactly 3 per marker (empty fields beyond are layout).
bool CheckColumnCount(const std::vector<std::string>& fields,
                      size_t markers,
                      size_t line_number,
                      const TrcFail& fail) {
  const size_t expected_fields = 2 + 3 * markers;
  if (fields.size() < expected_fields) {
    return fail(line_number, "wrong column count: " + std::to_string(fields.size()) + " fields, expected " +
                                 std::to_string(expected_fields) + " (Frame#, Time, 3 x " +
                                 std::to_string(markers) + " markers)");
  }
  for (size_t i = expected_fields; i < fields.size(); ++i) {
    if (!fields[i].empty()) {
      return fail(line_number, "wrong column count: " + std::to_string(fields.size()) +
                                   " fields, expected " + std::to_string(expected_fields));
    }
  }
  return true;
}

// Appends one data row's markers to `positions` and `visible` (metres; missing: zero, not visible).
bool ReadDataRow(const std::vector<std::string>& fields,
                 const MarkerData& out,
                 double to_metres,
                 size_t line_number,
                 const TrcFail& fail,
                 std::vector<Eigen::Vector3d>* positions,
                 std::vector<uint8_t>* visible) {
  for (size_t k = 0; k < out.names.size(); ++k) {
    double xyz[3];
    bool missing = false;
    for (int a = 0; a < 3; ++a) {
      const std::string& f = fields[2 + 3 * k + a];
      if (f.empty() || IsNan(f)) {
        missing = true;
        xyz[a] = 0;
      } else if (!ParseDouble(f, &xyz[a])) {
        return fail(line_number, "marker " + out.names[k] + ": '" + f + "' is not a number (column " +
                                     std::to_string(3 + 3 * k + a) + ")");
      }
    }
    // Exactly (0, 0, 0) is the "not tracked" sentinel of several exporters (the Hamner
    // running trial's L.Bicep, and the C3D convention), never a real marker position.
    if (!missing && xyz[0] == 0 && xyz[1] == 0 && xyz[2] == 0) missing = true;
    if (missing) {
      positions->push_back(Eigen::Vector3d::Zero());
      visible->push_back(0);
    } else {
      positions->push_back(Eigen::Vector3d(xyz[0], xyz[1], xyz[2]) * to_metres);
      visible->push_back(1);
    }
  }
  return true;
}

// The data rows: after the X1/Y1/Z1 row (line 5) and any blank lines, exactly NumFrames of them.
bool ReadDataRows(const std::vector<std::string>& lines,
                  const TrcHeader& header,
                  const TrcFail& fail,
                  MarkerData* out) {
  const size_t m = out->names.size();
  const long long num_frames = header.num_frames;
  std::vector<Eigen::Vector3d> positions;
  std::vector<uint8_t> visible;
  positions.reserve(static_cast<size_t>(num_frames) * m);
  visible.reserve(static_cast<size_t>(num_frames) * m);
  long long rows = 0;
  for (size_t l = 5; l < lines.size(); ++l) {
    if (IsBlank(lines[l])) continue;
    const size_t line_number = l + 1;
    if (rows == num_frames) {
      return fail(line_number, "more data rows than NumFrames " + std::to_string(num_frames));
    }
    const std::vector<std::string> fields = SplitAndTrim(lines[l], '\t');
    if (!CheckColumnCount(fields, m, line_number, fail)) return false;
    if (rows == 0) {
      double t0 = 0;
      if (ParseDouble(fields[1], &t0)) out->file_first_time = t0;
    }
    if (!ReadDataRow(fields, *out, header.to_metres, line_number, fail, &positions, &visible)) return false;
    ++rows;
  }
  if (rows < num_frames) {
    return fail(lines.size(), "truncated file: NumFrames is " + std::to_string(num_frames) + " but there are " +
                                  std::to_string(rows) + " data rows");
  }
  if (rows == 0) return fail(lines.size(), "no data rows");
  out->positions = std::move(positions);
  out->visible = std::move(visible);
  return true;
}

}  // namespace

bool ParseTrc(const std::string& text, const std::string& name, MarkerData* data, std::string* error) {
  const TrcFail fail{name, error};
  const std::vector<std::string> lines = Lines(text);
  TrcHeader header;
  if (!ReadTrcHeader(lines, text.size(), fail, &header)) return false;
  MarkerData out;
  out.source = name;
  out.source_units = header.units;
  out.rate = header.rate;
  if (!ReadMarkerNames(lines[3], header, fail, &out)) return false;
  if (!ReadDataRows(lines, header, fail, &out)) return false;
  *data = std::move(out);
  return true;
}

bool ReadTrc(const std::string& path, MarkerData* data, std::string* error) {
  std::string text;
  if (!io::ReadFileBytes(path, &text, error)) return false;
  return ParseTrc(text, path, data, error);
}

std::string FormatTrc(const MarkerData& data, const std::string& file_name) {
  const int frames = data.num_frames();
  const int m = data.num_markers();
  std::string out;
  out.reserve(static_cast<size_t>(frames) * m * 36 + 1024);
  char buffer[64];
  // OpenSim writes rates as %.6f; a rate that does not survive that is written in full.
  auto rate_text = [&](double r) {
    std::snprintf(buffer, sizeof(buffer), "%.6f", r);
    if (std::fabs(std::strtod(buffer, nullptr) - r) > 1e-12 * r) std::snprintf(buffer, sizeof(buffer), "%.17g", r);
    return std::string(buffer);
  };
  out += "PathFileType\t4\t(X/Y/Z)\t" + TrcField(file_name) + "\n";
  out += "DataRate\tCameraRate\tNumFrames\tNumMarkers\tUnits\tOrigDataRate\tOrigDataStartFrame\tOrigNumFrames\n";
  out += rate_text(data.rate) + "\t" + rate_text(data.rate) + "\t" + std::to_string(frames) + "\t" +
         std::to_string(m) + "\tmm\t" + rate_text(data.rate) + "\t" +
         std::to_string(1 + static_cast<long long>(std::llround(data.start_time * data.rate))) + "\t" +
         std::to_string(frames) + "\n";
  out += "Frame#\tTime";
  for (const std::string& name : data.names) out += "\t" + TrcField(name) + "\t\t";
  out += "\n\t";
  for (int k = 1; k <= m; ++k) {
    const std::string n = std::to_string(k);
    out += "\tX" + n + "\tY" + n + "\tZ" + n;
  }
  out += "\n\n";
  // std::to_chars writes what printf's %.9g and %.6f write in the C locale, several times faster
  // (a long clip's file holds millions of numbers).
  auto append = [&](double value, std::chars_format format, int precision) {
    const std::to_chars_result end = std::to_chars(buffer, buffer + sizeof(buffer), value, format, precision);
    out.append(buffer, end.ptr);
  };
  for (int f = 0; f < frames; ++f) {
    out += std::to_string(f + 1);
    out += '\t';
    append(data.time(f), std::chars_format::general, 9);
    for (int k = 0; k < m; ++k) {
      if (!data.is_visible(f, k)) {
        out += "\tNaN\tNaN\tNaN";
        continue;
      }
      const Eigen::Vector3d& p = data.position(f, k);
      for (int c = 0; c < 3; ++c) {
        out += '\t';
        append(p[c] * 1e3, std::chars_format::fixed, 6);
      }
    }
    out += '\n';
  }
  return out;
}

bool WriteTrc(const std::string& path, const MarkerData& data, std::string* error) {
  if (data.num_markers() == 0 || data.num_frames() == 0) {
    *error = path + ": no marker data to write";
    return false;
  }
  if (!(data.rate > 0) || !std::isfinite(data.rate)) {
    *error = path + ": cannot write a TRC with frame rate " + std::to_string(data.rate);
    return false;
  }
  return WriteFileAtomically(path, FormatTrc(data, FileName(path)), error);
}

}  // namespace wavefit::io
