#pragma once

// A hand-made two-legged robot and a six-frame motion on it whose replay figures are worked out
// by hand below: a free base with a box torso (half size 0.1 m), two legs hanging from hips at
// (0, +-0.1, -0.1) m in the base, each a hinge about x (ranges [-1, 1] and [-0.5, 0.5] rad)
// carrying a sphere foot (radius 0.05 m) 0.5 m below the hip, and a floor plane at z = 0.

#include <Eigen/Geometry>
#include <cmath>
#include <fstream>
#include <string>
#include <vector>

#include "core/io/npz_writer.h"

namespace wavefit::testing {

constexpr double kLeg = 0.5, kFoot = 0.05;

/// The MJCF text; `extra_compiler` goes into its <compiler> element (without autolimits there,
/// the pre-pass must set it for the ranges to hold).
inline std::string BipedMjcf(const std::string& extra_compiler = "") {
  return "<mujoco model=\"biped\">\n  <compiler angle=\"radian\" " + extra_compiler + "/>\n" +
         R"(  <worldbody>
    <geom name="floor" type="plane" size="5 5 0.1"/>
    <body name="base" pos="0 0 1">
      <freejoint name="root"/>
      <geom name="torso" type="box" size="0.1 0.1 0.1"/>
      <body name="leg_l" pos="0 0.1 -0.1">
        <joint name="hip_roll_l" type="hinge" axis="1 0 0" range="-1 1"/>
        <geom name="foot_l" type="sphere" size="0.05" pos="0 0 -0.5"/>
      </body>
      <body name="leg_r" pos="0 -0.1 -0.1">
        <joint name="hip_roll_r" type="hinge" axis="1 0 0" range="-0.5 0.5"/>
        <geom name="foot_r" type="sphere" size="0.05" pos="0 0 -0.5"/>
      </body>
    </body>
  </worldbody>
</mujoco>
)";
}

/// One frame of the motion: base position and yaw, the two hip angles.
struct BipedFrame {
  Eigen::Vector3d p;
  double yaw, hip_l, hip_r;
};

/// Frame 0-1 stand 1 mm above the floor, sliding 2 cm in x; frame 2 sinks 10 mm into it; frame 3
/// floats 50 mm; in frame 4 the left foot swings into the right one; in frame 5 the base turns by
/// 90 deg and both hips are past their limits (by 0.3 and 0.2 rad).
inline std::vector<BipedFrame> BipedFrames() {
  const double stand = 0.1 + kLeg + kFoot;
  return {{{0, 0, stand + 0.001}, 0, 0, 0},
          {{0.02, 0, stand + 0.001}, 0, 0, 0},
          {{0.02, 0, stand - 0.010}, 0, 0, 0},
          {{0.02, 0, stand + 0.050}, 0, 0, 0},
          {{0.02, 0, stand + 0.050}, 0, std::asin(-0.2 / kLeg), 0},
          {{0.02, 0, stand + 0.050}, M_PI / 2, 1.3, -0.7}};
}

/// Foot centre in world: hip (0, +-0.1, -0.1) in the base, then 0.5 m down the rotated leg.
inline Eigen::Vector3d FootCentre(const BipedFrame& f, bool left) {
  const Eigen::Matrix3d R = Eigen::AngleAxisd(f.yaw, Eigen::Vector3d::UnitZ()).toRotationMatrix();
  const double angle = left ? f.hip_l : f.hip_r;
  return f.p + R * Eigen::Vector3d(0,
                                   (left ? 0.1 : -0.1) + kLeg * std::sin(angle),
                                   -0.1 - kLeg * std::cos(angle));
}

/// The arrays of motion.npz for the frames; the right leg's body position is off by 3 mm in x in
/// frame 1, and a body "ghost" the model lacks is included.
inline std::vector<io::NpyArray> BipedMotionArrays() {
  const std::vector<BipedFrame> frames = BipedFrames();
  const std::int64_t T = frames.size(), B = 4;
  std::vector<double> joint_pos, body_pos, body_quat;
  for (std::int64_t k = 0; k < T; ++k) {
    const BipedFrame& f = frames[k];
    joint_pos.insert(joint_pos.end(), {f.hip_l, f.hip_r});
    const Eigen::Quaterniond q(Eigen::AngleAxisd(f.yaw, Eigen::Vector3d::UnitZ()));
    const Eigen::Vector3d positions[] = {
        f.p,
        f.p + q * Eigen::Vector3d(0, 0.1, -0.1),
        f.p + q * Eigen::Vector3d(0, -0.1, -0.1) + Eigen::Vector3d(k == 1 ? 0.003 : 0, 0, 0),
        Eigen::Vector3d(5, 5, 5)};
    for (const Eigen::Vector3d& p : positions) {
      body_pos.insert(body_pos.end(), {p.x(), p.y(), p.z()});
      body_quat.insert(body_quat.end(), {q.w(), q.x(), q.y(), q.z()});
    }
  }
  return {io::NpyInt64("fps", {1}, {10}),
          io::NpyFloat32("joint_pos", {T, 2}, joint_pos),
          io::NpyFloat64("body_pos_w", {T, B, 3}, body_pos),
          io::NpyFloat64("body_quat_w", {T, B, 4}, body_quat),
          io::NpyUnicode("joint_names", {"hip_roll_l", "hip_roll_r"}),
          io::NpyUnicode("body_names", {"base", "leg_l", "leg_r", "ghost"})};
}

inline void WriteText(const std::string& path, const std::string& text) {
  std::ofstream(path, std::ios::binary) << text;
}

}  // namespace wavefit::testing
