#include "core/io/c3d_reader.h"

#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <cstdint>
#include <cstdio>
#include <cstring>
#include <functional>
#include <limits>
#include <map>
#include <optional>
#include <random>

#include "core/io/read_file.h"
#include "core/io/marker_data.h"
#include "core/io/trc.h"
#include "tests/test_paths.h"

namespace wavefit::io {
namespace {

// ---- A small in-memory C3D writer (Intel processor type) for features the shared files lack:
// LABELS2, more than 65535 frames, duplicate labels, metres, analog samples, corrupt counts.

struct C3dSpec {
  std::vector<std::string> labels;  // one per point; more than 255 go to LABELS2...
  long long frames = 3;
  bool float_storage = true;
  float scale = 0.1f;               // magnitude; sign set from float_storage
  float rate = 100;
  int analog_used = 0;
  int analog_ratio = 1;             // analog samples per channel per 3D frame
  std::string units = "mm";
  int first_frame = 1;
  bool actual_fields = false;       // write TRIAL:ACTUAL_START_FIELD/END_FIELD
  std::optional<float> analog_rate;  // ANALOG:RATE as written; default rate * analog_ratio
  // "GROUP:NAME" -> values written as a float parameter in place of the usual int16 one
  // (POINT:USED, POINT:DATA_START, ANALOG:USED, TRIAL:ACTUAL_*_FIELD), or added (POINT:FRAMES).
  std::map<std::string, std::vector<float>> float_parameters;
  int header_last_frame = -1;  // header word 5 when >= 0; else from first_frame and frames
  // (frame, point) -> x, y, z, residual in file units.
  std::function<void(long long, int, float*)> value = [](long long f, int p, float* v) {
    v[0] = 100.0f * p + f;
    v[1] = 2.0f * f + 1;
    v[2] = 3.0f + p;
    v[3] = 0;
  };
};

inline void Put16(std::string* s, int v) {
  const uint16_t u = static_cast<uint16_t>(v);
  s->push_back(static_cast<char>(u & 0xff));
  s->push_back(static_cast<char>(u >> 8));
}
inline void PutF(std::string* s, float f) {
  char b[4];
  std::memcpy(b, &f, 4);
  s->append(b, 4);
}

class ParameterWriter {
 public:
  void Group(int id, const std::string& name) {
    out_.push_back(static_cast<char>(name.size()));
    out_.push_back(static_cast<char>(-id));
    out_ += name;
    last_offset_ = out_.size();
    Put16(&out_, 3);
    out_.push_back(0);  // description length
  }
  void Param(int group, const std::string& name, int type, const std::vector<int>& dims, const std::string& data) {
    out_.push_back(static_cast<char>(name.size()));
    out_.push_back(static_cast<char>(group));
    out_ += name;
    last_offset_ = out_.size();
    Put16(&out_, static_cast<int>(2 + 1 + 1 + dims.size() + data.size() + 1));
    out_.push_back(static_cast<char>(type));
    out_.push_back(static_cast<char>(dims.size()));
    for (int d : dims) out_.push_back(static_cast<char>(d));
    out_ += data;
    out_.push_back(0);
  }
  void Int(int group, const std::string& name, const std::vector<int>& values) {
    std::string d;
    for (int v : values) Put16(&d, v);
    Param(group, name, 2, values.size() == 1 ? std::vector<int>{} : std::vector<int>{static_cast<int>(values.size())}, d);
  }
  void Float(int group, const std::string& name, float value) { Floats(group, name, {value}); }
  void Floats(int group, const std::string& name, const std::vector<float>& values) {
    std::string d;
    for (float v : values) PutF(&d, v);
    Param(
        group,
        name,
        4,
        values.size() == 1 ? std::vector<int>{} : std::vector<int>{static_cast<int>(values.size())},
        d);
  }
  void Strings(int group, const std::string& name, const std::vector<std::string>& values, int length) {
    std::string d;
    for (const std::string& v : values) d += (v + std::string(length, ' ')).substr(0, length);
    Param(group, name, -1, {length, static_cast<int>(values.size())}, d);
  }
  // Ends the section: the last record's offset becomes 0.
  std::string Finish() {
    std::string s = out_;
    s[last_offset_] = 0;
    s[last_offset_ + 1] = 0;
    return s;
  }

