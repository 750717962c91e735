#include "residuals/observations.h"

#include "kinematics/model.h"

namespace wavefit::residuals {

std::vector<double> Observations::NormalisedTimes() const {
  std::vector<double> s(times.size());
  const double t0 = times.front(), span = duration();
  for (size_t k = 0; k < times.size(); ++k) s[k] = span > 0 ? (times[k] - t0) / span : 0.0;
  // Exactly 1 at the last frame, whatever the rounding: the basis is evaluated there.
  if (!s.empty()) s.back() = 1.0;
  return s;
}

std::vector<std::vector<bool>> ObservedDofs(const kinematics::Model& model, const Observations& observations) {
  std::vector<std::vector<bool>> observed(observations.num_frames(), std::vector<bool>(model.num_dofs(), false));
  for (const Observation& o : observations.list) {
    for (int dof : model.marker_dofs(o.marker)) observed[o.frame][dof] = true;
  }
  return observed;
}

}  // namespace wavefit::residuals
