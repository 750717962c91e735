#pragma once

// A motion to replay, read from an mjlab/BeyondMimic motion.npz (core/motion_export.h): the
// joint angles and the world poses of the bodies, frame by frame.

#include <Eigen/Core>
#include <string>
#include <vector>

namespace wavefit::replay {

struct Motion {
  double fps = 0;                        ///< Frames per second; 0 when the file has no `fps`.
  int num_frames = 0;                    ///< T
  std::vector<std::string> joint_names;  ///< J
  Eigen::MatrixXd joint_pos;             ///< T x J, rad (m for a slide joint).
  std::vector<std::string> body_names;   ///< B; body 0 is the root.
  Eigen::MatrixXd body_pos;              ///< T x 3B: body b's origin in world, m, columns 3b..3b+2.
  Eigen::MatrixXd body_quat;             ///< T x 4B: body b's orientation, wxyz, columns 4b..4b+3.

  Eigen::Vector3d BodyPosition(int frame, int body) const {
    return body_pos.block<1, 3>(frame, 3 * body).transpose();
  }
  Eigen::Vector4d BodyQuaternion(int frame, int body) const {
    return body_quat.block<1, 4>(frame, 4 * body).transpose();
  }
};

/// Reads and checks motion.npz: `joint_pos` (T, J), `joint_names` (J,), `body_pos_w` (T, B, 3),
/// `body_quat_w` (T, B, 4), `body_names` (B,) are required, `fps` optional (a warning in
/// `warnings` when absent). @returns false with a one-line error naming `path` and the array:
/// a missing array, a shape that disagrees (frame counts, J, B), a non-finite value (with its
/// frame), or an unreadable file.
bool ReadMotion(const std::string& path,
                Motion* motion,
                std::vector<std::string>* warnings,
                std::string* error);

}  // namespace wavefit::replay
