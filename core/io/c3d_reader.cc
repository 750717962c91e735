#include "core/io/c3d_reader.h"

#include "core/io/read_file.h"
#include "core/io/internal/c3d_parameters.h"

#include <algorithm>
#include <cctype>
#include <cmath>
#include <cstdint>
#include <cstring>
#include <iomanip>
#include <limits>
#include <map>
#include <set>
#include <sstream>

namespace wavefit::io {
namespace {
using internal::Format;
using internal::Printable;
using internal::ToInteger;
using internal::kBlock;
using internal::kDec;
using internal::kIntel;
using internal::kMips;

// What the header and the parameter section say about the layout of the 3D data, filled step by
// step: each step reads its own parameters and checks them against what the earlier ones found.
struct Layout {
  int processor = kIntel;
  // Header words (1-based word n at byte 2(n-1)), the fallbacks of the parameters.
  uint16_t header_points = 0, header_analog = 0, header_first = 0, header_last = 0,
           header_data_start = 0;
  double header_scale = 0, header_rate = 0;

  long long points = 0;
  double scale = 0;
  bool float_storage = false;
  double rate = 0;
  long long data_start = 0;
  long long first = 0, last = 0, frames = 0;
  long long analog = 0;
  unsigned long long word = 0, frame_bytes = 0, data_offset = 0;
  std::string units;  // canonical: "mm", "cm" or "m"
  double to_metres = 0;
};

class C3dParser : private internal::C3dParameters {
 public:
  using C3dParameters::C3dParameters;

  bool Parse(MarkerData* data, std::string* error, C3dInfo* info);

