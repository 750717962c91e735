#pragma once

// FootContactResidual: a contact point P (a sphere of radius r fixed on a foot body) at frame k,
//
//   stance:       e_k = ( sqrt(w_s) (H^T p_WP - a - o_k),  sqrt(w_g) (u . p_WP - r - g) )  3 rows
//   every frame:  e_k = sqrt(w_p) min(0, u . p_WP - r - g)                             1 row
//
// with p_WP = X_WB(f(t_k)) p_BP, u the world's unit up direction (z, or y for OpenSim's
// captures) and H (3 x 2) two unit horizontal directions. During a stance the point rests on the
// ground (height g along u, m) at an anchor a (2 horizontal coordinates, m) shared by all the
// stance's frames, a free parameter of the term, moved by o_k = H^T v (t_k - t_0) on a ground
// moving at v (a treadmill's belt; t_0 the stance's start); a free parameter of the term
// (TermParameters): the point does not slide, wherever the fit puts the footprint. At every
// other frame it may not go below the ground (a one-sided hinge). Units: metres; w relative to
// the marker residuals (weight 1 per marker and frame). Parameter blocks: the point blocks
// (function, chain) of CoefficientLayout for the functions nonzero at t_k and the chains the
// body depends on, as BodyPathResidual's, then the anchor (2, stance only) and g (1).
//
// FootContactTerm finds the feet and their contact points in the model, the stances in the
// capture (residuals/contact_schedule.h) or a schedule, estimates the ground and adds the
// residuals.

#include <ceres/cost_function.h>

#include <Eigen/Core>
#include <functional>
#include <limits>
#include <memory>
#include <string>
#include <vector>

#include "kinematics/collision_shapes.h"
#include "residuals/contact_schedule.h"
#include "residuals/frame_kinematics.h"
#include "residuals/internal/chain_columns.h"
#include "residuals/residual_term.h"

namespace wavefit::residuals {

/// A sphere on a foot that touches the ground: centre p_BP in the body frame (m), radius (m; 0
/// for a point).
struct ContactPoint {
  Eigen::Vector3d p_BP = Eigen::Vector3d::Zero();
  double radius = 0;
};

struct Foot {
  std::string link;  ///< The URDF link named for the foot (its body's link).
  int body = -1;
  std::vector<ContactPoint> points;
  std::vector<int> markers;  ///< Model markers fixed on the body (they give its stances).
};

class FootContactResidual : public ceres::CostFunction {
 public:
  enum class Kind { kStance, kAboveGround };

  /// @param anchor the stance's anchor block (2 doubles; kStance only, else null).
  /// @param anchor_offset o_k (m, kStance only).
  /// @param ground the ground height block (1 double).
  /// @param up the world's unit up direction.
  static std::unique_ptr<ceres::CostFunction> Create(const FrameKinematics* cache,
                                                     CoefficientLayout* layout,
                                                     int frame,
                                                     int body,
                                                     const ContactPoint& point,
                                                     const Eigen::Vector3d& up,
                                                     Kind kind,
                                                     double weight_xy,
                                                     double weight_z,
                                                     double* anchor,
                                                     const Eigen::Vector2d& anchor_offset,
                                                     double* ground,
                                                     std::vector<double*>* parameter_blocks);

  bool Evaluate(double const* const* parameters,
                double* residuals,
                double** jacobians) const override;

 private:
  FootContactResidual(const FrameKinematics* cache,
                      int frame,
                      int body,
                      const ContactPoint& point,
                      const Eigen::Vector3d& up,
                      Kind kind,
                      double weight_xy,
                      double weight_z);

