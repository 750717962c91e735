#include "core/io/marker_data.h"

#include <gtest/gtest.h>

#include <fstream>

#include "core/io/read_file.h"
#include "core/io/c3d_reader.h"
#include "tests/test_paths.h"

namespace wavefit::io {
namespace {

MarkerData Ramp(int frames, double rate) {
  MarkerData data;
  data.source = "ramp.trc";
  data.rate = rate;
  data.names = {"A", "B"};
  data.Resize(frames);
  for (int f = 0; f < frames; ++f) {
    for (int k = 0; k < 2; ++k) {
      data.positions[f * 2 + k] = Eigen::Vector3d(f, k, 0);
      data.visible[f * 2 + k] = 1;
    }
  }
  return data;
}

TEST(MarkerData, IndexingIsFrameMajorAndTimeComesFromTheRate) {
  MarkerData data = Ramp(10, 60);
  EXPECT_EQ(data.num_markers(), 2);
  EXPECT_EQ(data.num_frames(), 10);
  EXPECT_EQ(data.position(7, 1), Eigen::Vector3d(7, 1, 0));
  EXPECT_DOUBLE_EQ(data.time(6), 0.1);
  EXPECT_EQ(data.MarkerIndex("B"), 1);
  EXPECT_EQ(data.MarkerIndex("b"), -1);
}

TEST(SelectTimeWindow, KeepsFramesInsideTheClosedIntervalAndShiftsStartTime) {
  MarkerData data = Ramp(100, 10);  // 0 .. 9.9 s
  std::string error;
  ASSERT_TRUE(SelectTimeWindow(1.0, 2.0, &data, &error)) << error;
  ASSERT_EQ(data.num_frames(), 11);
  EXPECT_DOUBLE_EQ(data.start_time, 1.0);
  EXPECT_EQ(data.position(0, 0).x(), 10);
  EXPECT_DOUBLE_EQ(data.time(10), 2.0);
  // A second window is on the same clock (seconds from the file's first frame).
  ASSERT_TRUE(SelectTimeWindow(1.55, -1, &data, &error)) << error;
  EXPECT_EQ(data.num_frames(), 5);
  EXPECT_EQ(data.position(0, 0).x(), 16);
  EXPECT_NEAR(data.start_time, 1.6, 1e-12);
}

// Times far beyond any frame number (1e30 s at 10 Hz is 1e31 frames) are compared as frames
// clamped to the clip, never converted to an integer frame.
TEST(SelectTimeWindow, HugeTimesSelectNothingOrEverything) {
  MarkerData data = Ramp(10, 10);
  std::string error;
  EXPECT_FALSE(SelectTimeWindow(1e30, -1, &data, &error));
  EXPECT_NE(error.find("ramp.trc: no frame in the time window"), std::string::npos) << error;
  EXPECT_FALSE(SelectTimeWindow(1e300, 1e305, &data, &error));
  EXPECT_NE(error.find("no frame in the time window"), std::string::npos) << error;
  ASSERT_TRUE(SelectTimeWindow(0.25, 1e300, &data, &error)) << error;
  EXPECT_EQ(data.num_frames(), 7);
  EXPECT_EQ(data.position(0, 0).x(), 3);
}

TEST(SelectTimeWindow, RejectsEmptyOrInvalidWindowsNamingTheFile) {
  MarkerData data = Ramp(10, 10);
  std::string error;
  EXPECT_FALSE(SelectTimeWindow(5.0, -1, &data, &error));
  EXPECT_NE(error.find("ramp.trc: no frame in the time window"), std::string::npos) << error;
  EXPECT_FALSE(SelectTimeWindow(0.5, 0.2, &data, &error));
  EXPECT_NE(error.find("before its start"), std::string::npos) << error;
  EXPECT_FALSE(SelectTimeWindow(-1, -1, &data, &error));
  EXPECT_FALSE(SelectTimeWindow(std::nan(""), -1, &data, &error));
  EXPECT_FALSE(SelectTimeWindow(0.21, 0.29, &data, &error));  // between frames
  EXPECT_EQ(data.num_frames(), 10);  // untouched on failure
}

TEST(ComputeGapStats, CountsRunsAndInteriorGaps) {
  MarkerData data = Ramp(10, 10);
  for (int f : {0, 1, 4, 5, 6, 9}) data.visible[f * 2] = 0;
  const MarkerGapStats stats = ComputeGapStats(data, 0);
  EXPECT_EQ(stats.missing_frames, 6);
  EXPECT_EQ(stats.longest_gap, 3);
  EXPECT_EQ(stats.num_gaps, 3);
  EXPECT_EQ(stats.interior_gaps, 1);
  EXPECT_EQ(ComputeGapStats(data, 1).num_gaps, 0);
}

TEST(UnitsToMetres, KnowsMillimetresCentimetresMetres) {
  std::string canonical;
  EXPECT_DOUBLE_EQ(UnitsToMetres("MM ", &canonical), 1e-3);
  EXPECT_EQ(canonical, "mm");
  EXPECT_DOUBLE_EQ(UnitsToMetres("cm", &canonical), 1e-2);
  EXPECT_DOUBLE_EQ(UnitsToMetres("meters", &canonical), 1.0);
  EXPECT_EQ(canonical, "m");
  EXPECT_EQ(UnitsToMetres("inch"), 0);
}

TEST(ReadMarkers, DispatchesOnExtensionCaseInsensitivelyOrOnContent) {
  const std::string path = ::wavefit::testing::SharedDataPath("c3d/cmu/85_02.c3d");
  WAVEFIT_REQUIRE_SHARED_DATA(path);
  std::string bytes, error;
  ASSERT_TRUE(io::ReadFileBytes(path, &bytes, &error)) << error;
  for (const std::string name : {"upper.C3D", "no_extension"}) {
    const std::string copy = ::testing::TempDir() + name;
    std::ofstream(copy, std::ios::binary) << bytes;
    MarkerData data;
    ASSERT_TRUE(ReadMarkers(copy, &data, &error)) << error;
    EXPECT_EQ(data.num_markers(), 41);
  }
  const std::string trc = ::testing::TempDir() + "trc_without_extension";
  std::ofstream(trc, std::ios::binary) << "PathFileType\t4\t(X/Y/Z)\tx\nDataRate\tNumFrames\tNumMarkers\tUnits\n"
                                          "10\t1\t1\tm\nFrame#\tTime\tA\n\t\tX1\tY1\tZ1\n1\t0\t1\t2\t3\n";
  MarkerData data;
  ASSERT_TRUE(ReadMarkers(trc, &data, &error)) << error;
  EXPECT_EQ(data.names, std::vector<std::string>{"A"});
  const std::string junk = ::testing::TempDir() + "junk.txt";
  std::ofstream(junk, std::ios::binary) << "hello world";
  EXPECT_FALSE(ReadMarkers(junk, &data, &error));
  EXPECT_EQ(error, junk + ": not a marker file (expected a .c3d or .trc file)");
}

}  // namespace
}  // namespace wavefit::io
