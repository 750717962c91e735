#pragma once

// Is the model scaled to the performer? Markers on one body keep their distances in the model,
// and nearly so on a person (skin moves by millimetres), so the median measured distance of each
// such pair against the model's tells a badly scaled segment before any fit: a robot model used
// on a human capture without its per-link scales is off by tens of percent (the G1's legs are
// 1/1.47 of a CMU subject's).

#include <string>
#include <vector>

#include "core/fit/observations.h"
#include "kinematics/model.h"

namespace wavefit::core {

struct SegmentScale {
  std::string body;  ///< URDF link of the body.
  int pairs = 0;     ///< Marker pairs on it that were compared.
  double ratio = 1;  ///< Median over its pairs of (median measured distance / model distance).
};

/// Per body with two or more markers at least `min_distance_m` apart in the model and seen
/// together in at least 10 frames, the ratio of measured to model marker distances; bodies in
/// model order.
std::vector<SegmentScale> CompareMarkerDistances(const kinematics::Model& model,
                                                 const Observations& observations,
                                                 double min_distance_m = 0.03);

/// Whether the model as a whole is scaled away from the capture: the median segment's ratio is
/// off by more than `typical` (10 %), or one segment's by more than `single` (25 %). A single
/// segment a little off is a marker placed differently (a robot's marker set is an approximation),
/// not a wrong scale.
bool IsBadlyScaled(const std::vector<SegmentScale>& segments,
                   double typical = 0.1,
                   double single = 0.25);

/// The segments whose ratio differs from 1 by more than `tolerance` (0.1: 10 %), worst first.
std::vector<SegmentScale> BadlyScaledSegments(const std::vector<SegmentScale>& segments,
                                              double tolerance = 0.1);

}  // namespace wavefit::core
