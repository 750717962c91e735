#include "core/io/npz_reader.h"

#include <gtest/gtest.h>
#include <zlib.h>

#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <fstream>
#include <sstream>

#include "core/io/npz_writer.h"
#include "tests/test_paths.h"

namespace wavefit::io {
namespace {

std::vector<NpyArray> SampleArrays() {
  return {NpyFloat32("f4", {2, 3}, {1.5, -2.25, 3, 0, 1e-3, 7}),
          NpyFloat64("f8", {3}, {M_PI, -1e300, 0.1}),
          NpyInt64("i8", {1}, {-1234567890123LL}),
          NpyUnicode("names", {"pelvis", "knee", "\xc3\xa9t\xc3\xa9"}),
          NpyFloat32("empty", {0, 3}, {})};
}

std::string Little(std::uint64_t value, int bytes) {
  std::string out;
  for (int i = 0; i < bytes; ++i) out.push_back(static_cast<char>((value >> (8 * i)) & 0xff));
  return out;
}

// A zip of one deflate-compressed member, as numpy.savez_compressed writes it.
std::string DeflateZip(const std::string& name, const std::string& data) {
  z_stream stream{};
  EXPECT_EQ(deflateInit2(&stream, 6, Z_DEFLATED, -MAX_WBITS, 8, Z_DEFAULT_STRATEGY), Z_OK);
  std::string packed(deflateBound(&stream, data.size()), '\0');
  stream.next_in = reinterpret_cast<Bytef*>(const_cast<char*>(data.data()));
  stream.avail_in = static_cast<uInt>(data.size());
  stream.next_out = reinterpret_cast<Bytef*>(&packed[0]);
  stream.avail_out = static_cast<uInt>(packed.size());
  EXPECT_EQ(deflate(&stream, Z_FINISH), Z_STREAM_END);
  packed.resize(stream.total_out);
  deflateEnd(&stream);
  const std::uint32_t crc = static_cast<std::uint32_t>(
      crc32(0, reinterpret_cast<const Bytef*>(data.data()), data.size()));
  const std::string sizes = Little(crc, 4) + Little(packed.size(), 4) + Little(data.size(), 4) +
                            Little(name.size(), 2) + Little(0, 2);
  std::string zip = Little(0x04034b50, 4) + Little(20, 2) + Little(0, 2) + Little(8, 2) +
                    Little(0, 4) + sizes + name + packed;
  const std::string central = Little(0x02014b50, 4) + Little(20, 2) + Little(20, 2) + Little(0, 2) +
                              Little(8, 2) + Little(0, 4) + sizes + Little(0, 2) + Little(0, 2) +
                              Little(0, 2) + Little(0, 4) + Little(0, 4) + name;
  const size_t offset = zip.size();
  zip += central;
  return zip + Little(0x06054b50, 4) + Little(0, 4) + Little(1, 2) + Little(1, 2) +
         Little(central.size(), 4) + Little(offset, 4) + Little(0, 2);
}

TEST(NpzReader, RoundTripsTheWritersArrays) {
  std::string bytes, error;
  ASSERT_TRUE(NpzBytes(SampleArrays(), &bytes, &error)) << error;
  std::vector<NpyArray> arrays;
  ASSERT_TRUE(ParseNpz(bytes, "sample.npz", &arrays, &error)) << error;
  ASSERT_EQ(arrays.size(), 5u);
  for (const NpyArray& expected : SampleArrays()) {
    const NpyArray* read = FindNpyArray(arrays, expected.name);
    ASSERT_NE(read, nullptr) << expected.name;
    EXPECT_EQ(read->descr, expected.descr);
    EXPECT_EQ(read->shape, expected.shape);
    EXPECT_EQ(read->data, expected.data);
  }
  std::vector<double> values;
  ASSERT_TRUE(NpyToDoubles(*FindNpyArray(arrays, "f4"), &values, &error));
  EXPECT_EQ(values, (std::vector<double>{1.5, -2.25, 3, 0, static_cast<float>(1e-3), 7}));
  ASSERT_TRUE(NpyToDoubles(*FindNpyArray(arrays, "f8"), &values, &error));
  EXPECT_EQ(values, (std::vector<double>{M_PI, -1e300, 0.1}));
  ASSERT_TRUE(NpyToDoubles(*FindNpyArray(arrays, "i8"), &values, &error));
  EXPECT_EQ(values, (std::vector<double>{-1234567890123.0}));
  std::vector<std::string> names;
  ASSERT_TRUE(NpyToStrings(*FindNpyArray(arrays, "names"), &names, &error));
  EXPECT_EQ(names, (std::vector<std::string>{"pelvis", "knee", "\xc3\xa9t\xc3\xa9"}));
  EXPECT_FALSE(NpyToStrings(*FindNpyArray(arrays, "f4"), &names, &error));
  EXPECT_FALSE(NpyToDoubles(*FindNpyArray(arrays, "names"), &values, &error));
  EXPECT_NE(error.find("names"), std::string::npos);
}

TEST(NpzReader, ReadsDeflateMembers) {
  const NpyArray array = NpyFloat64("joint_pos", {2, 2}, {1, 2, 3, 4});
  std::vector<NpyArray> arrays;
  std::string error;
  ASSERT_TRUE(ParseNpz(DeflateZip("joint_pos.npy", NpyBytes(array)), "c.npz", &arrays, &error))
      << error;
  ASSERT_EQ(arrays.size(), 1u);
  EXPECT_EQ(arrays[0].name, "joint_pos");
  EXPECT_EQ(arrays[0].data, array.data);
}

TEST(NpzReader, ReadsNumpySavezCompressed) {
  const std::string python = "/usr/bin/python3";
  if (!testing::FileExists(python) ||
      std::system((python + " -c 'import numpy' 2>/dev/null").c_str()) != 0) {
    GTEST_SKIP() << "no /usr/bin/python3 with numpy";
  }
  const std::string path = ::testing::TempDir() + "npz_reader_numpy.npz";
  const std::string script =
      "import numpy as np; np.savez_compressed('" + path +
      "', a=np.arange(6, dtype='<i4').reshape(2, 3), b=np.asfortranarray(np.arange(6.0).reshape(2, "
      "3)),"
      " c=np.array(['x', 'yz']), d=np.array([1.5, 2.5], dtype='>f8'), e=np.array([True, False]))";
  ASSERT_EQ(std::system((python + " -c \"" + script + "\"").c_str()), 0);
  std::vector<NpyArray> arrays;
  std::string error;
  ASSERT_TRUE(ReadNpz(path, &arrays, &error)) << error;
  std::vector<double> values;
  ASSERT_TRUE(NpyToDoubles(*FindNpyArray(arrays, "a"), &values, &error)) << error;
  EXPECT_EQ(values, (std::vector<double>{0, 1, 2, 3, 4, 5}));
  ASSERT_TRUE(NpyToDoubles(*FindNpyArray(arrays, "b"), &values, &error)) << error;
  EXPECT_EQ(values, (std::vector<double>{0, 1, 2, 3, 4, 5}));  // Fortran order read back in C order
  ASSERT_TRUE(NpyToDoubles(*FindNpyArray(arrays, "d"), &values, &error)) << error;
  EXPECT_EQ(values, (std::vector<double>{1.5, 2.5}));  // big-endian
  ASSERT_TRUE(NpyToDoubles(*FindNpyArray(arrays, "e"), &values, &error)) << error;
  EXPECT_EQ(values, (std::vector<double>{1, 0}));
  std::vector<std::string> strings;
  ASSERT_TRUE(NpyToStrings(*FindNpyArray(arrays, "c"), &strings, &error)) << error;
  EXPECT_EQ(strings, (std::vector<std::string>{"x", "yz"}));
  std::remove(path.c_str());
}

TEST(NpzReader, EveryTruncationIsAnError) {
  std::string bytes, error;
  ASSERT_TRUE(NpzBytes(SampleArrays(), &bytes, &error));
  for (size_t length = 0; length < bytes.size(); ++length) {
    std::vector<NpyArray> arrays;
    error.clear();
    EXPECT_FALSE(ParseNpz(bytes.substr(0, length), "cut.npz", &arrays, &error)) << length;
    EXPECT_EQ(error.rfind("cut.npz: ", 0), 0u) << error;
  }
}

TEST(NpzReader, CorruptDataFailsItsCrc) {
  std::string bytes, error;
  ASSERT_TRUE(NpzBytes({NpyFloat64("x", {4}, {1, 2, 3, 4})}, &bytes, &error));
  bytes[bytes.find("x.npy") + 5 + NpyHeader("<f8", {4}).size() + 3] ^=
      0x40;  // a data byte of the member
  std::vector<NpyArray> arrays;
  EXPECT_FALSE(ParseNpz(bytes, "bad.npz", &arrays, &error));
  EXPECT_NE(error.find("CRC"), std::string::npos) << error;
  EXPECT_FALSE(
      ParseNpz("PK\x03\x04 not really a zip at all, just text", "text.npz", &arrays, &error));
  EXPECT_NE(error.find("text.npz"), std::string::npos);
}

TEST(NpzReader, CorruptDeflateStreamIsAnError) {
  std::string zip =
      DeflateZip("a.npy", NpyBytes(NpyFloat64("a", {64}, std::vector<double>(64, 1.0))));
  zip[30 + 5 + 2] ^= 0xff;  // inside the compressed stream
  std::vector<NpyArray> arrays;
  std::string error;
  EXPECT_FALSE(ParseNpz(zip, "z.npz", &arrays, &error));
  EXPECT_EQ(error.rfind("z.npz: member 'a.npy': ", 0), 0u) << error;
}

TEST(NpzReader, MalformedNpyHeadersAreErrors) {
  NpyArray array;
  std::string error;
  EXPECT_FALSE(ParseNpy("\x93NUMPY\x01", "a.npy", &array, &error));
  const std::string header = NpyHeader("<f8", {2});
  EXPECT_FALSE(
      ParseNpy(header + std::string(15, '\0'), "a.npy", &array, &error));  // one byte short
  EXPECT_NE(error.find("truncated"), std::string::npos) << error;
  EXPECT_FALSE(ParseNpy(NpyHeader("<c16", {1}) + std::string(16, '\0'), "a.npy", &array, &error));
  EXPECT_NE(error.find("dtype"), std::string::npos) << error;
  EXPECT_TRUE(ParseNpy(header + std::string(16, '\0'), "a.npy", &array, &error)) << error;
}

TEST(NpzReader, MissingFileNamesThePath) {
  std::vector<NpyArray> arrays;
  std::string error;
  EXPECT_FALSE(ReadNpz("/nonexistent/motion.npz", &arrays, &error));
  EXPECT_EQ(error, "/nonexistent/motion.npz: cannot open file");
}

}  // namespace
}  // namespace wavefit::io
