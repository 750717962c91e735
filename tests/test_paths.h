#pragma once

#include <string>
#include <sys/stat.h>

namespace wavefit::testing {

/// Absolute path of a file under ../shared/data (the public captures and URDFs beside the
/// checkout), e.g. SharedDataPath("c3d/cmu/85_02.c3d").
inline std::string SharedDataPath(const std::string& relative) {
  return std::string(WAVEFIT_SHARED_DATA_DIR) + "/" + relative;
}

/// Absolute path of a file in the source tree, e.g. SourcePath("configs/performer.urdf").
inline std::string SourcePath(const std::string& relative) {
  return std::string(WAVEFIT_SOURCE_DIR) + "/" + relative;
}

inline bool FileExists(const std::string& path) {
  struct stat st;
  return ::stat(path.c_str(), &st) == 0;
}

}  // namespace wavefit::testing

/// Skips the current test, saying so, when a shared-data file is absent.
#define WAVEFIT_REQUIRE_SHARED_DATA(path)                                              \
  do {                                                                                  \
    if (!::wavefit::testing::FileExists(path)) {                                        \
      GTEST_SKIP() << "shared data not found (../shared/data beside the checkout): " << (path); \
    }                                                                                   \
  } while (0)