 private:
  // The steps of Parse, in the order they run (the order of their checks and warnings).
  bool ReadHeader(Layout* layout, std::string* error);
  bool ReadPointCount(Layout* layout, std::string* error);
  bool ReadScaleAndRate(Layout* layout, std::string* error);
  bool ReadDataStart(Layout* layout, std::string* error);
  bool ReadFrameRange(Layout* layout, std::string* error);
  bool ReadAnalogPerFrame(Layout* layout, std::string* error);
  bool CheckDataSize(Layout* layout, std::string* error);
  bool ReadUnits(Layout* layout, std::string* error);
  // The labels of the points kept (a repeated label drops its later points) into out->names;
  // `kept` receives each kept marker's point index.
  void ReadLabels(const Layout& layout, MarkerData* out, std::vector<int>* kept);
  bool ReadPoints(const Layout& layout, const std::vector<int>& kept, MarkerData* out, std::string* error);
};

bool C3dParser::Parse(MarkerData* data, std::string* error, C3dInfo* info) {
  Layout layout;
  if (!ReadHeader(&layout, error) || !ReadPointCount(&layout, error) ||
      !ReadScaleAndRate(&layout, error) || !ReadDataStart(&layout, error) ||
      !ReadFrameRange(&layout, error) || !ReadAnalogPerFrame(&layout, error) ||
      !CheckDataSize(&layout, error) || !ReadUnits(&layout, error)) {
    return false;
  }
  MarkerData out;
  out.source = name_;
  out.source_units = layout.units;
  out.rate = layout.rate;
  out.start_time = 0;
  out.file_first_time = (layout.first - 1) / layout.rate;
  std::vector<int> kept;
  ReadLabels(layout, &out, &kept);
  out.Resize(static_cast<int>(layout.frames));
  if (!ReadPoints(layout, kept, &out, error)) return false;
  if (info != nullptr) {
    info->processor = layout.processor;
    info->float_storage = layout.float_storage;
    info->point_scale = layout.scale;
    info->first_frame = layout.first;
    info->last_frame = layout.last;
    info->num_points = static_cast<int>(layout.points);
    info->analog_per_frame = layout.analog;
    info->data_start_block = layout.data_start;
  }
  *data = std::move(out);
  return true;
}

// The 512-byte header, the processor type (which sets the byte order for everything after) and
// the parameter section it points to.
bool C3dParser::ReadHeader(Layout* layout, std::string* error) {
  if (bytes_.size() < kBlock) {
    return Fail("truncated file: " + std::to_string(bytes_.size()) +
                    " bytes, shorter than the 512-byte C3D header",
                error);
  }
  uint8_t parameter_block = 0;
  uint8_t key = 0;
  bytes_.U8(0, &parameter_block);
  bytes_.U8(1, &key);
  if (key != 0x50) {
    return Fail("bad magic: byte 2 is " + std::to_string(key) + ", a C3D file has 80 (0x50)", error);
  }
  if (parameter_block == 0) return Fail("header gives parameter block 0", error);
  const size_t parameter_start = (parameter_block - size_t{1}) * kBlock;
  uint8_t processor_byte = 0;
  if (!bytes_.U8(parameter_start + 3, &processor_byte)) {
    return Fail("parameter block " + std::to_string(parameter_block) + " points outside the file (truncated?)", error);
  }
  const int processor = processor_byte;
  if (processor != kIntel && processor != kDec && processor != kMips) {
    return Fail("unknown processor type " + std::to_string(processor) +
                    " (expected 84 Intel, 85 DEC or 86 MIPS)",
                error);
  }
  layout->processor = processor;
  bytes_.set_processor(processor);
  if (!ReadParameters(parameter_start, error)) return false;

  bytes_.U16(2, &layout->header_points);
  bytes_.U16(4, &layout->header_analog);
  bytes_.U16(6, &layout->header_first);
  bytes_.U16(8, &layout->header_last);
  bytes_.Float(12, &layout->header_scale);
  bytes_.U16(16, &layout->header_data_start);
  bytes_.Float(20, &layout->header_rate);
  return true;
}

// Every count below is bounded before it enters any arithmetic: header words are 16-bit, but a
// parameter may be stored as a float holding NaN, 1e38 or a fraction.
bool C3dParser::ReadPointCount(Layout* layout, std::string* error) {
  double value = 0;
  long long points = layout->header_points;
  if (Number("POINT:USED", 0, &value, /*unsigned_int=*/true)) {
    if (!ToInteger(value, 0, 65535, &points)) {
      return Fail("POINT:USED " + Format(value) + " is not a point count (0 to 65535)", error);
    }
    if (points != layout->header_points) {
      Warn("POINT:USED " + std::to_string(points) + " differs from the header's point count " +
           std::to_string(layout->header_points) + "; using POINT:USED");
    }
  }
  if (points <= 0) return Fail("no 3D points (POINT:USED is 0)", error);
  layout->points = points;
  return true;
}

bool C3dParser::ReadScaleAndRate(Layout* layout, std::string* error) {
  double value = 0;
  double scale = layout->header_scale;
  if (Number("POINT:SCALE", 0, &value)) scale = value;
  if (!std::isfinite(scale)) return Fail("POINT:SCALE is not a finite number", error);
  layout->scale = scale;
  layout->float_storage = scale < 0;
  if (!layout->float_storage && scale == 0) return Fail("POINT:SCALE is 0 for integer data", error);

  // Frame times are (frame - 1) / rate: a rate far below 1 Hz would put them beyond any clip.
  constexpr double kMinRate = 1e-3, kMaxRate = 1e7;
  double rate = layout->header_rate;
  if (Number("POINT:RATE", 0, &value)) rate = value;
  if (!(rate >= kMinRate && rate <= kMaxRate)) {
    return Fail("frame rate (POINT:RATE) " + Format(rate) +
                    " is not a positive number from 0.001 to 1e7 Hz",
                error);
  }
  layout->rate = rate;
  return true;
}

bool C3dParser::ReadDataStart(Layout* layout, std::string* error) {
  double value = 0;
  long long data_start = layout->header_data_start;
  if (Number("POINT:DATA_START", 0, &value, /*unsigned_int=*/true)) {
    long long parameter = 0;
    // 2^40 blocks is far beyond any file io::ReadFileBytes accepts, and (block - 1) * 512 stays exact.
    if (!ToInteger(value, 1, 1LL << 40, &parameter)) {
      return Fail("data start block (POINT:DATA_START) " + Format(value) + " is invalid", error);
    }
    if (parameter != data_start) {
      Warn("POINT:DATA_START " + std::to_string(parameter) + " differs from the header's " +
           std::to_string(data_start) + "; using POINT:DATA_START");
    }
    data_start = parameter;
  }
  if (data_start < 1) return Fail("data start block " + std::to_string(data_start) + " is invalid", error);
  layout->data_start = data_start;
  return true;
}

// The header's 16-bit frame numbers, or TRIAL:ACTUAL_START_FIELD/ACTUAL_END_FIELD (two words
// each) for clips of more than 65535 frames, or POINT:FRAMES when the last is before the first.
bool C3dParser::ReadFrameRange(Layout* layout, std::string* error) {
  // Frame numbers stay below 2^32 + 2^40, so first, last and their difference cannot overflow.
  long long first = layout->header_first;
  long long last = layout->header_last;
  double lo = 0, hi = 0, lo2 = 0, hi2 = 0;
  if (Number("TRIAL:ACTUAL_START_FIELD", 0, &lo, true) && Number("TRIAL:ACTUAL_START_FIELD", 1, &hi, true) &&
      Number("TRIAL:ACTUAL_END_FIELD", 0, &lo2, true) && Number("TRIAL:ACTUAL_END_FIELD", 1, &hi2, true)) {
    long long words[4] = {0, 0, 0, 0};
    const bool words_ok =
        ToInteger(lo, 0, 65535, &words[0]) && ToInteger(hi, 0, 65535, &words[1]) &&
        ToInteger(lo2, 0, 65535, &words[2]) && ToInteger(hi2, 0, 65535, &words[3]);
    const long long s = words[0] + 65536LL * words[1];
    const long long e = words[2] + 65536LL * words[3];
    if (words_ok && e >= s && s >= 1) {
      first = s;
      last = e;
    } else {
      Warn("ignoring inconsistent TRIAL:ACTUAL_START_FIELD/ACTUAL_END_FIELD");
    }
  }
  if (last < first) {
    double frames_parameter = 0;
    long long frames_count = 0;
    if (Number("POINT:FRAMES", 0, &frames_parameter, true) &&
        ToInteger(frames_parameter, 1, 1LL << 40, &frames_count)) {
      last = first + frames_count - 1;
    } else {
      return Fail("last frame " + std::to_string(last) + " is before first frame " + std::to_string(first), error);
    }
  }
  layout->first = first;
  layout->last = last;
  layout->frames = last - first + 1;
  return true;
}

// Analog samples stored after the points of each frame: all channels times the number of
// analog samples per 3D frame. When ANALOG:USED or ANALOG:RATE cannot give that number (not
// finite, negative, or not a whole multiple of POINT:RATE) the header's count is used.
bool C3dParser::ReadAnalogPerFrame(Layout* layout, std::string* error) {
  constexpr long long kMaxAnalog = 10000000;
  long long analog = layout->header_analog;
  double used = 0, analog_rate = 0;
  if (Number("ANALOG:USED", 0, &used, true) && Number("ANALOG:RATE", 0, &analog_rate)) {
    long long channels = 0;
    const double ratio = analog_rate / layout->rate;
    const double samples = std::round(ratio);
    if (!ToInteger(used, 0, 65535, &channels)) {
      Warn("ANALOG:USED " + Format(used) +
           " is not a channel count; using the header's analog count " + std::to_string(analog));
    } else if (channels > 0 &&
               !(samples >= 1 && samples <= 1e6 && std::fabs(ratio - samples) <= 1e-6)) {
      Warn("ANALOG:RATE " + Format(analog_rate) + " is not a whole multiple of POINT:RATE " +
           Format(layout->rate) + "; using the header's analog count " + std::to_string(analog));
    } else {
      // channels <= 65535 and, when there are channels, 1 <= samples <= 1e6: below 2^36. With
      // no channels the rate may be anything (NaN included) and is not converted.
      const long long from_parameters =
          channels == 0 ? 0 : channels * static_cast<long long>(samples);
      if (from_parameters != analog) {
        Warn("analog samples per frame: parameters give " + std::to_string(from_parameters) +
             ", header " + std::to_string(analog) + "; using the parameters");
        analog = from_parameters;
      }
    }
  }
  if (analog < 0 || analog > kMaxAnalog)
    return Fail("absurd analog sample count " + std::to_string(analog), error);
  layout->analog = analog;
  return true;
}

// The frames must fit in the file from the data start on; after this check frames * frame_bytes
// is at most the file size, so the offsets of ReadPoints cannot overflow.
bool C3dParser::CheckDataSize(Layout* layout, std::string* error) {
  // points <= 65535 and analog <= 1e7: a frame is below 2^26 bytes; data_start < 2^40 blocks.
  const unsigned long long word = layout->float_storage ? 4 : 2;
  const unsigned long long frame_bytes =
      (4ULL * static_cast<unsigned long long>(layout->points) +
       static_cast<unsigned long long>(layout->analog)) *
      word;
  const unsigned long long data_offset =
      (static_cast<unsigned long long>(layout->data_start) - 1) * kBlock;
  if (data_offset >= bytes_.size()) {
    return Fail("data start block " + std::to_string(layout->data_start) + " points outside the file (" +
                    std::to_string(bytes_.size()) + " bytes)",
                error);
  }
  const long long frames = layout->frames;
  const unsigned long long available = bytes_.size() - data_offset;
  if (static_cast<unsigned long long>(frames) > available / frame_bytes) {
    unsigned long long needed = 0;
    const bool exact =
        !__builtin_mul_overflow(static_cast<unsigned long long>(frames), frame_bytes, &needed) &&
        !__builtin_add_overflow(needed, data_offset, &needed);
    return Fail("truncated file: " + std::to_string(frames) + " frames of " +
                    std::to_string(frame_bytes) + " bytes from block " +
                    std::to_string(layout->data_start) + " need " +
                    (exact ? std::to_string(needed) : std::string("more than 2^64")) +
                    " bytes, the file has " + std::to_string(bytes_.size()),
                error);
  }
  // MarkerData counts frames in an int (more only from bytes beyond 16 GB in memory).
  if (frames > std::numeric_limits<int>::max()) {
    return Fail(std::to_string(frames) + " frames, more than this reader holds", error);
  }
  layout->word = word;
  layout->frame_bytes = frame_bytes;
  layout->data_offset = data_offset;
  return true;
}

bool C3dParser::ReadUnits(Layout* layout, std::string* error) {
  std::string units = "mm";
  std::vector<std::string> strings;
  if (Strings("POINT:UNITS", &strings) && !strings.empty() && !strings[0].empty()) {
    units = strings[0];
  } else {
    Warn("no POINT:UNITS; assuming mm");
  }
  layout->to_metres = UnitsToMetres(units, &layout->units);
  if (layout->to_metres == 0) return Fail("unknown POINT:UNITS '" + Printable(units) + "'", error);
  return true;
}

void C3dParser::ReadLabels(const Layout& layout, MarkerData* out, std::vector<int>* kept) {
  // POINT:LABELS, then LABELS2, LABELS3, ... when there are more than 255 points.
  std::vector<std::string> labels;
  Strings("POINT:LABELS", &labels);
  for (int k = 2; static_cast<long long>(labels.size()) < layout.points && k < 1000; ++k) {
    std::vector<std::string> more;
    if (!Strings("POINT:LABELS" + std::to_string(k), &more)) break;
    labels.insert(labels.end(), more.begin(), more.end());
  }
  labels.resize(static_cast<size_t>(layout.points));
  std::set<std::string> seen;
  for (long long i = 0; i < layout.points; ++i) {
    std::string label = labels[i];
    if (label.empty()) {
      label = "Point" + std::to_string(i + 1);
      Warn("point " + std::to_string(i + 1) + " has no label; calling it " + label);
    }
    if (!seen.insert(label).second) {
      Warn("duplicate label '" + Printable(label) + "' (point " + std::to_string(i + 1) + "); keeping the first");
      continue;
    }
    kept->push_back(static_cast<int>(i));
    out->names.push_back(label);
  }
}

bool C3dParser::ReadPoints(const Layout& layout,
                           const std::vector<int>& kept,
                           MarkerData* out,
                           std::string* error) {
  const double point_scale = std::fabs(layout.scale) * layout.to_metres;
  const size_t m = out->names.size();
  const unsigned long long word = layout.word;
  for (long long f = 0; f < layout.frames; ++f) {
    const size_t frame_offset = layout.data_offset + f * layout.frame_bytes;
    for (size_t k = 0; k < m; ++k) {
      const size_t offset = frame_offset + static_cast<size_t>(kept[k]) * 4 * word;
      double xyz[3] = {0, 0, 0};
      double residual = 0;
      bool ok = true;
      if (layout.float_storage) {
        for (int a = 0; a < 3; ++a) ok = ok && bytes_.Float(offset + 4 * a, &xyz[a]);
        ok = ok && bytes_.Float(offset + 12, &residual);
        for (double& c : xyz) c *= layout.to_metres;
      } else {
        int v[4] = {0, 0, 0, 0};
        for (int a = 0; a < 4; ++a) ok = ok && bytes_.I16(offset + 2 * a, &v[a]);
        for (int a = 0; a < 3; ++a) xyz[a] = v[a] * point_scale;
        residual = v[3];
      }
      if (!ok) return Fail("truncated data", error);  // unreachable after CheckDataSize
      const bool finite = std::isfinite(xyz[0]) && std::isfinite(xyz[1]) && std::isfinite(xyz[2]);
      const bool zero = xyz[0] == 0 && xyz[1] == 0 && xyz[2] == 0;
      const bool missing = !finite || zero || !(residual >= 0);
      const size_t index = f * m + k;
      if (!missing) {
        out->positions[index] = Eigen::Vector3d(xyz[0], xyz[1], xyz[2]);
        out->visible[index] = 1;
      }
    }
  }
  return true;
}

}  // namespace

bool ParseC3d(const std::string& bytes,
              const std::string& name,
              MarkerData* data,
              std::string* error,
              std::vector<std::string>* warnings,
              C3dInfo* info) {
  C3dParser parser(bytes, name, warnings);
  return parser.Parse(data, error, info);
}

bool ReadC3d(const std::string& path, MarkerData* data, std::string* error, std::vector<std::string>* warnings) {
  std::string bytes;
  if (!io::ReadFileBytes(path, &bytes, error)) return false;
  return ParseC3d(bytes, path, data, error, warnings);
}

}  // namespace wavefit::io
