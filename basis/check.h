#pragma once

// Precondition checks for the basis library, which depends on Eigen only (no glog). A failed
// check is a programmer error: it prints the condition and message and aborts. User input (flags,
// files) must be validated by the caller first, e.g. with IsValidDegree() / IsValidLevel().

#include <cstdio>
#include <cstdlib>

namespace wavefit::basis::internal {

[[noreturn]] inline void CheckFailed(const char* file,
                                     int line,
                                     const char* condition,
                                     const char* message) {
  std::fprintf(stderr, "%s:%d: check failed: %s: %s\n", file, line, condition, message);
  std::abort();
}

}  // namespace wavefit::basis::internal

#define WAVEFIT_BASIS_CHECK(condition, message)                                           \
  do {                                                                                    \
    if (!(condition)) {                                                                   \
      ::wavefit::basis::internal::CheckFailed(__FILE__, __LINE__, #condition, (message)); \
    }                                                                                     \
  } while (false)
