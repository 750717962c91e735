#include "core/io/read_file.h"

#include <gtest/gtest.h>

#include <fstream>
#include <string>

namespace wavefit::io {
namespace {

std::string WriteTemp(const std::string& name, const std::string& text) {
  const std::string path = ::testing::TempDir() + "/" + name;
  std::ofstream(path, std::ios::binary) << text;
  return path;
}

TEST(ReadTextFile, ReadsTheBytesAsStored) {
  const std::string text = std::string("a\r\nb\0c\n", 7);
  const std::string path = WriteTemp("read_file_text.bin", text);
  std::string read, error;
  ASSERT_TRUE(ReadTextFile(path, &read, &error)) << error;
  EXPECT_EQ(read, text);
}

TEST(ReadTextFile, NamesTheFileAndWhatItIsWhenAbsent) {
  std::string text, error;
  EXPECT_FALSE(ReadTextFile("/nonexistent/m.csv", &text, &error));
  EXPECT_EQ(error, "/nonexistent/m.csv: cannot open file");
  EXPECT_FALSE(ReadTextFile("/nonexistent/m.csv", &text, &error, "the manifest"));
  EXPECT_EQ(error, "/nonexistent/m.csv: cannot open the manifest");
}

TEST(ReadFileBytes, ReadsTheWholeFileAndRefusesOneAboveTheLimit) {
  const std::string path = WriteTemp("read_file_bytes.bin", "0123456789");
  std::string bytes, error;
  ASSERT_TRUE(ReadFileBytes(path, &bytes, &error)) << error;
  EXPECT_EQ(bytes, "0123456789");
  EXPECT_FALSE(ReadFileBytes(path, &bytes, &error, 9));
  EXPECT_EQ(error, path + ": file too large (10 bytes)");
  EXPECT_FALSE(ReadFileBytes("/nonexistent/x.c3d", &bytes, &error));
  EXPECT_EQ(error, "/nonexistent/x.c3d: cannot open file");
}

}  // namespace
}  // namespace wavefit::io
