#pragma once

// The random streams of the synthetic captures (core/synth/synth.h).

#include <algorithm>
#include <cmath>
#include <cstdint>
#include <random>

namespace wavefit::core::internal {

constexpr double kSynthPi = 3.14159265358979323846;

// One stream per stage, so that e.g. the noise level does not change the gaps. The deviates are
// computed here (not by <random>'s distributions, whose algorithms the standard leaves open), so a
// seed reproduces bit for bit with any standard library.
enum Stage : uint32_t { kMotion = 1, kNoise, kGaps, kDropouts, kOutliers, kSwaps };

class Random {
 public:
  Random(uint32_t seed, Stage stage) {
    std::seed_seq sequence{seed, static_cast<uint32_t>(stage)};
    engine_.seed(sequence);
  }
  // [0, 1) with 53 random bits.
  double Uniform() {
    const uint64_t a = engine_() >> 5, b = engine_() >> 6;
    return (a * 67108864.0 + b) / 9007199254740992.0;
  }
  double Uniform(double lo, double hi) { return lo + (hi - lo) * Uniform(); }
  // 0 .. n - 1.
  int Index(int n) { return std::min(n - 1, static_cast<int>(Uniform() * n)); }
  double Normal() {
    if (has_spare_) {
      has_spare_ = false;
      return spare_;
    }
    const double u = 1.0 - Uniform();  // (0, 1]
    const double v = Uniform();
    const double radius = std::sqrt(-2.0 * std::log(u));
    spare_ = radius * std::sin(2 * kSynthPi * v);
    has_spare_ = true;
    return radius * std::cos(2 * kSynthPi * v);
  }
  double Exponential(double mean) { return -mean * std::log(1.0 - Uniform()); }

 private:
  std::mt19937 engine_;
  bool has_spare_ = false;
  double spare_ = 0;
};

}  // namespace wavefit::core::internal
