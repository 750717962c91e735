// `wavefit replay` as a subprocess: its output, its JSON, and a one-line error for each bad input.

#include <gtest/gtest.h>

#include <fstream>
#include <nlohmann/json.hpp>
#include <sstream>

#include "core/io/npz_writer.h"
#include "tests/replay/biped_fixture.h"
#include "tests/run_command.h"
#include "tests/test_paths.h"

namespace wavefit::testing {
namespace {

class ReplayCommand : public ::testing::Test {
 protected:
  void SetUp() override {
    dir_ = ::testing::TempDir() + "replay_command_" +
           ::testing::UnitTest::GetInstance()->current_test_info()->name() + "/";
    ASSERT_EQ(std::system(("mkdir -p '" + dir_ + "'").c_str()), 0);
    mjcf_ = dir_ + "biped.xml";
    // One folder per test: ctest runs the tests of this file in parallel.
    motion_ = dir_ + "motion.npz";
    WriteText(mjcf_, BipedMjcf("autolimits=\"true\""));
  }
  // Writes the motion arrays and runs the command on them.
  CommandResult Run(const std::vector<io::NpyArray>& arrays, const std::string& extra = "") {
    std::string error;
    EXPECT_TRUE(io::WriteNpz(motion_, arrays, &error)) << error;
    return RunWavefit("replay --mjcf=" + mjcf_ + " --motion=" + motion_ + " " + extra);
  }
  // The command failed with one line naming `file` and saying `what`.
  static void ExpectOneLineError(const CommandResult& result,
                                 const std::string& file,
                                 const std::string& what) {
    EXPECT_EQ(result.exit_code, 1) << result.output;
    EXPECT_EQ(CountLines(result.output), 1) << result.output;
    EXPECT_EQ(result.output.rfind("wavefit replay: error: ", 0), 0u) << result.output;
    EXPECT_NE(result.output.find(file), std::string::npos) << result.output;
    EXPECT_NE(result.output.find(what), std::string::npos) << result.output;
  }
  static std::vector<io::NpyArray> Without(const std::string& name) {
    std::vector<io::NpyArray> arrays = BipedMotionArrays();
    for (size_t i = 0; i < arrays.size(); ++i) {
      if (arrays[i].name == name) arrays.erase(arrays.begin() + i);
    }
    return arrays;
  }
  static std::vector<io::NpyArray> Replacing(const io::NpyArray& array) {
    std::vector<io::NpyArray> arrays = Without(array.name);
    arrays.push_back(array);
    return arrays;
  }
  std::string dir_, mjcf_, motion_;
};

TEST_F(ReplayCommand, PrintsTheFiguresAndWritesThemAsJson) {
  const std::string json_path = dir_ + "replay.json";
  const CommandResult result = Run(BipedMotionArrays(), "--json=" + json_path);
  ASSERT_EQ(result.exit_code, 0) << result.output;
  EXPECT_NE(result.output.find(
                "FK agreement (3 bodies): mean 0.2 mm, worst 3.0 mm (leg_r, frame 1, 0.100 s)"),
            std::string::npos)
      << result.output;
  EXPECT_NE(result.output.find("floor penetration: max 10.0 mm"), std::string::npos)
      << result.output;
  EXPECT_NE(result.output.find("bodies not in the model (no FK comparison): ghost"),
            std::string::npos);
  std::ifstream in(json_path);
  ASSERT_TRUE(in.good());
  const nlohmann::json json = nlohmann::json::parse(in);
  EXPECT_NEAR(json["fk"]["max_mm"].get<double>(), 3.0, 1e-3);
  EXPECT_EQ(json["fk"]["worst_body"], "leg_r");
  EXPECT_NEAR(json["floor"]["min_mm"].get<double>(), -10.0, 1e-3);
  EXPECT_EQ(json["floor"]["frames_above"], 3);
  EXPECT_NEAR(json["floor_penetration"]["max_mm"].get<double>(), 10.0, 1e-3);
  EXPECT_NEAR(json["slide"]["total_cm"].get<double>(), 4.0, 1e-3);
  EXPECT_NEAR(json["slide"]["max_cm"].get<double>(), 2.0, 1e-3);
  EXPECT_EQ(json["self_contacts"]["frames"], 1);
  EXPECT_EQ(json["self_contacts"]["worst_pair"], "foot_l / foot_r");
  ASSERT_EQ(json["joints_out_of_range"].size(), 2u);
  EXPECT_NEAR(
      json["joints_out_of_range"][0]["worst_excess_deg"].get<double>(), 0.3 * 180 / M_PI, 1e-3);
}

TEST_F(ReplayCommand, LoadsANewerMjcfWithAWarningPerKind) {
  std::string mjcf = BipedMjcf();
  mjcf.replace(mjcf.find("range=\"-1 1\""), 12, "range=\"-1 1\" actuatorfrcrange=\"-88 88\"");
  mjcf.replace(mjcf.find("  <worldbody>"),
               0,
               "  <asset><mesh name=\"shell\" file=\"shell.STL\"/></asset>\n");
  mjcf.replace(mjcf.find("      <body name=\"leg_l\""),
               0,
               "      <geom type=\"mesh\" mesh=\"shell\" contype=\"0\" conaffinity=\"0\"/>\n");
  WriteText(mjcf_, mjcf);
  const CommandResult result = Run(BipedMotionArrays());
  ASSERT_EQ(result.exit_code, 0) << result.output;
  const std::string prefix = "wavefit replay: warning: " + mjcf_ + ": ";
  EXPECT_NE(
      result.output.find(
          prefix + "dropped joint attributes MuJoCo 2.2 does not know: actuatorfrcrange (1)\n"),
      std::string::npos)
      << result.output;
  EXPECT_NE(result.output.find(prefix + "dropped 1 mesh assets whose files are absent: shell\n"),
            std::string::npos);
  EXPECT_NE(result.output.find(prefix + "dropped 1 geoms using those meshes: base/shell\n"),
            std::string::npos);
  EXPECT_NE(result.output.find(prefix + "set compiler autolimits=\"true\""), std::string::npos);
  EXPECT_NE(result.output.find("joints out of range: 2 of 2 limited"), std::string::npos)
      << result.output;
}

TEST_F(ReplayCommand, MissingFiles) {
  ExpectOneLineError(RunWavefit("replay --mjcf=" + dir_ + "absent.xml --motion=" + motion_),
                     "absent.xml",
                     "cannot open file");
  ExpectOneLineError(RunWavefit("replay --mjcf=" + mjcf_ + " --motion=" + dir_ + "absent.npz"),
                     "absent.npz",
                     "cannot open file");
}

TEST_F(ReplayCommand, AModelMujocoRefusesGivesMujocosMessage) {
  std::string mjcf = BipedMjcf("autolimits=\"true\"");
  mjcf.replace(mjcf.find("<geom name=\"torso\""), 5, "<geom bogus=\"1\"");
  WriteText(mjcf_, mjcf);
  const CommandResult result = Run(BipedMotionArrays());
  ExpectOneLineError(result, mjcf_ + ": ", "'bogus'");
  EXPECT_NE(result.output.find("line 7"), std::string::npos)
      << result.output;  // the user's line numbers
  EXPECT_EQ(result.output.find("wavefit_replay_"), std::string::npos)
      << result.output;  // not the temporary file
}

TEST_F(ReplayCommand, MissingArrays) {
  ExpectOneLineError(Run(Without("joint_pos")), "motion.npz", "no 'joint_pos' array");
  ExpectOneLineError(Run(Without("body_pos_w")), "motion.npz", "no 'body_pos_w' array");
}

TEST_F(ReplayCommand, TruncatedAndCorruptFiles) {
  std::string bytes, error;
  ASSERT_TRUE(io::NpzBytes(BipedMotionArrays(), &bytes, &error));
  WriteText(motion_, bytes.substr(0, bytes.size() / 2));
  ExpectOneLineError(
      RunWavefit("replay --mjcf=" + mjcf_ + " --motion=" + motion_), "motion.npz", "truncated");
  bytes[bytes.find("joint_pos.npy") + 13 + 130] ^= 0x10;
  WriteText(motion_, bytes);
  ExpectOneLineError(RunWavefit("replay --mjcf=" + mjcf_ + " --motion=" + motion_),
                     "motion.npz",
                     "CRC-32 mismatch");
}

TEST_F(ReplayCommand, JointNamesTheModelLacksAreNamed) {
  ExpectOneLineError(Run(Replacing(io::NpyUnicode("joint_names", {"hip_roll_l", "knee_x"}))),
                     "motion.npz",
                     "1 joints the model lacks: knee_x");
}

TEST_F(ReplayCommand, FrameCountsThatDiffer) {
  ExpectOneLineError(
      Run(Replacing(io::NpyFloat32("joint_pos", {5, 2}, std::vector<double>(10, 0.0)))),
      "motion.npz",
      "frame counts differ: joint_pos has 5, body_pos_w 6, body_quat_w 6");
}

TEST_F(ReplayCommand, NansInTheArrays) {
  std::vector<double> joints(12, 0.0);
  joints[7] = std::nan("");
  ExpectOneLineError(Run(Replacing(io::NpyFloat32("joint_pos", {6, 2}, joints))),
                     "motion.npz",
                     "'joint_pos' holds NaN at frame 3");
}

// The G1 profile's export of the first 2 s of CMU 85_02 replayed on GMR's G1 MJCF. Only that it
// runs and compares the bodies: the exported robot still floats above the floor.
TEST(ReplayCommandSharedData, G1ExportOfCmu8502Replays) {
  const std::string c3d = SharedDataPath("c3d/cmu/85_02.c3d"),
                    mjcf = SharedDataPath("mjcf/unitree_g1/g1_mocap_29dof.xml");
  WAVEFIT_REQUIRE_SHARED_DATA(c3d);
  WAVEFIT_REQUIRE_SHARED_DATA(mjcf);
  const std::string out = ::testing::TempDir() + "replay_g1_8502";
  const CommandResult fit =
      RunWavefit("fit --flagfile=configs/robots/unitree_g1/cmu41.flags --markers=" + c3d +
                     " --end=2 --export=mjlab_npz --out=" + out,
                 SourcePath(""));
  ASSERT_EQ(fit.exit_code, 0) << fit.output;
  const CommandResult replay = RunWavefit("replay --mjcf=" + mjcf + " --motion=" + out +
                                          "/motion.npz --json=" + out + "/replay.json");
  ASSERT_EQ(replay.exit_code, 0) << replay.output;
  EXPECT_NE(replay.output.find("FK agreement (30 bodies): mean "), std::string::npos)
      << replay.output;
  std::ifstream in(out + "/replay.json");
  const nlohmann::json json = nlohmann::json::parse(in);
  EXPECT_EQ(json["fk"]["bodies_compared"], 30);
  EXPECT_GT(json["frames"].get<int>(), 90);
}

}  // namespace
}  // namespace wavefit::testing
