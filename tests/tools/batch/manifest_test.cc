#include "tools/cli/batch/manifest.h"

#include <gtest/gtest.h>

#include <algorithm>
#include <filesystem>
#include <fstream>
#include <random>
#include <set>

namespace wavefit::tools::batch {
namespace {

bool Parse(const std::string& text, Manifest* manifest, std::string* error) {
  return ParseManifest(text, "lib/m.csv", "lib", manifest, error);
}

std::string ParseError(const std::string& text) {
  Manifest manifest;
  std::string error;
  EXPECT_FALSE(Parse(text, &manifest, &error)) << text;
  EXPECT_EQ(error.find('\n'), std::string::npos) << error;
  return error;
}

TEST(ParseManifest, ReadsEveryColumnAndResolvesPathsAgainstTheManifestFolder) {
  Manifest manifest;
  std::string error;
  ASSERT_TRUE(Parse("# a library\r\n"
                    "clip, markers, flagfile, flags\r\n"
                    "\r\n"
                    "walk, cmu/85_02.c3d, robots/g1.flags, --end=3  --method=bspline\r\n"
                    "run,/abs/run.trc,,\r\n",
                    &manifest, &error))
      << error;
  ASSERT_EQ(manifest.rows.size(), 2u);
  const ManifestRow& walk = manifest.rows[0];
  EXPECT_EQ(walk.index, 0);
  EXPECT_EQ(walk.line, 4);
  EXPECT_EQ(walk.clip, "walk");
  EXPECT_EQ(walk.markers, "lib/cmu/85_02.c3d");
  EXPECT_EQ(walk.flagfile, "lib/robots/g1.flags");
  EXPECT_EQ(walk.flags, (std::vector<std::string>{"--end=3", "--method=bspline"}));
  const ManifestRow& run = manifest.rows[1];
  EXPECT_EQ(run.index, 1);
  EXPECT_EQ(run.line, 5);
  EXPECT_EQ(run.markers, "/abs/run.trc");
  EXPECT_TRUE(run.flagfile.empty());
  EXPECT_TRUE(run.flags.empty());
}

TEST(ParseManifest, DerivesClipIdsFromFileNamesWhenThereIsNoClipColumn) {
  Manifest manifest;
  std::string error;
  ASSERT_TRUE(Parse("markers,clip\nsubject 85/85_02.c3d,\nx/trial+1.v2.trc,\nnoext,\nother.trc,given\n", &manifest,
                    &error))
      << error;
  ASSERT_EQ(manifest.rows.size(), 4u);
  EXPECT_EQ(manifest.rows[0].clip, "85_02");
  EXPECT_EQ(manifest.rows[1].clip, "trial_1.v2");
  EXPECT_EQ(manifest.rows[2].clip, "noext");
  EXPECT_EQ(manifest.rows[3].clip, "given");
}

TEST(ParseManifest, MissingMarkersColumnNamesTheHeaderLine) {
  const std::string error = ParseError("# clips\nclip,flagfile\na,x.flags\n");
  EXPECT_EQ(error.rfind("lib/m.csv:2: ", 0), 0u) << error;
  EXPECT_NE(error.find("no 'markers' column"), std::string::npos) << error;
}

TEST(ParseManifest, DuplicateClipIdNamesBothRows) {
  std::string error = ParseError("clip,markers\na,1.trc\nb,2.trc\na,3.trc\n");
  EXPECT_EQ(error.rfind("lib/m.csv:4: duplicate clip id 'a' (also on line 2)", 0), 0u) << error;
  // Ids derived from the file names collide too.
  error = ParseError("markers\nx/walk.c3d\ny/walk.c3d\n");
  EXPECT_EQ(error.rfind("lib/m.csv:3: duplicate clip id 'walk' (also on line 2)", 0), 0u) << error;
}

TEST(ParseManifest, BadRowsAreOneLineNamingTheRow) {
  struct Case {
    std::string text, starts_with, contains;
  };
  const std::vector<Case> cases = {
      {"", "lib/m.csv: empty manifest", ""},
      {"markers\n# nothing\n", "lib/m.csv: no clips", ""},
      {"markers,clips\n", "lib/m.csv:1: ", "unknown column 'clips'"},
      {"markers,markers\n", "lib/m.csv:1: ", "appears twice"},
      {"clip,markers\na,1.trc\nb,2.trc,extra\n", "lib/m.csv:3: ", "3 fields, but the header has 2"},
      {"clip,markers\na,\n", "lib/m.csv:2: ", "empty 'markers' field"},
      {"clip,markers\n../up,1.trc\n", "lib/m.csv:2: ", "clip id '../up'"},
      {"clip,markers\n.hidden,1.trc\n", "lib/m.csv:2: ", "clip id '.hidden'"},
      {"markers\nx/\n", "lib/m.csv:2: ", "no clip id can be made"},
      {"markers,flags\n1.trc,-end=3\n", "lib/m.csv:2: ", "flag '-end=3' does not start with '--'"},
      {"markers,flags\n1.trc,--out=elsewhere\n", "lib/m.csv:2: ", "--out is set by wavefit batch"},
      {"markers,flags\n1.trc,--markers=2.trc\n", "lib/m.csv:2: ", "--markers is set by wavefit batch"},
  };
  for (const Case& c : cases) {
    const std::string error = ParseError(c.text);
    EXPECT_EQ(error.rfind(c.starts_with, 0), 0u) << c.text << " -> " << error;
    EXPECT_NE(error.find(c.contains), std::string::npos) << c.text << " -> " << error;
  }
}

TEST(ParseManifest, SurvivesArbitraryBytes) {
  // Not a fuzzer, but the parser must turn any text into rows or one error line.
  std::mt19937 random(7);
  const std::string alphabet = "markers,clip\nflags-=./# \r\t\x01\xff";
  for (int trial = 0; trial < 2000; ++trial) {
    std::string text = trial % 2 ? "markers,clip,flags\n" : "";
    const int length = static_cast<int>(random() % 80);
    for (int i = 0; i < length; ++i) text += alphabet[random() % alphabet.size()];
    Manifest manifest;
    std::string error;
    if (Parse(text, &manifest, &error)) {
      EXPECT_FALSE(manifest.rows.empty());
      std::set<std::string> ids;
      for (const ManifestRow& row : manifest.rows) EXPECT_TRUE(ids.insert(row.clip).second);
    } else {
      EXPECT_EQ(error.rfind("lib/m.csv", 0), 0u) << error;
      EXPECT_EQ(error.find('\n'), std::string::npos) << error;
    }
  }
}

class ManifestFiles : public ::testing::Test {
 protected:
  void SetUp() override {
    dir_ = ::testing::TempDir() + "manifest_files_" +
           ::testing::UnitTest::GetInstance()->current_test_info()->name();
    std::filesystem::remove_all(dir_);
    std::filesystem::create_directories(dir_ + "/captures/85");
    std::filesystem::create_directories(dir_ + "/captures/86/.cache");
    std::filesystem::create_directories(dir_ + "/captures/folder.c3d");
    for (const char* file : {"captures/85/85_01.c3d", "captures/85/85_02.c3d", "captures/86/86_01.c3d",
                             "captures/86/notes.txt", "captures/86/.cache/86_09.c3d", "captures/top.c3d",
                             "g1.flags"}) {
      std::ofstream(dir_ + "/" + file) << "x";
    }
  }
  void Write(const std::string& name, const std::string& text) { std::ofstream(dir_ + "/" + name) << text; }
  std::string dir_;
};

TEST_F(ManifestFiles, ReadManifestChecksThatTheFilesExist) {
  Write("m.csv", "clip,markers,flagfile\na,captures/85/85_01.c3d,g1.flags\nb,captures/85/85_99.c3d,\n");
  Manifest manifest;
  std::string error;
  EXPECT_FALSE(ReadManifest(dir_ + "/m.csv", &manifest, &error));
  EXPECT_EQ(error, dir_ + "/m.csv:3: markers file '" + dir_ + "/captures/85/85_99.c3d' does not exist");

  Write("m.csv", "clip,markers,flagfile\na,captures/85/85_01.c3d,robot.flags\n");
  EXPECT_FALSE(ReadManifest(dir_ + "/m.csv", &manifest, &error));
  EXPECT_EQ(error, dir_ + "/m.csv:2: flagfile file '" + dir_ + "/robot.flags' does not exist");

  Write("m.csv", "markers\ncaptures/85\n");
  EXPECT_FALSE(ReadManifest(dir_ + "/m.csv", &manifest, &error));
  EXPECT_NE(error.find("m.csv:2: markers file '" + dir_ + "/captures/85' is not a regular file"), std::string::npos)
      << error;

  Write("m.csv", "clip,markers,flagfile\na,captures/85/85_01.c3d,g1.flags\n");
  ASSERT_TRUE(ReadManifest(dir_ + "/m.csv", &manifest, &error)) << error;
  EXPECT_EQ(manifest.rows[0].markers, dir_ + "/captures/85/85_01.c3d");

  EXPECT_FALSE(ReadManifest(dir_ + "/absent.csv", &manifest, &error));
  EXPECT_EQ(error, dir_ + "/absent.csv: cannot open the manifest");
}

TEST_F(ManifestFiles, GlobFindsMatchingFilesInEveryFolderSorted) {
  Manifest manifest;
  std::string error;
  ASSERT_TRUE(MakeManifestFromGlob(dir_ + "/captures/**/*.c3d", "g1.flags", &manifest, &error)) << error;
  std::vector<std::string> clips, markers;
  for (const ManifestRow& row : manifest.rows) {
    clips.push_back(row.clip);
    markers.push_back(row.markers);
    EXPECT_EQ(row.flagfile, "g1.flags");
    EXPECT_EQ(row.index, static_cast<int>(clips.size()) - 1);
  }
  // Hidden folders and folders named like a match are left out; '**' matches no folder too.
  EXPECT_EQ(clips, (std::vector<std::string>{"85_85_01", "85_85_02", "86_86_01", "top"}));
  EXPECT_EQ(markers.front(), dir_ + "/captures/85/85_01.c3d");

  ASSERT_TRUE(MakeManifestFromGlob(dir_ + "/captures/8?/*_01.c3d", "", &manifest, &error)) << error;
  EXPECT_EQ(manifest.rows.size(), 2u);
  EXPECT_EQ(manifest.rows[0].clip, "85_85_01");

  EXPECT_FALSE(MakeManifestFromGlob(dir_ + "/captures/**/*.trc", "", &manifest, &error));
  EXPECT_EQ(error, dir_ + "/captures/**/*.trc: no file matches");
  EXPECT_FALSE(MakeManifestFromGlob(dir_ + "/nowhere/**/*.c3d", "", &manifest, &error));
  EXPECT_EQ(error, dir_ + "/nowhere/**/*.c3d: folder '" + dir_ + "/nowhere' does not exist");
}

TEST(MatchGlob, StarsStayWithinAFolderAndDoubleStarsCrossThem) {
  EXPECT_TRUE(MatchGlob("captures/**/*.c3d", "captures/a.c3d"));
  EXPECT_TRUE(MatchGlob("captures/**/*.c3d", "captures/85/x/a.c3d"));
  EXPECT_FALSE(MatchGlob("captures/**/*.c3d", "captures/85/a.trc"));
  EXPECT_FALSE(MatchGlob("captures/*.c3d", "captures/85/a.c3d"));
  EXPECT_TRUE(MatchGlob("captures/*/a?.c3d", "captures/85/ab.c3d"));
  EXPECT_TRUE(MatchGlob("c/[0-9]*.trc", "c/85_02.trc"));
  EXPECT_FALSE(MatchGlob("c/[0-9]*.trc", "c/x85.trc"));
  EXPECT_FALSE(MatchGlob("c/*.trc", "c/.hidden.trc"));
  EXPECT_FALSE(MatchGlob("c/**/*.trc", "c/.git/a.trc"));
  EXPECT_TRUE(MatchGlob("/data/**", "/data/a/b"));
  EXPECT_FALSE(MatchGlob("/data/*", "data/a"));
  EXPECT_FALSE(MatchGlob("", "a"));
}

TEST(ClipIdFromGlobPath, KeepsFoldersApart) {
  EXPECT_EQ(ClipIdFromGlobPath("captures", "captures/85/85_02.c3d"), "85_85_02");
  EXPECT_EQ(ClipIdFromGlobPath("captures", "captures/s1/trial 1.trc"), "s1_trial_1");
  EXPECT_EQ(ClipIdFromGlobPath(".", "a/b.c3d"), "a_b");
}

TEST(ShardRows, ShardsPartitionTheManifestInOrder) {
  std::vector<ManifestRow> rows(11);
  for (int i = 0; i < 11; ++i) rows[i].index = i;
  for (int num_shards : {1, 2, 3, 4, 11, 16}) {
    std::vector<int> seen(rows.size(), 0);
    for (int shard = 0; shard < num_shards; ++shard) {
      const std::vector<ManifestRow> part = ShardRows(rows, shard, num_shards);
      for (size_t k = 0; k < part.size(); ++k) {
        EXPECT_EQ(part[k].index % num_shards, shard);
        if (k > 0) {
          EXPECT_EQ(part[k].index, part[k - 1].index + num_shards);
        }
        ++seen[part[k].index];
      }
    }
    EXPECT_TRUE(std::all_of(seen.begin(), seen.end(), [](int n) { return n == 1; })) << num_shards << " shards";
  }
}

TEST(ParseShard, AcceptsIOfNOnly) {
  int shard = -1, num_shards = -1;
  std::string error;
  ASSERT_TRUE(ParseShard("3/64", &shard, &num_shards, &error)) << error;
  EXPECT_EQ(shard, 3);
  EXPECT_EQ(num_shards, 64);
  ASSERT_TRUE(ParseShard("0/1", &shard, &num_shards, &error));
  for (const char* bad : {"", "3", "64/64", "-1/4", "1/0", "a/4", "1/4x", "1//4", "1/99999999"}) {
    EXPECT_FALSE(ParseShard(bad, &shard, &num_shards, &error)) << bad;
    EXPECT_NE(error.find("--shard must be I/N"), std::string::npos) << error;
  }
}

}  // namespace
}  // namespace wavefit::tools::batch
