#include "core/io/trc.h"

#include <gtest/gtest.h>

#include <cmath>
#include <fstream>
#include <random>

#include "core/io/read_file.h"
#include "core/io/c3d_reader.h"
#include "core/io/marker_data.h"
#include "tests/test_paths.h"

namespace wavefit::io {
namespace {

using ::wavefit::testing::SharedDataPath;

const char kHeader[] =
    "PathFileType\t4\t(X/Y/Z)\tx.trc\n"
    "DataRate\tCameraRate\tNumFrames\tNumMarkers\tUnits\tOrigDataRate\tOrigDataStartFrame\tOrigNumFrames\n";

TEST(ReadTrc, EveryOpenSimTrcReads) {
  struct Expected {
    const char* path;
    int markers, frames;
    double rate;
    const char* units;
  };
  const Expected kFiles[] = {
      {"opensim/hamner_running/subject02_running.trc", 41, 600, 60, "mm"},
      {"opensim/core_ik_test/subject01_synthetic_marker_data.trc", 31, 73, 60, "m"},
      {"opensim/core_c3d/std_walking2_markers.trc", 44, 126, 250, "mm"},
      {"opensim/core_c3d/std_walking5_markers.trc", 40, 112, 250, "mm"},
      {"opensim/core_c3d/dataWithBlanksForMissingMarkers.trc", 40, 464, 250, "mm"},
  };
  for (const Expected& e : kFiles) {
    const std::string path = SharedDataPath(e.path);
    WAVEFIT_REQUIRE_SHARED_DATA(path);
    MarkerData data;
    std::string error;
    ASSERT_TRUE(ReadTrc(path, &data, &error)) << error;
    EXPECT_EQ(data.num_markers(), e.markers) << e.path;
    EXPECT_EQ(data.num_frames(), e.frames) << e.path;
    EXPECT_DOUBLE_EQ(data.rate, e.rate) << e.path;
    EXPECT_EQ(data.source_units, e.units) << e.path;
    EXPECT_EQ(data.source, path);
    MarkerData via_dispatch;
    ASSERT_TRUE(ReadMarkers(path, &via_dispatch, &error)) << error;
    EXPECT_EQ(via_dispatch.positions, data.positions);
  }
}

TEST(ReadTrc, HamnerTimesComeFromFrameIndexNotTheRoundedColumn) {
  const std::string path = SharedDataPath("opensim/hamner_running/subject02_running.trc");
  WAVEFIT_REQUIRE_SHARED_DATA(path);
  MarkerData data;
  std::string error;
  ASSERT_TRUE(ReadTrc(path, &data, &error)) << error;
  EXPECT_EQ(data.names[0], "R.ASIS");
  EXPECT_NEAR(data.position(0, 0).x(), 0.8090094, 1e-9);
  EXPECT_DOUBLE_EQ(data.time(599), 599 / 60.0);  // the column says 9.983
  // Only L.Bicep is missing: it is (0, 0, 0) in all 600 frames (not tracked).
  EXPECT_EQ(std::count(data.visible.begin(), data.visible.end(), 0), 600);
}

TEST(ReadTrc, SyntheticTrcIsInMetres) {
  const std::string path = SharedDataPath("opensim/core_ik_test/subject01_synthetic_marker_data.trc");
  WAVEFIT_REQUIRE_SHARED_DATA(path);
  MarkerData data;
  std::string error;
  ASSERT_TRUE(ReadTrc(path, &data, &error)) << error;
  EXPECT_EQ(data.names[0], "Sternum");
  EXPECT_NEAR(data.position(0, 0).y(), 1.3961, 1e-12);
  EXPECT_NEAR(data.file_first_time, 0.4, 1e-12);
  EXPECT_DOUBLE_EQ(data.start_time, 0);
}

TEST(ReadTrc, BothNameRowLayoutsBlankAndNanGapsTrailingTabsAndCrlf) {
  const std::string body_a =
      "Frame#\tTime\tA\t\t\tB\t\t\t\r\n"
      "\t\tX1\tY1\tZ1\tX2\tY2\tZ2\r\n"
      "\r\n"
      "1\t0\t1\t2\t3\t\t\t\t\r\n"
      "2\t0.01\t4\t5\t6\tNaN\tnan\tNaN\r\n"
      "3\t0.02\t7\t8\t9\t10\t11\t12\r\n";
  const std::string body_b =
      "Frame#\tTime\t\tA\t\tB\n"
      "\t\t\tX1\tY1\tZ1\tX2\tY2\tZ2\n"
      "1\t0\t1\t2\t3\t\t\t\n"
      "2\t0.01\t4\t5\t6\tNaN\tNaN\tNaN\n"
      "3\t0.02\t7\t8\t9\t10\t11\t12";
  for (const std::string& body : {body_a, body_b}) {
    const std::string text = std::string(kHeader) + "100\t100\t3\t2\tcm\t100\t1\t3\r\n" + body;
    MarkerData data;
    std::string error;
    ASSERT_TRUE(ParseTrc(text, "t.trc", &data, &error)) << error;
    ASSERT_EQ(data.names, (std::vector<std::string>{"A", "B"}));
    ASSERT_EQ(data.num_frames(), 3);
    EXPECT_EQ(data.source_units, "cm");
    EXPECT_NEAR(data.position(1, 0).y(), 0.05, 1e-12);
    EXPECT_FALSE(data.is_visible(0, 1));
    EXPECT_FALSE(data.is_visible(1, 1));
    EXPECT_TRUE(data.is_visible(2, 1));
    EXPECT_NEAR(data.position(2, 1).z(), 0.12, 1e-12);
  }
}

void ExpectError(const std::string& text, const std::string& needle) {
  MarkerData data;
  std::string error;
  EXPECT_FALSE(ParseTrc(text, "bad.trc", &data, &error)) << needle;
  EXPECT_EQ(error.rfind("bad.trc", 0), 0u) << error;
  EXPECT_EQ(error.find('\n'), std::string::npos) << error;
  EXPECT_NE(error.find(needle), std::string::npos) << error;
}

TEST(ReadTrc, RejectsBadFilesWithOneLineNamingFileLineAndProblem) {
  const std::string names = "Frame#\tTime\tA\t\t\n\t\tX1\tY1\tZ1\n\n";
  ExpectError("", "empty");
  ExpectError("hello\n", "PathFileType");
  ExpectError(std::string(kHeader) + "NaN\t100\t1\t1\tmm\n" + names + "1\t0\t1\t2\t3\n", "DataRate");
  ExpectError(std::string(kHeader) + "100\t100\t1\t1\tfurlong\n" + names + "1\t0\t1\t2\t3\n", "Units");
  ExpectError(std::string(kHeader) + "100\t100\t1\t2\tmm\n" + names + "1\t0\t1\t2\t3\n", "name row has 1");
  ExpectError(std::string(kHeader) + "100\t100\t1\t1\tmm\n" + names + "1\t0\t1\t2\n", "bad.trc:7: wrong column count");
  ExpectError(std::string(kHeader) + "100\t100\t1\t1\tmm\n" + names + "1\t0\t1\t2\t3\t4\n", "wrong column count");
  ExpectError(std::string(kHeader) + "100\t100\t2\t1\tmm\n" + names + "1\t0\t1\t2\t3\n", "truncated");
  ExpectError(std::string(kHeader) + "100\t100\t1\t1\tmm\n" + names + "1\t0\t1\tx\t3\n", "'x' is not a number");
  ExpectError(std::string(kHeader) + "100\t100\t1\t99999\tmm\n" + names + "1\t0\t1\t2\t3\n", "absurd NumMarkers");
  ExpectError(std::string(kHeader) + "100\t100\t99999999\t1\tmm\n" + names + "1\t0\t1\t2\t3\n", "truncated");
  MarkerData data;
  std::string error;
  EXPECT_FALSE(ReadTrc("/nonexistent/y.trc", &data, &error));
  EXPECT_EQ(error, "/nonexistent/y.trc: cannot open file");
}

TEST(ReadTrc, TruncatedAndMutatedRealFilesNeverCrash) {
  const std::string path = SharedDataPath("opensim/core_c3d/dataWithBlanksForMissingMarkers.trc");
  WAVEFIT_REQUIRE_SHARED_DATA(path);
  std::string text, error;
  ASSERT_TRUE(io::ReadFileBytes(path, &text, &error)) << error;
  std::mt19937 rng(7);
  for (size_t cut : {size_t{0}, size_t{10}, size_t{100}, size_t{300}, size_t{900}, text.size() / 2, text.size() - 30}) {
    MarkerData data;
    EXPECT_FALSE(ParseTrc(text.substr(0, cut), "cut.trc", &data, &error)) << cut;
    EXPECT_EQ(error.find('\n'), std::string::npos) << error;
  }
  for (int trial = 0; trial < 200; ++trial) {
    std::string mutated = text.substr(0, 20000);
    for (int i = 0; i < 4; ++i) mutated[rng() % mutated.size()] = "\t\n0.-eN x\r"[rng() % 10];
    MarkerData data;
    if (ParseTrc(mutated, "m.trc", &data, &error)) {
      EXPECT_EQ(data.positions.size(), static_cast<size_t>(data.num_frames()) * data.num_markers());
    } else {
      EXPECT_EQ(error.find('\n'), std::string::npos) << error;
    }
  }
}

MarkerData MakeData() {
  MarkerData data;
  data.source = "made";
  data.rate = 60;
  data.names = {"A", "B.x", "C"};
  data.Resize(5);
  std::mt19937 rng(3);
  std::uniform_real_distribution<double> u(-2, 2);
  for (size_t i = 0; i < data.positions.size(); ++i) {
    data.positions[i] = Eigen::Vector3d(u(rng), u(rng), u(rng));
    data.visible[i] = i % 4 != 1;
  }
  return data;
}

TEST(WriteTrc, RoundTripsWithinAMicrometreAndKeepsGaps) {
  const MarkerData data = MakeData();
  const std::string path = ::testing::TempDir() + "round.trc";
  std::string error;
  ASSERT_TRUE(WriteTrc(path, data, &error)) << error;
  MarkerData back;
  ASSERT_TRUE(ReadTrc(path, &back, &error)) << error;
  ASSERT_EQ(back.names, data.names);
  ASSERT_EQ(back.visible, data.visible);
  EXPECT_DOUBLE_EQ(back.rate, 60);
  EXPECT_EQ(back.source_units, "mm");
  for (size_t i = 0; i < data.positions.size(); ++i) {
    if (data.visible[i]) {
      EXPECT_LT((back.positions[i] - data.positions[i]).cwiseAbs().maxCoeff(), 1e-9);
    }
  }
}

TEST(WriteTrc, UsesOpenSimLayout) {
  const std::string text = FormatTrc(MakeData(), "out.trc");
  std::vector<std::string> lines;
  size_t begin = 0;
  for (size_t end; (end = text.find('\n', begin)) != std::string::npos; begin = end + 1) lines.push_back(text.substr(begin, end - begin));
  ASSERT_GE(lines.size(), 7u);
  EXPECT_EQ(lines[0], "PathFileType\t4\t(X/Y/Z)\tout.trc");
  EXPECT_EQ(lines[1], "DataRate\tCameraRate\tNumFrames\tNumMarkers\tUnits\tOrigDataRate\tOrigDataStartFrame\tOrigNumFrames");
  EXPECT_EQ(lines[2], "60.000000\t60.000000\t5\t3\tmm\t60.000000\t1\t5");
  EXPECT_EQ(lines[3], "Frame#\tTime\tA\t\t\tB.x\t\t\tC\t\t");
  EXPECT_EQ(lines[4], "\t\tX1\tY1\tZ1\tX2\tY2\tZ2\tX3\tY3\tZ3");
  EXPECT_EQ(lines[5], "");
  EXPECT_EQ(lines[6].rfind("1\t0\t", 0), 0u) << lines[6];
  EXPECT_NE(lines[7].find("\tNaN\tNaN\tNaN"), std::string::npos);  // element 4 = frame 1, marker 1
}

TEST(WriteTrc, RefusesEmptyDataAndUnwritablePaths) {
  std::string error;
  EXPECT_FALSE(WriteTrc(::testing::TempDir() + "empty.trc", MarkerData(), &error));
  EXPECT_NE(error.find("no marker data"), std::string::npos) << error;
  EXPECT_FALSE(WriteTrc("/nonexistent/dir/x.trc", MakeData(), &error));
  EXPECT_NE(error.find("/nonexistent/dir/x.trc"), std::string::npos) << error;
}

TEST(WriteTrc, C3dToTrcToReadBackIsIdenticalToAMicrometre) {
  double worst = 0;
  for (const char* relative : {"opensim/core_c3d/walking2.c3d", "c3d/qualisys_rolling/03_rolling.c3d",
                               "c3d/cmu/85_02.c3d", "c3d/c3d_org_sample01/Eb015vr.c3d"}) {
    const std::string path = SharedDataPath(relative);
    WAVEFIT_REQUIRE_SHARED_DATA(path);
    MarkerData c3d, back;
    std::string error;
    ASSERT_TRUE(ReadMarkers(path, &c3d, &error)) << error;
    const std::string out = ::testing::TempDir() + "converted.trc";
    ASSERT_TRUE(WriteTrc(out, c3d, &error)) << error;
    ASSERT_TRUE(ReadMarkers(out, &back, &error)) << error;
    ASSERT_EQ(back.names, c3d.names) << relative;
    ASSERT_EQ(back.visible, c3d.visible) << relative;
    EXPECT_DOUBLE_EQ(back.rate, c3d.rate);
    for (size_t i = 0; i < c3d.positions.size(); ++i) {
      worst = std::max(worst, (back.positions[i] - c3d.positions[i]).cwiseAbs().maxCoeff());
    }
  }
  EXPECT_LE(worst, 1e-6);
  std::printf("[ metric ] C3D -> TRC -> read back: max difference %.3g m\n", worst);
}

}  // namespace
}  // namespace wavefit::io

namespace wavefit::io {
namespace {

TEST(ReadTrc, AllZeroSamplesAreMissing) {
  using ::wavefit::testing::SharedDataPath;
  const std::string path = SharedDataPath("opensim/hamner_running/subject02_running.trc");
  WAVEFIT_REQUIRE_SHARED_DATA(path);
  MarkerData data;
  std::string error;
  ASSERT_TRUE(ReadTrc(path, &data, &error)) << error;
  const int bicep = data.MarkerIndex("L.Bicep");
  ASSERT_GE(bicep, 0);
  for (int f = 0; f < data.num_frames(); ++f) EXPECT_FALSE(data.is_visible(f, bicep)) << f;
  EXPECT_TRUE(data.is_visible(0, data.MarkerIndex("R.Bicep")));
}

}  // namespace
}  // namespace wavefit::io
