#include "tools/replay/geom_lowest.h"

#include <cmath>
#include <limits>

namespace wavefit::replay {

bool GeomLowestPoint(const mjModel* model,
                     const mjData* data,
                     int geom,
                     const Eigen::Vector3d& n,
                     Eigen::Vector3d* p_W) {
  const Eigen::Map<const Eigen::Vector3d> p_WG(data->geom_xpos + 3 * geom);
  const Eigen::Map<const Eigen::Matrix<double, 3, 3, Eigen::RowMajor>> R_WG(data->geom_xmat +
                                                                            9 * geom);
  const mjtNum* size = model->geom_size + 3 * geom;
  const Eigen::Vector3d n_G = R_WG.transpose() * n;  // the normal in the geom's frame
  Eigen::Vector3d p_G = Eigen::Vector3d::Zero();     // the lowest point in the geom's frame
  // Capsules and cylinders lie along the geom's z axis: their lower end is on the side n points to.
  const double end = n_G.z() > 0 ? -size[1] : size[1];
  switch (model->geom_type[geom]) {
    case mjGEOM_SPHERE:
      p_G = -size[0] * n_G;
      break;
    case mjGEOM_CAPSULE:
      p_G = Eigen::Vector3d(0, 0, end) - size[0] * n_G;
      break;
    case mjGEOM_CYLINDER: {
      // The rim of the lower disc, towards the normal's component in the disc's plane.
      const Eigen::Vector2d across(n_G.x(), n_G.y());
      const double norm = across.norm();
      p_G = Eigen::Vector3d(0, 0, end);
      if (norm > 1e-12) p_G.head<2>() = -size[0] * across / norm;
      break;
    }
    case mjGEOM_BOX:
      for (int i = 0; i < 3; ++i) p_G[i] = n_G[i] > 0 ? -size[i] : size[i];
      break;
    case mjGEOM_ELLIPSOID: {
      // Support point of the ellipsoid x^T S^-2 x = 1 in direction -n: -S^2 n / |S n|.
      const Eigen::Vector3d s(size[0], size[1], size[2]);
      const double scale = s.cwiseProduct(n_G).norm();
      if (scale > 0) p_G = -s.cwiseProduct(s).cwiseProduct(n_G) / scale;
      break;
    }
    case mjGEOM_MESH: {
      const int mesh = model->geom_dataid[geom];
      if (mesh < 0 || model->mesh_vertnum[mesh] == 0) return false;
      double lowest = std::numeric_limits<double>::infinity();
      const float* vertices = model->mesh_vert + 3 * model->mesh_vertadr[mesh];
      for (int v = 0; v < model->mesh_vertnum[mesh]; ++v) {
        const Eigen::Vector3d vertex(vertices[3 * v], vertices[3 * v + 1], vertices[3 * v + 2]);
        if (n_G.dot(vertex) < lowest) {
          lowest = n_G.dot(vertex);
          p_G = vertex;
        }
      }
      break;
    }
    default:
      return false;
  }
  *p_W = p_WG + R_WG * p_G;
  return true;
}

}  // namespace wavefit::replay
