#pragma once

// Write access to Model for the loaders in kinematics/ (URDF, marker sets, scaling). Not part of
// the public API.

#include <string>

#include "kinematics/model.h"

namespace wavefit::kinematics::internal {

struct ModelAccess {
  static std::string& name(Model* m) { return m->name_; }
  static std::string& source(Model* m) { return m->source_; }
  static std::vector<Body>& bodies(Model* m) { return m->bodies_; }
  static std::vector<Joint>& joints(Model* m) { return m->joints_; }
  static std::unordered_map<std::string, LinkFrame>& links(Model* m) { return m->links_; }
  static std::vector<Eigen::Vector3d>& p_PC_file(Model* m) { return m->p_PC_file_; }
  static std::unordered_map<std::string, Eigen::Vector3d>& p_BL_file(Model* m) {
    return m->p_BL_file_;
  }
  static double& total_mass(Model* m) { return m->total_mass_; }
  static std::vector<Marker>& markers(Model* m) { return m->markers_; }
  static std::vector<Eigen::Vector3d>& p_BM_file(Model* m) { return m->p_BM_file_; }
  static bool& has_mass(Model* m) { return m->has_mass_; }

  /// After bodies, joints (with file geometry in X_PC and p_PC_file) and links are filled in
  /// (bodies in depth-first order, body j + 1 the child of joint j): derives names, indices,
  /// depths, chains, home poses and twists. Scales reset to 1.
  static void Finalize(Model* m);

  /// Sets the scale of every body's geometry (relative to the file) and recomputes the scaled
  /// origins, link frames, marker offsets, home poses and twists.
  static void SetBodyScales(const std::vector<double>& scales, Model* m);

  /// Adds a marker already expressed in its body (file geometry, unscaled).
  static void AddMarkerInBody(
      const std::string& name, int body, const Eigen::Vector3d& p_BM_file, double weight, Model* m);
};

}  // namespace wavefit::kinematics::internal