 private:
  std::string out_;
  size_t last_offset_ = 0;
};

inline std::string BuildC3d(const C3dSpec& spec) {
  const int points = static_cast<int>(spec.labels.size());
  const float scale = spec.float_storage ? -spec.scale : spec.scale;
  ParameterWriter p;
  auto count = [&](int group, const std::string& key, const std::vector<int>& values) {
    auto it = spec.float_parameters.find(key);
    const std::string name = key.substr(key.find(':') + 1);
    if (it != spec.float_parameters.end()) {
      p.Floats(group, name, it->second);
    } else {
      p.Int(group, name, values);
    }
  };
  p.Group(1, "POINT");
  count(1, "POINT:USED", {points});
  p.Float(1, "SCALE", scale);
  p.Float(1, "RATE", spec.rate);
  p.Strings(1, "UNITS", {spec.units}, static_cast<int>(spec.units.size()));
  for (int k = 0; k * 255 < points; ++k) {
    std::vector<std::string> chunk(spec.labels.begin() + k * 255,
                                   spec.labels.begin() + std::min(points, (k + 1) * 255));
    p.Strings(1, k == 0 ? "LABELS" : "LABELS" + std::to_string(k + 1), chunk, 8);
  }
  p.Group(2, "ANALOG");
  count(2, "ANALOG:USED", {spec.analog_used});
  p.Float(2, "RATE", spec.analog_rate ? *spec.analog_rate : spec.rate * spec.analog_ratio);
  if (spec.float_parameters.count("POINT:FRAMES"))
    p.Floats(1, "FRAMES", spec.float_parameters.at("POINT:FRAMES"));
  const long long last = spec.first_frame + spec.frames - 1;
  if (spec.actual_fields) {
    p.Group(3, "TRIAL");
    count(3,
          "TRIAL:ACTUAL_START_FIELD",
          {static_cast<int>(spec.first_frame & 0xffff), static_cast<int>(spec.first_frame >> 16)});
    count(3,
          "TRIAL:ACTUAL_END_FIELD",
          {static_cast<int>(last & 0xffff), static_cast<int>(last >> 16)});
  }
  // DATA_START goes last so its value can follow from the section's size.
  std::string section = p.Finish();
  const int parameter_blocks = static_cast<int>((4 + section.size() + 64 + 511) / 512);
  const int data_start = 2 + parameter_blocks;
  count(1, "POINT:DATA_START", {data_start});
  section = p.Finish();

  std::string header(512, '\0');
  header[0] = 2;
  header[1] = 0x50;
  std::string h;
  Put16(&h, points);
  Put16(&h, spec.analog_used * spec.analog_ratio);
  Put16(&h, spec.first_frame);
  Put16(&h,
        spec.header_last_frame >= 0 ? spec.header_last_frame
                                    : static_cast<int>(std::min<long long>(last, 65535)));
  Put16(&h, 10);
  PutF(&h, scale);
  Put16(&h, data_start);
  Put16(&h, spec.analog_ratio);
  PutF(&h, spec.rate);
  header.replace(2, h.size(), h);

  std::string params;
  params.push_back(1);
  params.push_back(0x50);
  params.push_back(static_cast<char>(parameter_blocks));
  params.push_back(84);
  params += section;
  params.resize(static_cast<size_t>(parameter_blocks) * 512, '\0');

  std::string data;
  const int analog = spec.analog_used * spec.analog_ratio;
  for (long long f = 0; f < spec.frames; ++f) {
    for (int i = 0; i < points; ++i) {
      float v[4];
      spec.value(f, i, v);
      for (int a = 0; a < 4; ++a) {
        if (spec.float_storage) {
          PutF(&data, a < 3 ? v[a] : v[a] * spec.scale);
        } else {
          Put16(&data, a < 3 ? static_cast<int>(v[a] / spec.scale) : static_cast<int>(v[a]));
        }
      }
    }
    for (int a = 0; a < analog; ++a) {
      if (spec.float_storage) PutF(&data, 12345.0f); else Put16(&data, 12345);
    }
  }
  return header + params + data;
}


// ---- Helpers for the shared files.

using ::wavefit::testing::SharedDataPath;

std::string Bytes(const std::string& path) {
  std::string bytes, error;
  EXPECT_TRUE(io::ReadFileBytes(path, &bytes, &error)) << error;
  return bytes;
}

MarkerData MustReadC3d(const std::string& path, C3dInfo* info = nullptr, std::vector<std::string>* warnings = nullptr) {
  MarkerData data;
  std::string error;
  EXPECT_TRUE(ParseC3d(Bytes(path), path, &data, &error, warnings, info)) << error;
  return data;
}

MarkerData MustReadTrc(const std::string& path) {
  MarkerData data;
  std::string error;
  EXPECT_TRUE(ReadTrc(path, &data, &error)) << error;
  return data;
}

// Compares TRC rows to C3D frames `frame_of_row(row)`, markers by name: identical visibility,
// and the largest coordinate difference (m) over visible samples.
double CompareToTrc(const MarkerData& c3d, const MarkerData& trc, const std::function<int(int)>& frame_of_row,
                    int* compared) {
  double worst = 0;
  *compared = 0;
  for (int k = 0; k < trc.num_markers(); ++k) {
    const int c = c3d.MarkerIndex(trc.names[k]);
    EXPECT_GE(c, 0) << trc.names[k];
    if (c < 0) continue;
    for (int row = 0; row < trc.num_frames(); ++row) {
      const int f = frame_of_row(row);
      EXPECT_EQ(trc.is_visible(row, k), c3d.is_visible(f, c)) << trc.names[k] << " row " << row << " frame " << f;
      if (trc.is_visible(row, k) && c3d.is_visible(f, c)) {
        worst = std::max(worst, (trc.position(row, k) - c3d.position(f, c)).cwiseAbs().maxCoeff());
        ++*compared;
      }
    }
  }
  return worst;
}

// ---- Shared-file agreements.

TEST(ReadC3d, SixSample01EncodingsDecodeIdentically) {
  const char* kNames[] = {"pi", "pr", "si", "sr", "vi", "vr"};
  const int kProcessor[] = {84, 84, 86, 86, 85, 85};
  std::vector<MarkerData> all;
  for (int i = 0; i < 6; ++i) {
    const std::string path = SharedDataPath(std::string("c3d/c3d_org_sample01/Eb015") + kNames[i] + ".c3d");
    WAVEFIT_REQUIRE_SHARED_DATA(path);
    C3dInfo info;
    all.push_back(MustReadC3d(path, &info));
    EXPECT_EQ(info.processor, kProcessor[i]) << path;
    EXPECT_EQ(info.float_storage, kNames[i][1] == 'r') << path;
  }
  const MarkerData& ref = all[0];
  ASSERT_EQ(ref.num_markers(), 26);
  ASSERT_EQ(ref.num_frames(), 450);
  EXPECT_DOUBLE_EQ(ref.rate, 50);
  EXPECT_EQ(ref.source_units, "mm");
  EXPECT_EQ(ref.names[0], "RFT1");
  // c3d.org's own numbers (SOURCES.md): frame index 100, point 0 = (250.67, 227.25, 35.33) mm.
  EXPECT_NEAR(ref.position(100, 0).x(), 0.25067, 0.005e-3);  // quoted to 0.01 mm
  EXPECT_NEAR(ref.position(100, 0).y(), 0.22725, 0.005e-3);
  EXPECT_NEAR(ref.position(100, 0).z(), 0.03533, 0.005e-3);
  int missing = 0;
  std::vector<bool> marker_has_gap(26, false);
  for (int f = 0; f < 450; ++f) {
    for (int k = 0; k < 26; ++k) {
      if (!ref.is_visible(f, k)) {
        ++missing;
        marker_has_gap[k] = true;
      }
    }
  }
  EXPECT_EQ(missing, 226);
  EXPECT_EQ(std::count(marker_has_gap.begin(), marker_has_gap.end(), true), 10);
  // Same storage type: bit-identical after decoding (byte order and VAX floats undone exactly).
  // Integer vs float storage: the float files hold float32 values, so they differ from
  // int16 * scale by float32 rounding, at most half an ulp of the coordinate (~1e-4 mm).
  double worst_same = 0, worst_cross = 0, worst_cross_ulps = 0;
  for (int i = 1; i < 6; ++i) {
    ASSERT_EQ(all[i].names, ref.names) << kNames[i];
    ASSERT_EQ(all[i].visible, ref.visible) << kNames[i];
    const MarkerData& same = all[kNames[i][1] == 'r' ? 1 : 0];
    for (size_t j = 0; j < ref.positions.size(); ++j) {
      worst_same = std::max(worst_same, (all[i].positions[j] - same.positions[j]).cwiseAbs().maxCoeff());
      for (int a = 0; a < 3; ++a) {
        const double d = std::fabs(all[i].positions[j][a] - ref.positions[j][a]);
        worst_cross = std::max(worst_cross, d);
        const double mm = std::fabs(ref.positions[j][a] * 1e3);
        if (mm > 0) worst_cross_ulps = std::max(worst_cross_ulps, d * 1e3 / std::ldexp(1.0, std::ilogb(mm) - 23));
      }
    }
  }
  EXPECT_EQ(worst_same, 0);
  EXPECT_LE(worst_cross, 1.5e-7);     // 1.5e-4 mm
  EXPECT_LE(worst_cross_ulps, 0.51);  // float32 rounding of the mm value
  std::printf("[ metric ] Sample01 six encodings: same storage max difference %.3g mm; int vs float %.3g mm"
              " (%.2f float32 ulp)\n", worst_same * 1e3, worst_cross * 1e3, worst_cross_ulps);
}

TEST(ReadC3d, Walking2And5MatchOpenSimConversions) {
  for (const std::string trial : {"walking2", "walking5"}) {
    const std::string c3d_path = SharedDataPath("opensim/core_c3d/" + trial + ".c3d");
    const std::string trc_path = SharedDataPath("opensim/core_c3d/std_" + trial + "_markers.trc");
    WAVEFIT_REQUIRE_SHARED_DATA(c3d_path);
    WAVEFIT_REQUIRE_SHARED_DATA(trc_path);
    const MarkerData c3d = MustReadC3d(c3d_path);
    const MarkerData trc = MustReadTrc(trc_path);
    EXPECT_DOUBLE_EQ(c3d.rate, 250);
    EXPECT_EQ(c3d.num_frames(), trial == "walking2" ? 1249 : 1103);
    EXPECT_EQ(c3d.num_markers(), trial == "walking2" ? 44 : 40);
    ASSERT_EQ(trc.names, c3d.names);
    // OpenSim wrote every 10th frame plus the final one.
    ASSERT_EQ(trc.num_frames(), (c3d.num_frames() - 1) / 10 + 1 + ((c3d.num_frames() - 1) % 10 != 0));
    const int last_row = trc.num_frames() - 1;
    int compared = 0;
    const double worst = CompareToTrc(
        c3d, trc, [&](int row) { return row == last_row ? c3d.num_frames() - 1 : 10 * row; }, &compared);
    EXPECT_GT(compared, 1000);
    EXPECT_LE(worst, 0.05e-3 + 1e-9);  // 5 significant digits
    std::printf("[ metric ] %s.c3d vs std_%s_markers.trc: %d samples, max difference %.4f mm\n", trial.c_str(),
                trial.c_str(), compared, worst * 1e3);
  }
}

TEST(ReadC3d, Walking5MatchesMokkaExportWithBlankFields) {
  const std::string c3d_path = SharedDataPath("opensim/core_c3d/walking5.c3d");
  const std::string trc_path = SharedDataPath("opensim/core_c3d/dataWithBlanksForMissingMarkers.trc");
  WAVEFIT_REQUIRE_SHARED_DATA(c3d_path);
  WAVEFIT_REQUIRE_SHARED_DATA(trc_path);
  const MarkerData c3d = MustReadC3d(c3d_path);
  const MarkerData trc = MustReadTrc(trc_path);
  ASSERT_EQ(trc.num_frames(), 464);
  int compared = 0;
  const double worst = CompareToTrc(c3d, trc, [](int row) { return row; }, &compared);
  EXPECT_GT(compared, 3000);
  EXPECT_LE(worst, 1e-8);  // 1e-5 mm: the TRC has 5 decimals
  std::printf("[ metric ] walking5.c3d vs dataWithBlanksForMissingMarkers.trc: %d samples, max difference %.2g mm\n",
              compared, worst * 1e3);
}

TEST(ReadC3d, CmuFileHasPrefixedLabelsAndNoGaps) {
  const std::string path = SharedDataPath("c3d/cmu/85_02.c3d");
  WAVEFIT_REQUIRE_SHARED_DATA(path);
  const MarkerData data = MustReadC3d(path);
  ASSERT_EQ(data.num_markers(), 41);
  EXPECT_EQ(data.num_frames(), 810);
  EXPECT_DOUBLE_EQ(data.rate, 120);
  for (const std::string& name : data.names) EXPECT_EQ(name.rfind("Male:", 0), 0u) << name;
  EXPECT_EQ(data.names[0], "Male:LFWT");
  EXPECT_EQ(std::count(data.visible.begin(), data.visible.end(), 0), 0);
  EXPECT_DOUBLE_EQ(data.time(120), 1.0);
}

TEST(ReadC3d, QualisysZeroCoordinatesWithPositiveResidualAreGaps) {
  const std::string path = SharedDataPath("c3d/qualisys_rolling/03_rolling.c3d");
  WAVEFIT_REQUIRE_SHARED_DATA(path);
  C3dInfo info;
  const MarkerData data = MustReadC3d(path, &info);
  EXPECT_EQ(info.first_frame, 1368);
  EXPECT_EQ(data.num_markers(), 68);
  EXPECT_EQ(data.num_frames(), 2305);
  EXPECT_DOUBLE_EQ(data.rate, 175);
  EXPECT_DOUBLE_EQ(data.start_time, 0);
  EXPECT_NEAR(data.file_first_time, 1367 / 175.0, 1e-12);
  int interior = 0, markers_with_interior = 0;
  for (int k = 0; k < data.num_markers(); ++k) {
    const MarkerGapStats stats = ComputeGapStats(data, k);
    interior += stats.interior_gaps;
    markers_with_interior += stats.interior_gaps > 0;
  }
  EXPECT_EQ(interior, 188);
  EXPECT_EQ(markers_with_interior, 65);
  // No visible sample sits at the origin (those are Qualisys' gaps).
  int visible_at_origin = 0;
  for (size_t i = 0; i < data.positions.size(); ++i) visible_at_origin += data.visible[i] && data.positions[i].norm() == 0;
  EXPECT_EQ(visible_at_origin, 0);
}

// ---- Features checked on generated files.

TEST(ReadC3d, IntegerAndFloatStorageWithAnalogSamplesSkipped) {
  for (bool float_storage : {true, false}) {
    C3dSpec spec;
    spec.labels = {"A", " B  ", "C"};
    spec.frames = 7;
    spec.float_storage = float_storage;
    spec.analog_used = 3;
    spec.analog_ratio = 4;
    MarkerData data;
    std::string error;
    C3dInfo info;
    ASSERT_TRUE(ParseC3d(BuildC3d(spec), "gen.c3d", &data, &error, nullptr, &info)) << error;
    EXPECT_EQ(info.analog_per_frame, 12);
    ASSERT_EQ(data.names, (std::vector<std::string>{"A", "B", "C"}));
    ASSERT_EQ(data.num_frames(), 7);
    for (int f = 0; f < 7; ++f) {
      for (int p = 0; p < 3; ++p) {
        EXPECT_NEAR(data.position(f, p).x(), (100.0 * p + f) * 1e-3, 1e-7);
        EXPECT_NEAR(data.position(f, p).y(), (2.0 * f + 1) * 1e-3, 1e-7);
        EXPECT_NEAR(data.position(f, p).z(), (3.0 + p) * 1e-3, 1e-7);
      }
    }
  }
}

TEST(ReadC3d, MissingByNegativeResidualZeroCoordinatesOrNan) {
  C3dSpec spec;
  spec.labels = {"neg", "zero", "nan", "ok"};
  spec.value = [](long long f, int p, float* v) {
    v[0] = 10.0f + f;
    v[1] = 20;
    v[2] = 30;
    v[3] = 1;
    if (f == 1 && p == 0) v[3] = -1;
    if (f == 1 && p == 1) {
      v[0] = v[1] = v[2] = 0;
      v[3] = 65535;
    }
    if (f == 1 && p == 2) v[1] = std::nanf("");
  };
  MarkerData data;
  std::string error;
  ASSERT_TRUE(ParseC3d(BuildC3d(spec), "gen.c3d", &data, &error)) << error;
  for (int p = 0; p < 4; ++p) {
    EXPECT_TRUE(data.is_visible(0, p));
    EXPECT_EQ(data.is_visible(1, p), p == 3) << data.names[p];
  }
}

TEST(ReadC3d, LabelsBeyond255ComeFromLabels2) {
  C3dSpec spec;
  for (int i = 0; i < 300; ++i) spec.labels.push_back("M" + std::to_string(i));
  spec.frames = 2;
  MarkerData data;
  std::string error;
  ASSERT_TRUE(ParseC3d(BuildC3d(spec), "gen.c3d", &data, &error)) << error;
  ASSERT_EQ(data.num_markers(), 300);
  EXPECT_EQ(data.names[299], "M299");
  EXPECT_NEAR(data.position(1, 299).x(), (100.0 * 299 + 1) * 1e-3, 1e-6);
}

TEST(ReadC3d, MoreThan65535FramesFromTrialActualFields) {
  C3dSpec spec;
  spec.labels = {"A"};
  spec.frames = 70000;
  spec.first_frame = 5;
  spec.actual_fields = true;
  spec.value = [](long long f, int, float* v) {
    v[0] = static_cast<float>(f % 1000) + 1;
    v[1] = v[2] = 1;
    v[3] = 0;
  };
  MarkerData data;
  std::string error;
  C3dInfo info;
  ASSERT_TRUE(ParseC3d(BuildC3d(spec), "gen.c3d", &data, &error, nullptr, &info)) << error;
  EXPECT_EQ(info.first_frame, 5);
  EXPECT_EQ(info.last_frame, 70004);
  ASSERT_EQ(data.num_frames(), 70000);
  EXPECT_NEAR(data.position(69999, 0).x(), (69999 % 1000 + 1) * 1e-3, 1e-7);
}

TEST(ReadC3d, DuplicateLabelsKeepTheFirstAndWarn) {
  C3dSpec spec;
  spec.labels = {"A", "B", "A"};
  MarkerData data;
  std::string error;
  std::vector<std::string> warnings;
  ASSERT_TRUE(ParseC3d(BuildC3d(spec), "gen.c3d", &data, &error, &warnings)) << error;
  ASSERT_EQ(data.names, (std::vector<std::string>{"A", "B"}));
  EXPECT_NEAR(data.position(0, 0).x(), 0, 1e-9);  // point 0, not point 2 (x = 200 mm)
  ASSERT_EQ(warnings.size(), 1u);
  EXPECT_NE(warnings[0].find("duplicate label 'A'"), std::string::npos) << warnings[0];
}

TEST(ReadC3d, UnitsInMetresAndCentimetres) {
  for (const auto& [units, factor] : std::vector<std::pair<std::string, double>>{{"m", 1.0}, {"cm", 0.01}, {"mm", 1e-3}}) {
    C3dSpec spec;
    spec.labels = {"A"};
    spec.units = units;
    MarkerData data;
    std::string error;
    ASSERT_TRUE(ParseC3d(BuildC3d(spec), "gen.c3d", &data, &error)) << error;
    EXPECT_EQ(data.source_units, units);
    EXPECT_NEAR(data.position(2, 0).x(), 2 * factor, 1e-9);
  }
}

// ---- Errors: one line naming the file, never a crash.

void ExpectOneLineError(const std::string& bytes, const std::string& name, const std::string& needle) {
  MarkerData data;
  std::string error;
  EXPECT_FALSE(ParseC3d(bytes, name, &data, &error));
  EXPECT_EQ(error.rfind(name + ": ", 0), 0u) << error;
  EXPECT_EQ(error.find('\n'), std::string::npos) << error;
  EXPECT_NE(error.find(needle), std::string::npos) << error;
}

TEST(ReadC3d, RejectsBadInputWithOneLineNamingTheProblem) {
  C3dSpec spec;
  spec.labels = {"A", "B"};
  const std::string good = BuildC3d(spec);
  ExpectOneLineError("", "e.c3d", "truncated");
  ExpectOneLineError(good.substr(0, 300), "e.c3d", "truncated");
  ExpectOneLineError(good.substr(0, good.size() - 1), "e.c3d", "truncated");
  std::string bad = good;
  bad[1] = 0x51;
  ExpectOneLineError(bad, "e.c3d", "bad magic");
  bad = good;
  bad[0] = 100;  // parameter block far beyond the end
  ExpectOneLineError(bad, "e.c3d", "outside the file");
  bad = good;
  bad[512 + 3] = 90;
  ExpectOneLineError(bad, "e.c3d", "processor type");
  spec.rate = std::nanf("");
  ExpectOneLineError(BuildC3d(spec), "e.c3d", "rate");
  spec.rate = 100;
  spec.units = "furlong";
  ExpectOneLineError(BuildC3d(spec), "e.c3d", "UNITS");
  MarkerData data;
  std::string error;
  EXPECT_FALSE(ReadC3d("/nonexistent/x.c3d", &data, &error));
  EXPECT_EQ(error, "/nonexistent/x.c3d: cannot open file");
}

// ANALOG:RATE / POINT:RATE must be a whole number of analog samples per frame; when it is not (or
// is not even finite) the header's analog count describes the layout. A float32 parameter cannot
// hold 1e300: written as a float it becomes +inf, so 1e30 and FLT_MAX stand for "huge".
TEST(ReadC3d, AnalogRateWithoutWholeRatioUsesTheHeaderCount) {
  const float kInf = std::numeric_limits<float>::infinity();
  for (float analog_rate : {1e30f,
                            std::numeric_limits<float>::max(),
                            static_cast<float>(1e300),
                            kInf,
                            -kInf,
                            std::nanf(""),
                            -400.0f,
                            0.0f,
                            50.0f,
                            1e-3f,
                            401.0f}) {
    C3dSpec spec;
    spec.labels = {"A", "B"};
    spec.frames = 4;
    spec.analog_used = 2;
    spec.analog_ratio = 4;  // header: 8 analog samples per frame, as the data hold
    spec.analog_rate = analog_rate;
    MarkerData data;
    std::string error;
    std::vector<std::string> warnings;
    C3dInfo info;
    ASSERT_TRUE(ParseC3d(BuildC3d(spec), "gen.c3d", &data, &error, &warnings, &info))
        << analog_rate << ": " << error;
    EXPECT_EQ(info.analog_per_frame, 8) << analog_rate;
    ASSERT_EQ(data.num_frames(), 4);
    for (int f = 0; f < 4; ++f) {
      for (int p = 0; p < 2; ++p)
        EXPECT_NEAR(data.position(f, p).x(), (100.0 * p + f) * 1e-3, 1e-7) << analog_rate;
    }
    ASSERT_EQ(warnings.size(), 1u) << analog_rate;
    EXPECT_NE(warnings[0].find("ANALOG:RATE"), std::string::npos) << warnings[0];
    EXPECT_NE(warnings[0].find("header's analog count 8"), std::string::npos) << warnings[0];
  }
}

// With no analog channels the analog rate is irrelevant, whatever it holds.
TEST(ReadC3d, NoAnalogChannelsIgnoresTheAnalogRate) {
  for (float analog_rate : {std::nanf(""), 1e30f, -5.0f, 0.0f}) {
    C3dSpec spec;
    spec.labels = {"A"};
    spec.analog_used = 0;
    spec.analog_rate = analog_rate;
    MarkerData data;
    std::string error;
    std::vector<std::string> warnings;
    C3dInfo info;
    ASSERT_TRUE(ParseC3d(BuildC3d(spec), "gen.c3d", &data, &error, &warnings, &info))
        << analog_rate << ": " << error;
    EXPECT_EQ(info.analog_per_frame, 0);
    EXPECT_TRUE(warnings.empty()) << warnings[0];
    EXPECT_NEAR(data.position(2, 0).x(), 2e-3, 1e-9);
  }
}

TEST(ReadC3d, AnalogRateWithoutWholeRatioAndWrongHeaderCountIsAnError) {
  C3dSpec spec;
  spec.labels = {"A"};
  spec.analog_used = 2;
  spec.analog_ratio = 4;
  spec.analog_rate = std::nanf("");
  std::string bytes = BuildC3d(spec);
  bytes[4] = 100;  // header word 3: 100 analog samples per frame, more than the file holds
  ExpectOneLineError(bytes, "e.c3d", "truncated file");
}

// Counts a writer stored as floats: whole numbers in range are read; NaN, infinities, fractions
// and values beyond any integer type give an error or are ignored with a warning.
TEST(ReadC3d, CountsStoredAsFloatsAreCheckedBeforeUse) {
  const float kNan = std::nanf("");
  const float kInf = std::numeric_limits<float>::infinity();
  C3dSpec spec;
  spec.labels = {"A", "B"};
  spec.float_parameters["POINT:USED"] = {2.0f};
  MarkerData data;
  std::string error;
  ASSERT_TRUE(ParseC3d(BuildC3d(spec), "gen.c3d", &data, &error)) << error;
  EXPECT_EQ(data.num_markers(), 2);

  for (float bad : {kNan, kInf, 1e30f, 2.5f, -2.0f, 70000.0f}) {
    spec.float_parameters = {{"POINT:USED", {bad}}};
    ExpectOneLineError(BuildC3d(spec), "e.c3d", "POINT:USED");
    spec.float_parameters = {{"POINT:DATA_START", {bad}}};
    ExpectOneLineError(BuildC3d(spec), "e.c3d", "data start block");
  }

  // Broken ACTUAL_*_FIELD words are ignored: the header's frame range stays.
  for (float bad : {kNan, kInf, 1e30f, -1.0f, 0.5f}) {
    spec.float_parameters = {{"TRIAL:ACTUAL_START_FIELD", {bad, 0.0f}},
                             {"TRIAL:ACTUAL_END_FIELD", {3.0f, 0.0f}}};
    spec.actual_fields = true;
    std::vector<std::string> warnings;
    ASSERT_TRUE(ParseC3d(BuildC3d(spec), "gen.c3d", &data, &error, &warnings))
        << bad << ": " << error;
    EXPECT_EQ(data.num_frames(), 3);
    ASSERT_FALSE(warnings.empty());
    EXPECT_NE(warnings[0].find("ACTUAL_START_FIELD"), std::string::npos) << warnings[0];
    spec.actual_fields = false;
  }

  // ANALOG:USED that is no channel count: the header's analog count is used.
  for (float bad : {kNan, 1e30f, -3.0f, 1.5f}) {
    spec.float_parameters = {{"ANALOG:USED", {bad}}};
    spec.analog_used = 1;
    spec.analog_ratio = 2;
    C3dInfo info;
    std::vector<std::string> warnings;
    ASSERT_TRUE(ParseC3d(BuildC3d(spec), "gen.c3d", &data, &error, &warnings, &info))
        << bad << ": " << error;
    EXPECT_EQ(info.analog_per_frame, 2);
    EXPECT_NEAR(data.position(2, 1).x(), 102e-3, 1e-7);
    ASSERT_FALSE(warnings.empty());
    EXPECT_NE(warnings[0].find("ANALOG:USED"), std::string::npos) << warnings[0];
  }
  spec.analog_used = 0;

  // POINT:FRAMES is read when the header's last frame is before its first.
  spec.header_last_frame = 0;
  spec.float_parameters = {{"POINT:FRAMES", {3.0f}}};
  ASSERT_TRUE(ParseC3d(BuildC3d(spec), "gen.c3d", &data, &error)) << error;
  EXPECT_EQ(data.num_frames(), 3);
  for (float bad : {kNan, 1e30f, 0.0f, 2.5f}) {
    spec.float_parameters = {{"POINT:FRAMES", {bad}}};
    ExpectOneLineError(BuildC3d(spec), "e.c3d", "before first frame");
  }
}

TEST(ReadC3d, FrameRateOutsideMilliHertzToTenMegahertzIsAnError) {
  for (float rate : {1e-30f, 1e-4f, 0.0f, -100.0f, 2e7f, std::numeric_limits<float>::infinity()}) {
    C3dSpec spec;
    spec.labels = {"A"};
    spec.rate = rate;
    ExpectOneLineError(BuildC3d(spec), "e.c3d", "POINT:RATE");
  }
  C3dSpec spec;
  spec.labels = {"A"};
  spec.rate = 0.01f;
  MarkerData data;
  std::string error;
  ASSERT_TRUE(ParseC3d(BuildC3d(spec), "gen.c3d", &data, &error)) << error;
  EXPECT_NEAR(data.time(2), 200, 1e-3);
}

TEST(ReadC3d, TruncatedAndBitFlippedRealFilesNeverCrash) {
  std::vector<std::string> paths = {"c3d/c3d_org_sample01/Eb015pi.c3d", "c3d/c3d_org_sample01/Eb015vr.c3d",
                                    "c3d/c3d_org_sample01/Eb015si.c3d", "c3d/cmu/85_02.c3d"};
  std::mt19937 rng(4);
  int rejected = 0, accepted = 0;
  for (const std::string& relative : paths) {
    const std::string path = SharedDataPath(relative);
    WAVEFIT_REQUIRE_SHARED_DATA(path);
    const std::string bytes = Bytes(path);
    C3dInfo info;
    MustReadC3d(path, &info);
    // The data end before the file's padding to whole 512-byte blocks.
    const size_t word = info.float_storage ? 4 : 2;
    const size_t data_end = (info.data_start_block - 1) * 512 +
                            (info.last_frame - info.first_frame + 1) * (4 * info.num_points + info.analog_per_frame) * word;
    ASSERT_LE(data_end, bytes.size());
    for (size_t cut : {size_t{0}, size_t{1}, size_t{2}, size_t{511}, size_t{512}, size_t{515}, size_t{700},
                       size_t{1024}, size_t{2000}, size_t{5000}, bytes.size() / 2, data_end - 1}) {
      MarkerData data;
      std::string error;
      EXPECT_FALSE(ParseC3d(bytes.substr(0, cut), relative, &data, &error)) << "cut at " << cut;
      EXPECT_EQ(error.rfind(relative + ": ", 0), 0u) << error;
      EXPECT_EQ(error.find('\n'), std::string::npos) << error;
    }
    for (int trial = 0; trial < 300; ++trial) {
      std::string mutated = bytes;
      const int flips = 1 + static_cast<int>(rng() % 8);
      for (int i = 0; i < flips; ++i) {
        // Mostly in the header and parameter section, where the structure is.
        const size_t limit = (rng() % 4 == 0) ? mutated.size() : std::min<size_t>(mutated.size(), 4096);
        mutated[rng() % limit] = static_cast<char>(rng());
      }
      MarkerData data;
      std::string error;
      const bool ok = ParseC3d(mutated, relative, &data, &error);
      if (ok) {
        ++accepted;
        EXPECT_EQ(data.positions.size(), data.visible.size());
        EXPECT_EQ(data.positions.size(), static_cast<size_t>(data.num_frames()) * data.num_markers());
      } else {
        ++rejected;
        EXPECT_EQ(error.rfind(relative + ": ", 0), 0u) << error;
        EXPECT_EQ(error.find('\n'), std::string::npos) << error;
      }
    }
  }
  std::printf("[ metric ] mutated C3Ds: %d rejected, %d read\n", rejected, accepted);
}

}  // namespace
}  // namespace wavefit::io
