// libFuzzer target: ParseTrajectoryJson (coefficients.json) on arbitrary text must never crash
// or abort; whatever it accepts must evaluate at any time and survive a write and read back.

#include <unistd.h>

#include <cstddef>
#include <cstdint>
#include <cstdio>
#include <string>
#include <typeinfo>
#include <vector>

#include "core/fit/trajectory_json.h"

extern "C" int LLVMFuzzerTestOneInput(const uint8_t* bytes, size_t size) {
  const std::string input(reinterpret_cast<const char*>(bytes), size);
  std::shared_ptr<const wavefit::core::Trajectory> trajectory;
  std::string error;
  if (!wavefit::core::ParseTrajectoryJson(input, "fuzz.json", &trajectory, &error)) {
    if (error.empty() || error.find('\n') != std::string::npos) __builtin_trap();
    return 0;
  }
  const double t0 = trajectory->start_time(), t1 = trajectory->end_time();
  const std::vector<double> times = {t0 - 1, t0, 0.5 * (t0 + t1), t1, t1 + 1};
  for (int derivative = 0; derivative <= 2; ++derivative) {
    const Eigen::MatrixXd q = trajectory->Evaluate(times, derivative);
    if (q.rows() != static_cast<int>(times.size()) || q.cols() != trajectory->num_dofs()) __builtin_trap();
  }
  // The writer takes a path: a per-process scratch file.
  static const std::string path = "/tmp/wavefit_trajectory_fuzz_" + std::to_string(::getpid()) + ".json";
  if (!wavefit::core::WriteTrajectoryJson(*trajectory, path, &error)) return 0;
  std::shared_ptr<const wavefit::core::Trajectory> back;
  const bool ok = wavefit::core::ReadTrajectoryJson(path, &back, &error);
  std::remove(path.c_str());
  if (!ok) __builtin_trap();
  // Named references, so typeid inspects objects rather than evaluating dereferences.
  const wavefit::core::Trajectory& read = *back;
  const wavefit::core::Trajectory& written = *trajectory;
  if (typeid(read) != typeid(written) || read.dof_names() != written.dof_names()) __builtin_trap();
  return 0;
}
