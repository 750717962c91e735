#include "residuals/foot_contact.h"

#include <glog/logging.h>

#include <algorithm>
#include <cmath>
#include <cstdio>

#include "kinematics/forward_kinematics.h"

namespace wavefit::residuals {
namespace {

bool EndsWith(const std::string& s, const std::string& suffix) {
  return s.size() >= suffix.size() && s.compare(s.size() - suffix.size(), suffix.size(), suffix) == 0;
}

double Quantile(std::vector<double> values, double q) {
  if (values.empty()) return std::numeric_limits<double>::quiet_NaN();
  const size_t k = static_cast<size_t>(q * (values.size() - 1));
  std::nth_element(values.begin(), values.begin() + k, values.end());
  return values[k];
}

}  // namespace

FootContactResidual::FootContactResidual(const FrameKinematics* cache,
                                         int frame,
                                         int body,
                                         const ContactPoint& point,
                                         const Eigen::Vector3d& up,
                                         Kind kind,
                                         double weight_xy,
                                         double weight_z)
    : cache_(cache),
      frame_(frame),
      body_(body),
      point_(point),
      U_(UpFrame(up)),
      kind_(kind),
      sqrt_weight_xy_(std::sqrt(weight_xy)),
      sqrt_weight_z_(std::sqrt(weight_z)) {
  dofs_ = kinematics::BodyDofs(cache->model(), body);
  chains_ = internal::ChainColumnsOf(cache->layout(), dofs_);
  set_num_residuals(kind == Kind::kStance ? 3 : 1);
  std::vector<int32_t>* sizes = mutable_parameter_block_sizes();
  internal::AddPointBlockSizes(cache->basis(frame), cache->layout(), chains_, sizes);
  num_point_blocks_ = static_cast<int>(sizes->size());
  if (kind == Kind::kStance) sizes->push_back(2);
  sizes->push_back(1);
}

std::unique_ptr<ceres::CostFunction> FootContactResidual::Create(
    const FrameKinematics* cache,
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
    std::vector<double*>* parameter_blocks) {
  CHECK(ground != nullptr) << "FootContactResidual needs the ground block";
  CHECK(kind != Kind::kStance || anchor != nullptr) << "a stance residual needs its anchor";
  std::unique_ptr<FootContactResidual> residual(
      new FootContactResidual(cache, frame, body, point, up, kind, weight_xy, weight_z));
  residual->anchor_offset_ = anchor_offset;
  internal::PointBlocks(cache->basis(frame), residual->chains_, layout, parameter_blocks);
  if (kind == Kind::kStance) parameter_blocks->push_back(anchor);
  parameter_blocks->push_back(ground);
  return residual;
}

bool FootContactResidual::Evaluate(double const* const* parameters,
                                   double* residuals,
                                   double** jacobians) const {
  const kinematics::ModelData& data = cache_->data(frame_);
  const Eigen::Vector3d p_WP = data.X_WB[body_] * point_.p_BP;
  const Eigen::Vector3d p_U = U_ * p_WP;  // horizontal, horizontal, up
  const double g = parameters[num_point_blocks_ + (kind_ == Kind::kStance ? 1 : 0)][0];
  const double height = p_U.z() - point_.radius - g;
  const bool below = height < 0;
  if (kind_ == Kind::kStance) {
    const double* a = parameters[num_point_blocks_];
    residuals[0] = sqrt_weight_xy_ * (p_U.x() - a[0] - anchor_offset_.x());
    residuals[1] = sqrt_weight_xy_ * (p_U.y() - a[1] - anchor_offset_.y());
    residuals[2] = sqrt_weight_z_ * height;
  } else {
    residuals[0] = below ? sqrt_weight_z_ * height : 0.0;
  }
  if (jacobians == nullptr) return true;
  const int rows = num_residuals();
  const bool need_points =
      std::any_of(jacobians, jacobians + num_point_blocks_, [](double* j) { return j != nullptr; });
  if (need_points) {
    Eigen::Matrix<double, 3, Eigen::Dynamic> J_pWP_q;
    kinematics::PointJacobian(cache_->model(), data, cache_->q(frame_), p_WP, dofs_, &J_pWP_q);
    const Eigen::MatrixXd J_pU_q = U_ * J_pWP_q;
    Eigen::MatrixXd J_e_q(rows, J_pU_q.cols());
    if (kind_ == Kind::kStance) {
      J_e_q.topRows(2) = sqrt_weight_xy_ * J_pU_q.topRows(2);
      J_e_q.row(2) = sqrt_weight_z_ * J_pU_q.row(2);
    } else {
      J_e_q.row(0) = below ? Eigen::RowVectorXd(sqrt_weight_z_ * J_pU_q.row(2))
                           : Eigen::RowVectorXd::Zero(J_pU_q.cols());
    }
    internal::FillBlockJacobians(cache_->basis(frame_), chains_, J_e_q, jacobians);
  }
  if (kind_ == Kind::kStance) {
    if (double* J_a = jacobians[num_point_blocks_]) {  // 3 x 2, row-major
      std::fill(J_a, J_a + 6, 0.0);
      J_a[0] = -sqrt_weight_xy_;
      J_a[3] = -sqrt_weight_xy_;
    }
    if (double* J_g = jacobians[num_point_blocks_ + 1]) {  // 3 x 1
      J_g[0] = 0;
      J_g[1] = 0;
      J_g[2] = -sqrt_weight_z_;
    }
  } else if (double* J_g = jacobians[num_point_blocks_]) {
    J_g[0] = below ? -sqrt_weight_z_ : 0.0;
  }
  return true;
}

bool FootContactOptions::IsValid(std::string* error) const {
  for (double w : {slide_weight, ground_weight, floor_weight}) {
    if (!(w >= 0) || !std::isfinite(w)) {
      *error = "the slide, ground and floor weights must be >= 0";
      return false;
    }
  }
  if (!(contact_height > 0) || !std::isfinite(contact_height)) {
    *error = "contact_height must be > 0";
    return false;
  }
  if (!std::isnan(ground_height) && !std::isfinite(ground_height)) {
    *error = "ground_height must be finite (or NaN: estimated)";
    return false;
  }
  return detection.IsValid(error);
}

Eigen::Vector3d WorldUp(const std::vector<Eigen::Matrix3d>& R_WR) {
  Eigen::Vector3d mean = Eigen::Vector3d::Zero();
  for (const Eigen::Matrix3d& R : R_WR) mean += R.col(2);
  if (R_WR.empty() || !mean.allFinite() || mean.norm() == 0) return Eigen::Vector3d::UnitZ();
  int axis = 0;
  mean.cwiseAbs().maxCoeff(&axis);
  Eigen::Vector3d up = Eigen::Vector3d::Zero();
  up[axis] = mean[axis] > 0 ? 1 : -1;
  return up;
}

Eigen::Matrix3d UpFrame(const Eigen::Vector3d& up) {
  const Eigen::Vector3d u = up.normalized();
  // Any horizontal pair will do: start from the world axis least aligned with up.
  int axis = 0;
  u.cwiseAbs().minCoeff(&axis);
  const Eigen::Vector3d h1 = u.cross(Eigen::Vector3d::Unit(axis)).normalized();
  const Eigen::Vector3d h2 = u.cross(h1);
  Eigen::Matrix3d U;
  U.row(0) = h1.transpose();
  U.row(1) = h2.transpose();
  U.row(2) = u.transpose();
  return U;
}

bool ResolveFootContact(const kinematics::Model& model,
                        const Observations& observations,
                        const FootContactOptions& options,
                        const Eigen::Vector3d& up,
                        std::vector<Foot>* feet,
                        Eigen::Vector3d* ground_velocity,
                        std::vector<std::vector<StanceInterval>>* stances,
                        std::string* error) {
  std::vector<kinematics::CollisionShape> shapes;
  const std::string& path = options.urdf_path.empty() ? model.source() : options.urdf_path;
  if (EndsWith(path, ".urdf") && !kinematics::LoadCollisionShapes(path, model, &shapes, error)) {
    return false;
  }
  if (!FindFeet(model, shapes, options.foot_links, feet, error)) return false;
  *ground_velocity = options.ground_velocity;
  if (options.estimate_ground_velocity) {
    std::vector<int> markers;
    for (const Foot& foot : *feet) markers.insert(markers.end(), foot.markers.begin(), foot.markers.end());
    *ground_velocity = EstimateGroundVelocity(observations, markers, up, options.detection);
  }
  stances->clear();
  for (const Foot& foot : *feet) {
    stances->push_back(options.use_schedule
                           ? ScheduledIntervals(options.schedule, foot.link, observations.times)
                           : DetectStances(observations, foot.markers, up, *ground_velocity, options.detection));
  }
  return true;
}

double LowestContactHeight(const Foot& foot, const Eigen::Isometry3d& X_WB, const Eigen::Vector3d& up) {
  double lowest = std::numeric_limits<double>::infinity();
  for (const ContactPoint& point : foot.points)
    lowest = std::min(lowest, up.dot(X_WB * point.p_BP) - point.radius);
  return lowest;
}

double EstimateGroundHeight(const std::vector<Foot>& feet,
                            const std::vector<std::vector<StanceInterval>>& stances,
                            const std::function<Eigen::Isometry3d(int frame, int body)>& X_WB,
                            const Eigen::Vector3d& up) {
  std::vector<double> heights;
  for (size_t f = 0; f < feet.size(); ++f) {
    for (const StanceInterval& stance : stances[f]) {
      for (int k = stance.first; k <= stance.last; ++k)
        heights.push_back(LowestContactHeight(feet[f], X_WB(k, feet[f].body), up));
    }
  }
  return Quantile(heights, 0.1);
}

std::vector<int> HeldStanceFrames(const Foot& foot,
                                  const ContactPoint& point,
                                  const StanceInterval& stance,
                                  int num_frames,
                                  const std::function<Eigen::Isometry3d(int frame)>& X_WB,
                                  const Eigen::Vector3d& up,
                                  double contact_height) {
  // Relative to the foot's own lowest point, not to the ground: which points bear the weight is
  // a matter of the foot's tilt (a heel lifting in push-off), which even a coarse starting point
  // gets about right, while the foot's height above the ground estimate can be centimetres off
  // there (a capped coarse round on a badly started window), and a stance holding no frames
  // leaves the foot free to slide in that solve and in every round the fit may keep from it.
  std::vector<int> held;
  for (int k = stance.first; k <= stance.last && k < num_frames; ++k) {
    const Eigen::Isometry3d X = X_WB(k);
    const double height = up.dot(X * point.p_BP) - point.radius - LowestContactHeight(foot, X, up);
    if (height <= contact_height) held.push_back(k);
  }
  return held;
}

namespace {

using BodyPoses = std::vector<std::vector<Eigen::Isometry3d>>;  // [frame][body]

// Every body's pose per frame at the solve's starting point (the layout holds it before the
// first evaluation), and the root's orientation R_WR per frame.
void StartingBodyPoses(const TermContext& context, BodyPoses* X_WB, std::vector<Eigen::Matrix3d>* R_WR) {
  const kinematics::Model& model = *context.model;
  const int frames = context.kinematics->num_frames();
  X_WB->assign(frames, {});
  R_WR->assign(frames, Eigen::Matrix3d::Identity());
  kinematics::ModelData data(model);
  Eigen::VectorXd q;
  for (int k = 0; k < frames; ++k) {
    const FrameBasis& basis = context.kinematics->basis(k);
    context.layout->Combine(basis.functions, basis.values, &q);
    kinematics::ForwardKinematics(model, q, &data);
    (*X_WB)[k] = data.X_WB;
    (*R_WR)[k] = data.X_WB[0].linear();
  }
}

// The ground plane's height block: one plane for the whole clip, as the stances agree on it and
// the markers place it. Held constant at the options' height when they give one.
double* AddGroundBlock(const TermContext& context,
                       const FootContactOptions& options,
                       const std::vector<Foot>& feet,
                       const std::vector<std::vector<StanceInterval>>& stances,
                       const BodyPoses& X_WB,
                       const Eigen::Vector3d& up) {
  const bool given = !std::isnan(options.ground_height);
  double ground_height = options.ground_height;
  if (!given) {
    ground_height = EstimateGroundHeight(
        feet, stances, [&](int frame, int body) { return X_WB[frame][body]; }, up);
    if (std::isnan(ground_height)) ground_height = 0;
  }
  double* ground = context.AddParameterBlock("foot_contact/ground_m", {ground_height});
  CHECK(ground != nullptr);
  if (given) {
    *ground = options.ground_height;
    context.problem->SetParameterBlockConstant(ground);
  }
  return ground;
}

// Where the ground has carried a point since the stance began (a treadmill belt), in the
// up frame's horizontal plane.
struct GroundMotion {
  Eigen::Matrix3d U;  // world to up frame
  Eigen::Vector3d velocity;
  Eigen::Vector2d Offset(const std::vector<double>& times, const StanceInterval& stance, int k) const {
    return (U * velocity).head<2>() * (times[k] - times[stance.first]);
  }
};

// Point `p` of `foot` held in one stance: an anchor block (its mean horizontal position over the
// held frames) and one stance residual per held frame. @returns the residuals added.
int AddStanceResiduals(const TermContext& context,
                       const FootContactOptions& options,
                       const Foot& foot,
                       size_t p,
                       const StanceInterval& stance,
                       const BodyPoses& X_WB,
                       const GroundMotion& motion,
                       const Eigen::Vector3d& up,
                       double* ground,
                       std::vector<double*>* blocks) {
  const ContactPoint& point = foot.points[p];
  const int frames = context.kinematics->num_frames();
  const std::vector<double>& times = context.observations->times;
  const std::vector<int> held = HeldStanceFrames(
      foot, point, stance, frames, [&](int k) { return X_WB[k][foot.body]; }, up, options.contact_height);
  Eigen::Vector2d sum = Eigen::Vector2d::Zero();
  for (int k : held) {
    sum += (motion.U * (X_WB[k][foot.body] * point.p_BP)).head<2>() - motion.Offset(times, stance, k);
  }
  VLOG(2) << "foot_contact: " << foot.link << " point " << p << ", stance frames " << stance.first << "-"
          << stance.last << ": " << held.size() << " held, ground " << *ground << " m";
  if (held.empty() || (options.slide_weight == 0 && options.ground_weight == 0)) return 0;
  char name[160];
  std::snprintf(name,
                sizeof(name),
                "foot_contact/anchor/%s/%.0f/%zu",
                foot.link.c_str(),
                1000 * times[stance.first],
                p);
  const Eigen::Vector2d mean = sum / static_cast<double>(held.size());
  double* anchor = context.AddParameterBlock(name, {mean.x(), mean.y()});
  CHECK(anchor != nullptr) << name;
  for (int k : held) {
    auto cost = FootContactResidual::Create(context.kinematics,
                                            context.layout,
                                            k,
                                            foot.body,
                                            point,
                                            up,
                                            FootContactResidual::Kind::kStance,
                                            options.slide_weight,
                                            options.ground_weight,
                                            anchor,
                                            motion.Offset(times, stance, k),
                                            ground,
                                            blocks);
    context.problem->AddResidualBlock(cost.release(), nullptr, *blocks);
  }
  return static_cast<int>(held.size());
}

// The point kept above the ground in every frame. @returns the residuals added.
int AddAboveGroundResiduals(const TermContext& context,
                            const FootContactOptions& options,
                            const Foot& foot,
                            const ContactPoint& point,
                            const Eigen::Vector3d& up,
                            double* ground,
                            std::vector<double*>* blocks) {
  const int frames = context.kinematics->num_frames();
  for (int k = 0; k < frames; ++k) {
    auto cost = FootContactResidual::Create(context.kinematics,
                                            context.layout,
                                            k,
                                            foot.body,
                                            point,
                                            up,
                                            FootContactResidual::Kind::kAboveGround,
                                            0,
                                            options.floor_weight,
                                            nullptr,
                                            Eigen::Vector2d::Zero(),
                                            ground,
                                            blocks);
    context.problem->AddResidualBlock(cost.release(), nullptr, *blocks);
  }
  return frames;
}

}  // namespace

int FootContactTerm::AddTo(const TermContext& context) const {
  BodyPoses X_WB;
  std::vector<Eigen::Matrix3d> R_WR;
  StartingBodyPoses(context, &X_WB, &R_WR);
  const Eigen::Vector3d up = options_.up.norm() > 0 ? options_.up.normalized() : WorldUp(R_WR);
  std::vector<Foot> feet;
  GroundMotion motion;
  motion.U = UpFrame(up);
  std::vector<std::vector<StanceInterval>> stances;
  std::string error;
  if (!ResolveFootContact(
          *context.model, *context.observations, options_, up, &feet, &motion.velocity, &stances, &error)) {
    LOG(WARNING) << "foot_contact: " << error << "; the term adds nothing";
    return 0;
  }
  double* ground = AddGroundBlock(context, options_, feet, stances, X_WB, up);
  int added = 0;
  std::vector<double*> blocks;
  for (size_t f = 0; f < feet.size(); ++f) {
    for (size_t p = 0; p < feet[f].points.size(); ++p) {
      for (const StanceInterval& stance : stances[f]) {
        added += AddStanceResiduals(context, options_, feet[f], p, stance, X_WB, motion, up, ground, &blocks);
      }
      if (options_.floor_weight == 0) continue;
      added += AddAboveGroundResiduals(context, options_, feet[f], feet[f].points[p], up, ground, &blocks);
    }
  }
  return added;
}

}  // namespace wavefit::residuals
