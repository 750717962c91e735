#include "tools/replay/mjcf_prepass.h"

#include <gtest/gtest.h>

#include <algorithm>
#include <cstdio>
#include <fstream>

#include "tools/replay/internal/xml_scan.h"

namespace wavefit::replay {
namespace {

int Lines(const std::string& text) {
  return static_cast<int>(std::count(text.begin(), text.end(), '\n'));
}

const char* const kNewerModel = R"(<mujoco model="m">
  <!-- a comment with a <geom type="plane"/> inside, which is no floor -->
  <compiler angle="radian" meshdir="meshes"/>
  <default>
    <joint actuatorfrclimited="true"/>
  </default>
  <asset>
    <mesh name="shell" file="shell.STL"/>
    <mesh file="present.stl"/>
  </asset>
  <worldbody>
    <body name="b">
      <joint name="j" range="-1 1"
             actuatorfrcrange="-5 5"/>
      <geom type="mesh" mesh="shell"/>
      <geom name="kept" type="mesh" mesh="present"/>
      <geom type="sphere" size="0.1"/>
    </body>
  </worldbody>
</mujoco>
)";

TEST(MjcfPrepass, DropsNewerAttributesAndAbsentMeshesKeepingLines) {
  const std::string directory = ::testing::TempDir() + "prepass_model";
  std::system(("mkdir -p '" + directory + "/meshes'").c_str());
  std::ofstream(directory + "/meshes/present.stl") << "solid x\nendsolid x\n";
  MjcfPrepass result;
  std::string error;
  ASSERT_TRUE(PrepareMjcf(directory + "/robot.xml", kNewerModel, &result, &error)) << error;
  EXPECT_EQ(Lines(result.xml), Lines(kNewerModel));  // MuJoCo's line numbers still hold
  EXPECT_EQ(result.xml.find("actuatorfrc"), std::string::npos);
  EXPECT_EQ(result.dropped_attributes,
            (std::vector<std::string>{"actuatorfrcrange (1)", "actuatorfrclimited (1)"}));
  EXPECT_EQ(result.dropped_meshes, std::vector<std::string>{"shell"});
  EXPECT_EQ(result.dropped_geoms, std::vector<std::string>{"b/shell"});
  EXPECT_NE(result.xml.find("<mesh file=\"present.stl\"/>"), std::string::npos);
  EXPECT_NE(result.xml.find("name=\"kept\""), std::string::npos);
  EXPECT_NE(result.xml.find("meshdir=\"" + directory + "/meshes\""), std::string::npos)
      << result.xml;
  EXPECT_NE(result.xml.find("autolimits=\"true\""), std::string::npos);
  EXPECT_TRUE(result.autolimits_set);
  EXPECT_TRUE(result.floor_added);  // the commented-out plane does not count
  EXPECT_NE(result.xml.find("<worldbody><geom name=\"wavefit_floor\" type=\"plane\""),
            std::string::npos);
  const std::vector<std::string> warnings = result.Warnings();
  ASSERT_EQ(warnings.size(), 5u);
  EXPECT_EQ(warnings[1], "dropped 1 mesh assets whose files are absent: shell");
}

TEST(MjcfPrepass, LeavesAModelFor22Alone) {
  const std::string model = R"(<mujoco><compiler autolimits="false" meshdir="/abs"/><worldbody>
<geom name="ground" type="plane" size="1 1 1"/><body><geom type="sphere" size="1"/></body></worldbody></mujoco>)";
  MjcfPrepass result;
  std::string error;
  ASSERT_TRUE(PrepareMjcf("m.xml", model, &result, &error)) << error;
  EXPECT_FALSE(result.autolimits_set);
  EXPECT_FALSE(result.floor_added);
  EXPECT_TRUE(result.Warnings().empty());
  EXPECT_NE(result.xml.find("autolimits=\"false\""), std::string::npos);
}

TEST(MjcfPrepass, AddsACompilerWhenThereIsNone) {
  MjcfPrepass result;
  std::string error;
  ASSERT_TRUE(PrepareMjcf("/models/m.xml", "<mujoco>\n<worldbody/>\n</mujoco>", &result, &error))
      << error;
  EXPECT_EQ(
      result.xml.rfind(
          "<mujoco><compiler autolimits=\"true\" meshdir=\"/models/\" texturedir=\"/models/\"/>\n",
          0),
      0u)
      << result.xml;
  EXPECT_NE(result.xml.find("<worldbody><geom name=\"wavefit_floor\""), std::string::npos)
      << result.xml;
  EXPECT_EQ(Lines(result.xml), 2);
}

TEST(MjcfPrepass, MalformedXmlIsAnErrorWithItsLine) {
  MjcfPrepass result;
  std::string error;
  EXPECT_FALSE(
      PrepareMjcf("m.xml", "<mujoco>\n<worldbody>\n<body name=\"x>\n</mujoco>", &result, &error));
  EXPECT_EQ(error.rfind("line 3: ", 0), 0u) << error;
  EXPECT_FALSE(PrepareMjcf("m.xml", "<robot/>", &result, &error));
  EXPECT_FALSE(PrepareMjcf("m.xml", "<mujoco><worldbody></mujoco>", &result, &error));
}

TEST(XmlScan, FindsElementsAttributesAndTheirSpans) {
  const std::string text = "<?xml version='1.0'?><a x='1' y=\"2\"><![CDATA[<b/>]]><c z=\"3\"/></a>";
  std::vector<internal::XmlElement> elements;
  std::string error;
  ASSERT_TRUE(internal::ScanXml(text, &elements, &error)) << error;
  ASSERT_EQ(elements.size(), 2u);
  EXPECT_EQ(elements[0].name, "a");
  EXPECT_EQ(elements[0].Find("y")->value, "2");
  EXPECT_EQ(elements[1].name, "c");
  EXPECT_EQ(elements[1].parent, 0);
  EXPECT_EQ(text.substr(elements[1].begin, elements[1].end - elements[1].begin), "<c z=\"3\"/>");
  const std::string edited =
      internal::ApplyXmlEdits(text,
                              {{elements[0].Find("x")->begin, elements[0].Find("x")->end, ""},
                               {elements[1].begin, elements[1].end, ""}});
  EXPECT_EQ(edited, "<?xml version='1.0'?><a y=\"2\"><![CDATA[<b/>]]></a>");
}

}  // namespace
}  // namespace wavefit::replay
