#include "core/fit/load_observations.h"

#include <gtest/gtest.h>

#include <cmath>
#include <fstream>

#include "core/fit/model_files.h"
#include "core/io/marker_data.h"
#include "kinematics/marker_set.h"
#include "kinematics/urdf_loader.h"
#include "tests/test_paths.h"

namespace wavefit::core {
namespace {

using kinematics::Model;
using testing::SourcePath;

// 100 Hz, 5 frames, mm; C is hidden in frame 2 (empty fields) and frame 3 (the 0 0 0 sentinel).
const char kTrc[] =
    "PathFileType\t4\t(X/Y/Z)\tsmall.trc\n"
    "DataRate\tCameraRate\tNumFrames\tNumMarkers\tUnits\t"
    "OrigDataRate\tOrigDataStartFrame\tOrigNumFrames\n"
    "100\t100\t5\t3\tmm\t100\t1\t5\n"
    "Frame#\tTime\tA\t\t\tB\t\t\tC\t\t\n"
    "\t\tX1\tY1\tZ1\tX2\tY2\tZ2\tX3\tY3\tZ3\n"
    "\n"
    "1\t0.00\t10\t20\t30\t100\t0\t0\t0\t0\t500\n"
    "2\t0.01\t11\t20\t30\t100\t1\t0\t0\t1\t500\n"
    "3\t0.02\t12\t20\t30\t100\t2\t0\t\t\t\n"
    "4\t0.03\t13\t20\t30\t100\t3\t0\t0\t0\t0\n"
    "5\t0.04\t14\t20\t30\t100\t4\t0\t0\t4\t500\n";

std::string WriteFile(const std::string& name, const std::string& text) {
  const std::string path = ::testing::TempDir() + "/" + name;
  std::ofstream(path) << text;
  return path;
}

// One body with markers A, B and D (D is not in the TRC).
Model SmallModel() {
  Model model;
  std::string error;
  EXPECT_TRUE(kinematics::LoadUrdfString("<robot name='r'><link name='base'/></robot>",
                                         "r.urdf",
                                         kinematics::UrdfOptions(),
                                         &model,
                                         &error,
                                         nullptr))
      << error;
  std::vector<kinematics::MarkerSpec> markers(3);
  const char* names[] = {"A", "B", "D"};
  for (int j = 0; j < 3; ++j) {
    markers[j].name = names[j];
    markers[j].link = "base";
  }
  EXPECT_TRUE(kinematics::AddMarkers(markers, &model, &error)) << error;
  return model;
}

TEST(LoadObservations, ReadsATrcInMetresAndReportsUnmatchedAndMissingMarkers) {
  const std::string path = WriteFile("small.trc", kTrc);
  const Model model = SmallModel();
  Observations observations;
  ObservationLoadReport report;
  std::string error;
  ASSERT_TRUE(
      LoadObservations(path, ObservationLoadOptions(), model, &observations, &report, &error))
      << error;
  EXPECT_EQ(observations.num_frames(), 5);
  EXPECT_EQ(observations.rate, 100);
  EXPECT_EQ(observations.num_model_markers, 3);
  EXPECT_NEAR(observations.times[4], 0.04, 1e-12);
  EXPECT_EQ(report.unmatched_labels, std::vector<std::string>{"C"});
  EXPECT_EQ(report.missing_markers, std::vector<std::string>{"D"});
  // A and B in every frame, D never.
  ASSERT_EQ(observations.list.size(), 10u);
  const std::vector<int> frame_begin = {0, 2, 4, 6, 8, 10};
  EXPECT_EQ(observations.frame_begin, frame_begin);
  EXPECT_EQ(observations.list[4].frame, 2);
  EXPECT_EQ(observations.list[4].marker, 0);
  EXPECT_LT((observations.list[4].y_W - Eigen::Vector3d(0.012, 0.020, 0.030)).norm(), 1e-12);
  EXPECT_EQ(observations.list[5].marker, 1);
  EXPECT_LT((observations.list[5].y_W - Eigen::Vector3d(0.1, 0.002, 0)).norm(), 1e-12);
  // The report is optional.
  EXPECT_TRUE(
      LoadObservations(path, ObservationLoadOptions(), model, &observations, nullptr, &error))
      << error;
}

TEST(LoadObservations, RenamingMapMatchesAFileLabelToAModelMarker) {
  const std::string path = WriteFile("renamed.trc", kTrc);
  const Model model = SmallModel();
  ObservationLoadOptions options;
  options.file_to_model = {{"C", "D"}};
  Observations observations;
  ObservationLoadReport report;
  std::string error;
  ASSERT_TRUE(LoadObservations(path, options, model, &observations, &report, &error)) << error;
  EXPECT_TRUE(report.unmatched_labels.empty());
  EXPECT_TRUE(report.missing_markers.empty());
  // D (file label C) is visible in frames 0, 1 and 4.
  int d_observations = 0;
  for (const Observation& o : observations.list) {
    if (o.marker != 2) continue;
    ++d_observations;
    EXPECT_NE(o.frame, 2);
    EXPECT_NE(o.frame, 3);
    EXPECT_NEAR(o.y_W.z(), 0.5, 1e-12);
  }
  EXPECT_EQ(d_observations, 3);
  EXPECT_EQ(observations.list.size(), 13u);
}

TEST(LoadObservations, TimeWindowKeepsItsFramesOnTheFileClock) {
  const std::string path = WriteFile("window.trc", kTrc);
  const Model model = SmallModel();
  ObservationLoadOptions options;
  options.start = 0.01;
  options.end = 0.03;
  Observations observations;
  std::string error;
  ASSERT_TRUE(LoadObservations(path, options, model, &observations, nullptr, &error)) << error;
  ASSERT_EQ(observations.num_frames(), 3);
  EXPECT_NEAR(observations.start_time(), 0.01, 1e-12);
  EXPECT_NEAR(observations.duration(), 0.02, 1e-12);
  EXPECT_LT((observations.list[0].y_W - Eigen::Vector3d(0.011, 0.020, 0.030)).norm(), 1e-12);
}

TEST(LoadObservations, ErrorsNameTheFileOrTheField) {
  const std::string path = WriteFile("errors.trc", kTrc);
  const Model model = SmallModel();
  Observations observations;
  ObservationLoadReport report;
  std::string error;

  const std::string absent = ::testing::TempDir() + "/absent_capture.trc";
  EXPECT_FALSE(
      LoadObservations(absent, ObservationLoadOptions(), model, &observations, &report, &error));
  EXPECT_EQ(error.rfind(absent + ":", 0), 0u) << error;

  // Truncated: NumFrames says 5, the file ends after 3.
  const std::string text = kTrc;
  const std::string corrupt = WriteFile("corrupt.trc", text.substr(0, text.find("4\t0.03")));
  EXPECT_FALSE(
      LoadObservations(corrupt, ObservationLoadOptions(), model, &observations, &report, &error));
  EXPECT_EQ(error.rfind(corrupt + ":", 0), 0u) << error;

  ObservationLoadOptions late;
  late.start = 10;
  EXPECT_FALSE(LoadObservations(path, late, model, &observations, &report, &error));
  EXPECT_EQ(error.rfind(path + ": no frame in the time window", 0), 0u) << error;

  ObservationLoadOptions negative;
  negative.start = -1;
  EXPECT_FALSE(LoadObservations(path, negative, model, &observations, &report, &error));
  EXPECT_EQ(error, "start must be finite and >= 0 s, got -1");
  ObservationLoadOptions reversed;
  reversed.start = 0.03;
  reversed.end = 0.01;
  EXPECT_FALSE(reversed.IsValid(&error));
  EXPECT_EQ(error, "end 0.01 s is before start 0.03 s");
  ObservationLoadOptions nan_end;
  nan_end.end = NAN;
  EXPECT_FALSE(nan_end.IsValid(&error));
  EXPECT_NE(error.find("end must be finite"), std::string::npos) << error;

  // No label matches any model marker.
  kinematics::MarkerSpec z;
  z.name = "Z";
  z.link = "base";
  Model only_z;
  ASSERT_TRUE(kinematics::LoadUrdfString("<robot name='r'><link name='base'/></robot>",
                                         "r.urdf",
                                         kinematics::UrdfOptions(),
                                         &only_z,
                                         &error,
                                         nullptr));
  ASSERT_TRUE(kinematics::AddMarkers({z}, &only_z, &error)) << error;
  EXPECT_FALSE(
      LoadObservations(path, ObservationLoadOptions(), only_z, &observations, &report, &error));
  EXPECT_EQ(error.rfind(path + ":", 0), 0u) << error;

  // A window of one frame: too short for a fit; the report is there all the same.
  ObservationLoadOptions one_frame;
  one_frame.start = 0.02;
  one_frame.end = 0.02;
  EXPECT_FALSE(LoadObservations(path, one_frame, model, &observations, &report, &error));
  EXPECT_NE(error.find("at least 2"), std::string::npos) << error;
  EXPECT_EQ(report.missing_markers, std::vector<std::string>{"D"});
}

// The bundled CMU clip with the performer's CMU marker set: every marker set marker found
// through the "Male:" subject prefix, the clip's 120 Hz and 6.75 s, and the positions the reader
// gives, in metres.
TEST(LoadObservations, ReadsTheBundledC3d) {
  const std::string path = SourcePath("data/cmu_85_02.c3d");
  ModelFiles files;
  files.urdf = SourcePath("configs/models/performer.urdf");
  files.markerset = SourcePath("configs/markersets/performer_cmu41.csv");
  Model model;
  std::string error;
  ASSERT_TRUE(LoadModel(files, &model, nullptr, &error)) << error;
  ObservationLoadOptions options;
  options.start = 1.0;
  options.end = 2.0;
  Observations observations;
  ObservationLoadReport report;
  ASSERT_TRUE(LoadObservations(path, options, model, &observations, &report, &error)) << error;
  EXPECT_TRUE(report.missing_markers.empty());
  EXPECT_EQ(observations.rate, 120);
  ASSERT_EQ(observations.num_frames(), 121);
  EXPECT_NEAR(observations.start_time(), 1.0, 1e-9);
  EXPECT_NEAR(observations.duration(), 1.0, 1e-9);
  EXPECT_EQ(observations.num_model_markers, model.num_markers());
  EXPECT_GT(observations.list.size(), 0.9 * 121 * model.num_markers());

  io::MarkerData data;
  ASSERT_TRUE(io::ReadMarkers(path, &data, &error)) << error;
  EXPECT_EQ(data.num_frames(), 810);
  for (const Observation& o : {observations.list.front(), observations.list.back()}) {
    const int column = data.MarkerIndex("Male:" + model.markers()[o.marker].name);
    ASSERT_GE(column, 0) << model.markers()[o.marker].name;
    EXPECT_EQ(data.position(120 + o.frame, column), o.y_W);
  }
  Observations whole;
  ASSERT_TRUE(LoadObservations(path, ObservationLoadOptions(), model, &whole, nullptr, &error))
      << error;
  EXPECT_EQ(whole.num_frames(), 810);
}

}  // namespace
}  // namespace wavefit::core
