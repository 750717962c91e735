// End-to-end tests of `wavefit model` (tools/cli/commands/model_command.cc).

#include <gtest/gtest.h>

#include <fstream>

#include "tests/run_command.h"
#include "tests/test_paths.h"

namespace wavefit {
namespace {

using testing::CountLines;
using testing::FileExists;
using testing::RunWavefit;
using testing::SharedDataPath;
using testing::SourcePath;

#define REQUIRE_WAVEFIT_BINARY()                                                     \
  do {                                                                               \
    if (!FileExists(std::string(WAVEFIT_BIN_DIR) + "/wavefit")) {                    \
      GTEST_SKIP() << "wavefit binary not built: " << WAVEFIT_BIN_DIR << "/wavefit"; \
    }                                                                                \
  } while (0)

std::string WriteFile(const std::string& name, const std::string& text) {
  const std::string path = ::testing::TempDir() + "/" + name;
  std::ofstream(path) << text;
  return path;
}

bool Contains(const std::string& text, const std::string& part) {
  return text.find(part) != std::string::npos;
}

const char kG1[] = "urdf/unitree_g1/g1_29dof.urdf";

TEST(ModelCommand, PrintsSummaryOfARobot) {
  REQUIRE_WAVEFIT_BINARY();
  const std::string urdf = SharedDataPath(kG1);
  WAVEFIT_REQUIRE_SHARED_DATA(urdf);
  const auto result = RunWavefit("model --model=" + urdf);
  ASSERT_EQ(result.exit_code, 0) << result.output;
  for (const char* part : {"dofs: 35 (6 base + 29 joints)",
                           "base_rz",
                           "left_hip_pitch_joint",
                           "axis (0, 1, 0)",
                           "velocity 32 rad/s",
                           "bodies: 30",
                           "merged:",
                           "chains: 6",
                           "tree depth: 10",
                           "total mass: 35.1"}) {
    EXPECT_TRUE(Contains(result.output, part)) << part << "\n" << result.output;
  }
}

TEST(ModelCommand, PrintsShippedPerformerWithItsMarkerSets) {
  REQUIRE_WAVEFIT_BINARY();
  const std::string urdf = SourcePath("configs/models/performer.urdf");
  if (!FileExists(urdf)) GTEST_SKIP() << "no shipped performer model at " << urdf;
  auto result = RunWavefit("model --model=" + urdf);
  EXPECT_EQ(result.exit_code, 0) << result.output;
  for (const char* set :
       {"configs/markersets/performer_cmu41.csv", "configs/markersets/performer_hamner.csv"}) {
    if (!FileExists(SourcePath(set))) continue;
    result = RunWavefit("model --model=" + urdf + " --markerset=" + SourcePath(set));
    EXPECT_EQ(result.exit_code, 0) << result.output;
    EXPECT_TRUE(Contains(result.output, "markers: 41")) << set << "\n" << result.output;
  }
}

TEST(ModelCommand, PrintsMarkerPositionsForEachRow) {
  REQUIRE_WAVEFIT_BINARY();
  const std::string urdf = SharedDataPath(kG1);
  WAVEFIT_REQUIRE_SHARED_DATA(urdf);
  const std::string markers =
      WriteFile("cli_markers.csv", "marker,link,x,y,z\nP,pelvis,0.1,0,0\nH,head_link,0,0,0\n");
  std::string header = "time,base_rx,base_ry,base_rz,base_x,base_y,base_z";
  std::string zeros = "";
  for (int i = 0; i < 29; ++i) zeros += ",0";
  // Row 2: base turned 90 degrees about z and moved 1 m along x.
  const auto summary = RunWavefit("model --model=" + urdf);
  std::string joint_header;
  {
    // The joint columns, in DOF order, from the summary ("  %3d name").
    size_t pos = summary.output.find("    6 ");
    ASSERT_NE(pos, std::string::npos) << summary.output;
    for (int d = 6; d < 35; ++d) {
      const std::string tag = (d < 10 ? "    " : "   ") + std::to_string(d) + " ";
      pos = summary.output.find(tag, pos);
      ASSERT_NE(pos, std::string::npos) << tag;
      const size_t start = pos + tag.size();
      const size_t end = summary.output.find('\n', start);
      joint_header += "," + summary.output.substr(start, end - start);
      pos = end;
    }
  }
  const std::string q = WriteFile("cli_q.csv",
                                  header + joint_header + "\n0,0,0,0,0,0,0" + zeros +
                                      "\n0.5,0,0,1.5707963267948966,1,0,0" + zeros + "\n");
  const auto result = RunWavefit("model --model=" + urdf + " --markerset=" + markers + " --q=" + q);
  ASSERT_EQ(result.exit_code, 0) << result.output;
  EXPECT_TRUE(Contains(result.output, "time,marker,x,y,z\n")) << result.output;
  EXPECT_TRUE(Contains(result.output, "0,P,0.1,0,0\n")) << result.output;
  EXPECT_TRUE(Contains(result.output, "0.5,P,1,0.1,0\n")) << result.output;
  EXPECT_EQ(CountLines(result.output), 5) << result.output;
}

TEST(ModelCommand, BadInputIsOneLineNamingTheFile) {
  REQUIRE_WAVEFIT_BINARY();
  const std::string urdf = SharedDataPath(kG1);
  WAVEFIT_REQUIRE_SHARED_DATA(urdf);
  const std::string bad_urdf =
      WriteFile("cli_bad.urdf", "<robot name=\"r\"><link name=\"a\"></robot>");
  const std::string bad_markers =
      WriteFile("cli_bad_markers.csv", "marker,link,x,y,z\nA,nowhere,0,0,0\n");
  const std::string good_markers =
      WriteFile("cli_good_markers.csv", "marker,link,x,y,z\nA,pelvis,0,0,0\n");
  const std::string missing_column = WriteFile("cli_q_missing.csv", "time,base_rx\n0,0\n");
  const std::string bad_scales = WriteFile("cli_bad_scales.csv", "link,scale\npelvis,-2\n");
  struct Case {
    std::string args;
    std::string expected;
  };
  const Case cases[] = {
      {"model", "--model"},
      {"model --model=" + ::testing::TempDir() + "/nope.urdf", "nope.urdf: cannot open"},
      {"model --model=" + bad_urdf, "cli_bad.urdf"},
      {"model --model=" + urdf + " --markerset=" + bad_markers,
       "cli_bad_markers.csv:2: unknown link 'nowhere'"},
      {"model --model=" + urdf + " --markerset=" + good_markers + " --q=" + missing_column,
       "cli_q_missing.csv: missing column 'base_ry'"},
      {"model --model=" + urdf + " --q=" + missing_column, "--markerset"},
      {"model --model=" + urdf + " --scale=0", "scale must be positive"},
      {"model --model=" + urdf + " --link_scales=" + bad_scales,
       "cli_bad_scales.csv:2: scale must be positive"},
      {"model --model=" + urdf + " extra", "unexpected argument"},
  };
  for (const Case& c : cases) {
    const auto result = RunWavefit(c.args);
    EXPECT_NE(result.exit_code, 0) << c.args;
    EXPECT_LT(result.exit_code, 128) << "crashed: " << c.args;
    EXPECT_EQ(CountLines(result.output), 1) << c.args << "\n" << result.output;
    EXPECT_TRUE(Contains(result.output, c.expected)) << c.args << "\n" << result.output;
  }
}

}  // namespace
}  // namespace wavefit
