#include "core/setup/link_guess.h"

#include <gtest/gtest.h>

#include <map>

#include "core/fit/model_files.h"
#include "core/io/marker_data.h"
#include "core/io/marker_matching.h"
#include "core/io/marker_set_table.h"
#include "core/synth/synth.h"
#include "kinematics/urdf_loader.h"
#include "tests/test_paths.h"

namespace wavefit::core {
namespace {

kinematics::Model Performer(const std::string& markerset = "") {
  kinematics::Model model;
  std::string error;
  EXPECT_TRUE(kinematics::LoadUrdf(testing::SourcePath("configs/models/performer.urdf"), kinematics::UrdfOptions(),
                                   &model, &error, nullptr))
      << error;
  if (!markerset.empty()) {
    EXPECT_TRUE(LoadMarkerSet(testing::SourcePath(markerset), &model, &error)) << error;
  }
  return model;
}

std::map<std::string, std::string> ShippedLinks(const std::string& markerset) {
  std::vector<io::MarkerSetRow> rows;
  std::string error;
  EXPECT_TRUE(io::ReadMarkerSetTable(testing::SourcePath(markerset), &rows, &error)) << error;
  std::map<std::string, std::string> links;
  for (const io::MarkerSetRow& row : rows) links[row.marker] = row.link;
  return links;
}

TEST(SegmentFromMarkerName, ReadsBothConventionsWithPrefixesAndSeparators) {
  const std::pair<const char*, const char*> cases[] = {
      {"LKNE", "l_thigh"},          {"Male:RASI", "pelvis"},        {"Subject:L.Knee", "l_thigh"},
      {"R_ANK", "r_shank"},         {"R.Thigh.Upper", "r_thigh"},   {"L.Shank.Rear", "l_shank"},
      {"V.Sacral", "pelvis"},       {"Top.Head", "head"},           {"Sternum", "thorax"},
      {"R.Acromium", "thorax"},     {"L.Wrist.Med", "l_forearm"},   {"RFIN", "r_hand"},
      {"LeftToe", "l_foot"},        {"R.Midfoot.Lat", "r_foot"},    {"C7", "thorax"},
      {"lfhd", "head"},             {"R.Elbow", "r_upper_arm"},     {"RBAK", "thorax"},
      {"LPSI", "pelvis"},           {"RTIB", "r_shank"},            {"L-Heel", "l_foot"},
  };
  for (const auto& [name, expected] : cases) {
    std::string segment;
    EXPECT_TRUE(SegmentFromMarkerName(name, &segment)) << name;
    EXPECT_EQ(segment, expected) << name;
  }
  std::string segment;
  EXPECT_FALSE(SegmentFromMarkerName("M12", &segment));
  EXPECT_FALSE(SegmentFromMarkerName("", &segment));
  EXPECT_FALSE(SegmentFromMarkerName("Subject:", &segment));
}

TEST(SegmentBodies, FindsThePerformerSegmentsByShape) {
  const kinematics::Model model = Performer();
  const std::map<std::string, int> bodies = SegmentBodies(model);
  const std::map<std::string, std::string> expected = {
      {"pelvis", "pelvis"},       {"thorax", "thorax"},       {"head", "head"},
      {"l_thigh", "l_femur"},     {"l_shank", "l_tibia"},     {"l_foot", "l_foot"},
      {"r_upper_arm", "r_humerus"}, {"r_forearm", "r_forearm"}, {"r_hand", "r_hand"}};
  for (const auto& [segment, link] : expected) {
    ASSERT_TRUE(bodies.count(segment)) << segment;
    EXPECT_EQ(model.body(bodies.at(segment)).name, link) << segment;
  }
  EXPECT_EQ(bodies.size(), 15u);
}

// The shipped sets' links from the real captures' labels alone.
TEST(GuessLinks, NamesTheShippedLinkOfEveryCmuAndHamnerMarker) {
  const kinematics::Model model = Performer();
  const std::pair<const char*, const char*> captures[] = {
      {"c3d/cmu/85_02.c3d", "configs/markersets/performer_cmu41.csv"},
      {"opensim/hamner_running/subject02_running.trc", "configs/markersets/performer_hamner.csv"}};
  for (const auto& [capture, markerset] : captures) {
    const std::string path = testing::SharedDataPath(capture);
    WAVEFIT_REQUIRE_SHARED_DATA(path);
    io::MarkerData data;
    std::string error;
    ASSERT_TRUE(io::ReadMarkers(path, &data, &error)) << error;
    const std::map<std::string, std::string> shipped = ShippedLinks(markerset);
    int compared = 0;
    for (const LinkGuess& guess : GuessLinks(model, data)) {
      const auto it = shipped.find(io::StripSubjectPrefix(guess.marker));
      if (it == shipped.end()) continue;
      EXPECT_EQ(guess.link, it->second) << capture << ": " << guess.marker << " (" << guess.rule << ")";
      EXPECT_EQ(guess.rule, "name") << guess.marker;
      ++compared;
    }
    EXPECT_EQ(compared, 41) << capture;
  }
}

TEST(GuessLinks, UnnamedMarkersJoinARigidClusterOrTheNearestBody) {
  const kinematics::Model model = Performer("configs/markersets/performer_cmu41.csv");
  SynthOptions options;
  options.duration_s = 3;
  options.rate_hz = 30;
  SynthCapture capture;
  std::string error;
  ASSERT_TRUE(SynthesizeCapture(model, options, &capture, &error)) << error;
  io::MarkerData data = capture.markers;
  // Anonymous labels: LTHI (two more markers on its thigh), STRN (thorax) and LFIN (the only
  // hand marker, so no rigid partner).
  const int thigh = data.MarkerIndex("LTHI"), sternum = data.MarkerIndex("STRN"), finger = data.MarkerIndex("LFIN");
  data.names[thigh] = "M1";
  data.names[sternum] = "M2";
  data.names[finger] = "M3";
  // Noise-free: markers of one body keep their distances exactly; the wrist moves a little.
  LinkGuessOptions guess_options;
  guess_options.rigid_tolerance_m = 1e-4;
  const std::vector<LinkGuess> guesses = GuessLinks(model, data, guess_options);
  EXPECT_EQ(guesses[thigh].link, "l_femur");
  EXPECT_EQ(guesses[thigh].rule.rfind("cluster with ", 0), 0u) << guesses[thigh].rule;
  EXPECT_EQ(guesses[sternum].link, "thorax");
  EXPECT_EQ(guesses[sternum].rule.rfind("cluster with ", 0), 0u) << guesses[sternum].rule;
  EXPECT_EQ(guesses[finger].rule, "nearest body");
  EXPECT_EQ(guesses[finger].link.rfind("l_", 0), 0u) << guesses[finger].link;  // on the left arm
  EXPECT_EQ(guesses[data.MarkerIndex("LKNE")].rule, "name");
}

}  // namespace
}  // namespace wavefit::core
