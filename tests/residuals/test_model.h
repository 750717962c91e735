#pragma once

// A small branched model for residual and solver tests: a floating root with two revolute
// joints in series (an "arm") and a prismatic joint and a revolute joint on another branch,
// with markers on every body. Built from URDF text, so the tests need no data files.

#include <string>

#include "kinematics/model.h"
#include "kinematics/urdf_loader.h"

namespace wavefit::testing {

inline const char* kTestUrdf = R"(<?xml version="1.0"?>
<robot name="test_tree">
  <link name="root"/>
  <link name="upper"/>
  <link name="lower"/>
  <link name="slider"/>
  <link name="tip"/>
  <joint name="shoulder" type="revolute">
    <parent link="root"/><child link="upper"/>
    <origin xyz="0.1 0.2 0.3" rpy="0.1 -0.2 0.3"/><axis xyz="0 0 1"/>
    <limit lower="-2" upper="2" effort="10" velocity="5"/>
  </joint>
  <joint name="elbow" type="revolute">
    <parent link="upper"/><child link="lower"/>
    <origin xyz="0 0 -0.3" rpy="0 0 0"/><axis xyz="0 -1 1"/>
    <limit lower="-2.5" upper="0.5" effort="10" velocity="5"/>
  </joint>
  <joint name="slide" type="prismatic">
    <parent link="root"/><child link="slider"/>
    <origin xyz="-0.1 0 -0.2" rpy="0 0.5 0"/><axis xyz="1 0 0"/>
    <limit lower="-0.2" upper="0.2" effort="10" velocity="1"/>
  </joint>
  <joint name="wrist" type="continuous">
    <parent link="slider"/><child link="tip"/>
    <origin xyz="0 0.1 -0.1" rpy="0 0 0"/><axis xyz="1 0 0"/>
  </joint>
</robot>
)";

/// Loads kTestUrdf and puts markers on every body (3 on the root, 2 on each other body).
inline bool MakeTestModel(kinematics::Model* model, std::string* error) {
  if (!kinematics::LoadUrdfString(kTestUrdf, "test_tree.urdf", kinematics::UrdfOptions(), model, error,
                                  nullptr)) {
    return false;
  }
  struct M {
    const char* name;
    const char* link;
    double x, y, z;
  };
  const M markers[] = {{"R1", "root", 0.1, 0, 0},     {"R2", "root", 0, 0.15, 0},   {"R3", "root", 0, 0, 0.12},
                       {"U1", "upper", 0.05, 0, -0.1}, {"U2", "upper", 0, 0.04, -0.2},
                       {"L1", "lower", 0.03, 0, -0.1}, {"L2", "lower", 0, -0.05, -0.25},
                       {"S1", "slider", 0.02, 0.03, 0}, {"S2", "slider", -0.04, 0, 0.05},
                       {"T1", "tip", 0, 0.05, 0.01},   {"T2", "tip", 0.02, 0, -0.06}};
  for (const M& m : markers) {
    if (!kinematics::AddMarker(m.name, m.link, Eigen::Vector3d(m.x, m.y, m.z), 1.0, model, error)) return false;
  }
  return true;
}

}  // namespace wavefit::testing
