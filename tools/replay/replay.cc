#include "tools/replay/replay.h"

#include <algorithm>
#include <cmath>
#include <limits>
#include <map>

#include "tools/replay/geom_lowest.h"
#include "tools/replay/robot_model.h"

namespace wavefit::replay {
namespace {

// Where each part of the motion goes in the model.
struct Mapping {
  int root_qpos = -1;            // the free joint's qpos address
  std::vector<int> joint_ids;    // per motion joint
  std::vector<int> body_ids;     // per motion body, -1 when the model has none of that name
  std::vector<int> floor_geoms;  // robot geoms that can collide with the floor
};

std::string JoinNames(const std::vector<std::string>& names) {
  std::string text;
  for (const std::string& name : names) text += (text.empty() ? "" : ", ") + name;
  return text;
}

std::string BodyName(const mjModel* m, int body) {
  const char* name = mj_id2name(m, mjOBJ_BODY, body);
  return name ? name : "body " + std::to_string(body);
}

// The free joint carrying the root: the one on the body named like the motion's body 0, else
// the first.
int FindRootJoint(const mjModel* m, const std::string& root_name) {
  int first = -1;
  for (int j = 0; j < m->njnt; ++j) {
    if (m->jnt_type[j] != mjJNT_FREE) continue;
    if (first < 0) first = j;
    if (BodyName(m, m->jnt_bodyid[j]) == root_name) return j;
  }
  return first;
}

bool MapMotion(const mjModel* m,
               int floor,
               const Motion& motion,
               Mapping* map,
               ReplayReport* report,
               std::string* error) {
  const int root = FindRootJoint(m, motion.body_names[0]);
  if (root < 0) {
    *error = "the model has no free joint to carry the root body '" + motion.body_names[0] + "'";
    return false;
  }
  map->root_qpos = m->jnt_qposadr[root];
  if (BodyName(m, m->jnt_bodyid[root]) != motion.body_names[0]) {
    report->warnings.push_back("the root body '" + motion.body_names[0] +
                               "' is placed on the free joint of '" +
                               BodyName(m, m->jnt_bodyid[root]) + "'");
  }
  std::vector<std::string> missing, wrong_type;
  for (const std::string& name : motion.joint_names) {
    const int j = mj_name2id(m, mjOBJ_JOINT, name.c_str());
    if (j < 0)
      missing.push_back(name);
    else if (m->jnt_type[j] != mjJNT_HINGE && m->jnt_type[j] != mjJNT_SLIDE)
      wrong_type.push_back(name);
    map->joint_ids.push_back(j);
  }
  if (!missing.empty()) {
    *error = std::to_string(missing.size()) + " joints the model lacks: " + JoinNames(missing);
    return false;
  }
  if (!wrong_type.empty()) {
    *error = "joints that are not hinge or slide joints in the model: " + JoinNames(wrong_type);
    return false;
  }
  std::vector<std::string> absent_bodies, unset_joints;
  for (const std::string& name : motion.body_names) {
    map->body_ids.push_back(mj_name2id(m, mjOBJ_BODY, name.c_str()));
    if (map->body_ids.back() < 0) absent_bodies.push_back(name);
  }
  if (!absent_bodies.empty())
    report->warnings.push_back("bodies not in the model (no FK comparison): " +
                               JoinNames(absent_bodies));
  for (int j = 0; j < m->njnt; ++j) {
    const bool one_dof = m->jnt_type[j] == mjJNT_HINGE || m->jnt_type[j] == mjJNT_SLIDE;
    if (one_dof &&
        std::find(map->joint_ids.begin(), map->joint_ids.end(), j) == map->joint_ids.end()) {
      const char* name = mj_id2name(m, mjOBJ_JOINT, j);
      unset_joints.push_back(name ? name : "joint " + std::to_string(j));
    }
  }
  if (!unset_joints.empty())
    report->warnings.push_back("model joints the motion does not set (held at qpos0): " +
                               JoinNames(unset_joints));
  for (int g = 0; g < m->ngeom && floor >= 0; ++g) {
    const bool collide = (m->geom_contype[g] & m->geom_conaffinity[floor]) ||
                         (m->geom_contype[floor] & m->geom_conaffinity[g]);
    if (m->geom_bodyid[g] != 0 && collide && m->geom_type[g] != mjGEOM_PLANE &&
        m->geom_type[g] != mjGEOM_HFIELD) {
      map->floor_geoms.push_back(g);
    }
  }
  return true;
}

void SetPose(const mjModel* m, const Mapping& map, const Motion& motion, int k, mjData* d) {
  mju_copy(d->qpos, m->qpos0, m->nq);
  const Eigen::Vector3d p = motion.BodyPosition(k, 0);
  const Eigen::Vector4d q = motion.BodyQuaternion(k, 0).normalized();
  for (int c = 0; c < 3; ++c) d->qpos[map.root_qpos + c] = p[c];
  for (int c = 0; c < 4; ++c) d->qpos[map.root_qpos + 3 + c] = q[c];
  for (size_t j = 0; j < map.joint_ids.size(); ++j)
    d->qpos[m->jnt_qposadr[map.joint_ids[j]]] = motion.joint_pos(k, j);
}

void AddFk(const mjModel* m,
           const mjData* d,
           const Mapping& map,
           const Motion& motion,
           int k,
           FkAgreement* fk) {
  for (size_t i = 0; i < map.body_ids.size(); ++i) {
    const int b = map.body_ids[i];
    if (b < 0) continue;
    const double e = (motion.BodyPosition(k, static_cast<int>(i)) -
                      Eigen::Map<const Eigen::Vector3d>(d->xpos + 3 * b))
                         .norm();
    FkAgreement::Body& body = fk->per_body[i];
    body.mean_m += e;
    body.max_m = std::max(body.max_m, e);
    if (e > fk->max_m || fk->worst_frame < 0) {
      fk->max_m = e;
      fk->worst_body = BodyName(m, b);
      fk->worst_frame = k;
    }
  }
}

// Per-geom state carried from one frame to the next for the slide.
struct Touch {
  bool touching = false;
  Eigen::Vector3d p_W, p_G;  // the lowest point, in world and in the geom's frame
};

void AddFloor(const mjModel* m,
              const mjData* d,
              const Mapping& map,
              int floor,
              const ReplayOptions& options,
              int k,
              std::vector<Touch>* touch,
              ReplayReport* report) {
  const Eigen::Vector3d n =
      Eigen::Map<const Eigen::Matrix<double, 3, 3, Eigen::RowMajor>>(d->geom_xmat + 9 * floor)
          .col(2);
  const Eigen::Vector3d p_floor = Eigen::Map<const Eigen::Vector3d>(d->geom_xpos + 3 * floor);
  double lowest = std::numeric_limits<double>::infinity();
  for (size_t i = 0; i < map.floor_geoms.size(); ++i) {
    const int g = map.floor_geoms[i];
    Touch now;
    if (!GeomLowestPoint(m, d, g, n, &now.p_W)) continue;
    const double height = n.dot(now.p_W - p_floor);
    lowest = std::min(lowest, height);
    const Eigen::Map<const Eigen::Vector3d> p_WG(d->geom_xpos + 3 * g);
    const Eigen::Map<const Eigen::Matrix<double, 3, 3, Eigen::RowMajor>> R_WG(d->geom_xmat + 9 * g);
    now.p_G = R_WG.transpose() * (now.p_W - p_WG);
    now.touching = height < options.contact_height_m;
    Touch& before = (*touch)[i];
    if (now.touching && before.touching) {
      // The material point that touched before, where the geom has carried it now.
      const Eigen::Vector3d moved = p_WG + R_WG * before.p_G - before.p_W;
      const double slide = (moved - n.dot(moved) * n).norm();
      ContactSlide& s = report->slide;
      ++s.samples;
      s.total_m += slide;
      if (slide > s.max_m || s.worst_frame < 0) {
        s.max_m = slide;
        s.worst_frame = k;
        s.worst_geom = GeomName(m, g);
      }
    }
    before = now;
  }
  if (std::isfinite(lowest)) report->floor.height_m.push_back(lowest);
}

void AddContacts(const mjModel* m, const mjData* d, int floor, int k, ReplayReport* report) {
  bool floor_contact = false, self_contact = false;
  for (int c = 0; c < d->ncon; ++c) {
    const mjContact& contact = d->contact[c];
    if (contact.exclude != 0) continue;
    const double depth = std::max(0.0, -contact.dist);
    if (contact.geom1 == floor || contact.geom2 == floor) {
      floor_contact = true;
      FloorPenetration& p = report->penetration;
      if (depth > p.max_m) {
        p.max_m = depth;
        p.worst_frame = k;
        p.worst_geom = GeomName(m, contact.geom1 == floor ? contact.geom2 : contact.geom1);
      }
    } else if (m->geom_bodyid[contact.geom1] != 0 && m->geom_bodyid[contact.geom2] != 0) {
      self_contact = true;
      SelfContacts& s = report->self_contacts;
      if (depth > s.max_penetration_m || s.worst_frame < 0) {
        s.max_penetration_m = depth;
        s.worst_frame = k;
        s.worst_pair = GeomName(m, contact.geom1) + " / " + GeomName(m, contact.geom2);
      }
    }
  }
  report->penetration.frames_in_contact += floor_contact;
  report->self_contacts.frames += self_contact;
}

void AddJointRanges(const mjModel* m,
                    const Mapping& map,
                    const Motion& motion,
                    const ReplayOptions& options,
                    int k,
                    std::vector<JointOutOfRange>* joints) {
  for (size_t i = 0; i < map.joint_ids.size(); ++i) {
    const int j = map.joint_ids[i];
    if (!m->jnt_limited[j]) continue;
    const double q = motion.joint_pos(k, i);
    const double excess = std::max(m->jnt_range[2 * j] - q, q - m->jnt_range[2 * j + 1]);
    if (excess <= options.range_tolerance_rad) continue;
    JointOutOfRange& out = (*joints)[i];
    ++out.frames_out;
    if (excess > out.worst_excess_rad) {
      out.worst_excess_rad = excess;
      out.worst_frame = k;
    }
  }
}

// numpy.percentile's default: linear between the order statistics around p (n - 1).
double Percentile(const std::vector<double>& sorted, double p) {
  const double at = p * (sorted.size() - 1);
  const size_t below = static_cast<size_t>(std::floor(at));
  const size_t above = std::min(below + 1, sorted.size() - 1);
  return sorted[below] + (at - below) * (sorted[above] - sorted[below]);
}

void Summarise(const Mapping& map,
               const Motion& motion,
               const ReplayOptions& options,
               ReplayReport* report) {
  FkAgreement& fk = report->fk;
  double sum = 0;
  for (size_t i = 0; i < map.body_ids.size(); ++i) {
    if (map.body_ids[i] < 0) continue;
    ++fk.bodies_compared;
    sum += fk.per_body[i].mean_m;
    fk.per_body[i].mean_m /= motion.num_frames;
  }
  fk.per_body.erase(std::remove_if(fk.per_body.begin(),
                                   fk.per_body.end(),
                                   [](const FkAgreement::Body& b) { return b.name.empty(); }),
                    fk.per_body.end());
  if (fk.bodies_compared > 0)
    fk.mean_m = sum / (static_cast<double>(fk.bodies_compared) * motion.num_frames);
  FloorClearance& floor = report->floor;
  floor.geoms = static_cast<int>(map.floor_geoms.size());
  if (!floor.height_m.empty()) {
    std::vector<double> sorted = floor.height_m;
    std::sort(sorted.begin(), sorted.end());
    floor.median_m = Percentile(sorted, 0.5);
    floor.p10_m = Percentile(sorted, 0.1);
    floor.p90_m = Percentile(sorted, 0.9);
    floor.min_m = sorted.front();
    floor.max_m = sorted.back();
    floor.frames_above = static_cast<int>(std::count_if(
        sorted.begin(), sorted.end(), [&](double h) { return h > options.float_height_m; }));
    floor.fraction_above = static_cast<double>(floor.frames_above) / sorted.size();
  }
  if (report->slide.samples > 0)
    report->slide.mean_m = report->slide.total_m / report->slide.samples;
}

}  // namespace

bool ReplayOptions::IsValid(std::string* error) const {
  if (!(contact_height_m >= 0) || !(float_height_m >= 0) || !(range_tolerance_rad >= 0)) {
    *error = "contact_height_m, float_height_m and range_tolerance_rad must be non-negative";
    return false;
  }
  return true;
}

bool Replay(const mjModel* m,
            int floor,
            const Motion& motion,
            const ReplayOptions& options,
            ReplayReport* report,
            std::string* error) {
  *report = ReplayReport();
  if (!options.IsValid(error)) return false;
  Mapping map;
  if (!MapMotion(m, floor, motion, &map, report, error)) return false;
  if (floor < 0)
    report->warnings.push_back("the model has no floor plane: no floor figures");
  else if (map.floor_geoms.empty())
    report->warnings.push_back("no robot geom can collide with the floor: no floor figures");
  report->num_frames = motion.num_frames;
  report->fps = motion.fps;
  report->fk.per_body.resize(map.body_ids.size());
  for (size_t i = 0; i < map.body_ids.size(); ++i) {
    if (map.body_ids[i] >= 0) report->fk.per_body[i].name = motion.body_names[i];
  }
  std::vector<JointOutOfRange> joints(map.joint_ids.size());
  for (size_t i = 0; i < joints.size(); ++i) {
    joints[i].name = motion.joint_names[i];
    report->joints_checked += m->jnt_limited[map.joint_ids[i]] != 0;
  }
  std::vector<Touch> touch(map.floor_geoms.size());
  MjDataPtr data(mj_makeData(m));
  mjData* d = data.get();
  for (int k = 0; k < motion.num_frames; ++k) {
    SetPose(m, map, motion, k, d);
    mj_kinematics(m, d);
    mj_collision(m, d);
    AddFk(m, d, map, motion, k, &report->fk);
    if (!map.floor_geoms.empty()) AddFloor(m, d, map, floor, options, k, &touch, report);
    AddContacts(m, d, floor, k, report);
    AddJointRanges(m, map, motion, options, k, &joints);
  }
  if (d->warning[mjWARN_CONTACTFULL].number > 0) {
    report->warnings.push_back(
        "MuJoCo's contact list overflowed in some frames: contact figures are lower bounds");
  }
  for (const JointOutOfRange& joint : joints) {
    if (joint.frames_out > 0) report->joints_out_of_range.push_back(joint);
  }
  Summarise(map, motion, options, report);
  return true;
}

}  // namespace wavefit::replay