  const FrameKinematics* cache_;
  int frame_;
  int body_;
  ContactPoint point_;
  Eigen::Matrix3d U_;  // rows: the two horizontal directions, then up
  Eigen::Vector2d anchor_offset_ = Eigen::Vector2d::Zero();
  Kind kind_;
  double sqrt_weight_xy_, sqrt_weight_z_;
  std::vector<int> dofs_;
  std::vector<internal::ChainColumns> chains_;
  int num_point_blocks_ = 0;
};

struct FootContactOptions {
  /// The URDF whose <collision> spheres on the foot links are the contact points ("": the
  /// model's own file, Model::source()); a file without them, or not a URDF: points under the
  /// foot markers (see FindFeet).
  std::string urdf_path;
  /// Links of the feet; empty: the links carrying a heel marker (a name containing "HEE" or
  /// "Heel"), else the leaf links carrying collision spheres.
  std::vector<std::string> foot_links;
  /// The world's unit up direction; zero: the world axis nearest the model's vertical on
  /// average over the clip (WorldUp).
  Eigen::Vector3d up = Eigen::Vector3d::Zero();
  /// The ground's velocity, m/s (a treadmill's belt), used when not estimated.
  Eigen::Vector3d ground_velocity = Eigen::Vector3d::Zero();
  /// Estimate it from the capture (EstimateGroundVelocity: zero overground).
  bool estimate_ground_velocity = true;
  /// Stances from this schedule (residuals/contact_schedule.h) instead of the capture.
  bool use_schedule = false;
  std::vector<ScheduledStance> schedule;
  StanceDetectionOptions detection;
  /// Ground height along `up`, m, held fixed; NaN: a parameter of the fit, starting from
  /// EstimateGroundHeight at the first solve's starting point.
  double ground_height = std::numeric_limits<double>::quiet_NaN();
  double slide_weight = 10;   ///< w_s per point and stance frame.
  double ground_weight = 10;  ///< w_g per point and stance frame.
  double floor_weight = 100;  ///< w_p per point and frame.
  /// A stance holds a point only at frames where, at the solve's start, it is within this
  /// height of the foot's lowest contact point (m): a heel lifting off in push-off keeps no
  /// anchor.
  double contact_height = 0.03;

  bool IsValid(std::string* error) const;
};

/// The feet of `model` (`foot_links`, or as FootContactOptions::foot_links says when empty):
/// contact points from the spheres among `shapes` on each foot's body,
/// else from the foot's markers (each marker projected along the body's home-pose vertical
/// to the level of its lowest marker, less 1 cm for the marker's radius and the skin).
/// @returns false with an error naming a foot link that is not in the model or has neither
/// spheres nor markers, or when no foot is found.
bool FindFeet(const kinematics::Model& model,
              const std::vector<kinematics::CollisionShape>& shapes,
              const std::vector<std::string>& foot_links,
              std::vector<Foot>* feet,
              std::string* error);

/// The world axis (+-x, +-y, +-z) nearest the mean of the root's vertical R_WR e_z over the
/// given root orientations (the model stands upright at its home pose); +z when empty.
Eigen::Vector3d WorldUp(const std::vector<Eigen::Matrix3d>& R_WR);

/// Two unit horizontal directions completing `up` (rows 0, 1) and `up` (row 2).
Eigen::Matrix3d UpFrame(const Eigen::Vector3d& up);

/// FindFeet with the shapes of options.urdf_path or the model's file (none when not a .urdf),
/// the ground's velocity (given or estimated) and each foot's stances (schedule or detection),
/// one vector per foot.
bool ResolveFootContact(const kinematics::Model& model,
                        const Observations& observations,
                        const FootContactOptions& options,
                        const Eigen::Vector3d& up,
                        std::vector<Foot>* feet,
                        Eigen::Vector3d* ground_velocity,
                        std::vector<std::vector<StanceInterval>>* stances,
                        std::string* error);

/// The lowest height (u . p - r) of a foot's contact points at a frame, given the body pose.
double LowestContactHeight(const Foot& foot, const Eigen::Isometry3d& X_WB, const Eigen::Vector3d& up);

/// A robust ground height along `up`: the 10 % quantile, over the stance frames, of each foot's
/// lowest contact height at that frame (X_WB(frame, body) the body poses of a fit to the
/// capture); a few low outliers do not set it. NaN without stance frames.
double EstimateGroundHeight(const std::vector<Foot>& feet,
                            const std::vector<std::vector<StanceInterval>>& stances,
                            const std::function<Eigen::Isometry3d(int frame, int body)>& X_WB,
                            const Eigen::Vector3d& up);

/// The frames of `stance` (those below `num_frames`) at which `point` of `foot` bears weight,
/// given the foot body's poses X_WB(frame): those where the point is within `contact_height` (m)
/// of the foot's lowest contact point along `up`, whatever the ground's height.
std::vector<int> HeldStanceFrames(const Foot& foot,
                                  const ContactPoint& point,
                                  const StanceInterval& stance,
                                  int num_frames,
                                  const std::function<Eigen::Isometry3d(int frame)>& X_WB,
                                  const Eigen::Vector3d& up,
                                  double contact_height);

/// Adds the contact residuals. Parameters (TermParameters): "foot_contact/ground_m" (constant
/// when given), "foot_contact/anchor/LINK/T/P" per stance (T its start, ms) and point P.
/// A model without feet adds nothing (with a warning).
class FootContactTerm : public ResidualTerm {
 public:
  explicit FootContactTerm(FootContactOptions options) : options_(std::move(options)) {}
  std::string name() const override { return "foot_contact"; }
  int AddTo(const TermContext& context) const override;
  const FootContactOptions& options() const { return options_; }

 private:
  FootContactOptions options_;
};

}  // namespace wavefit::residuals
