#pragma once

// The lowest point of a MuJoCo geom with respect to a plane: the point of the geom farthest
// along -n, for the floor's unit normal n, from the geom's world pose (after mj_kinematics).

#include <mujoco/mujoco.h>

#include <Eigen/Core>

namespace wavefit::replay {

/// Sets `p_W` to the point of geom `geom` that is lowest along `n` (unit, world frame), exact for
/// spheres, capsules, cylinders, boxes, ellipsoids and meshes (over their vertices). @returns
/// false for planes and height fields, which have no lowest point.
bool GeomLowestPoint(const mjModel* model,
                     const mjData* data,
                     int geom,
                     const Eigen::Vector3d& n,
                     Eigen::Vector3d* p_W);

}  // namespace wavefit::replay
