#pragma once

// A motion replayed on the robot's own MuJoCo model: every frame's pose is set (root from body
// 0's world pose onto the free joint, joints by name onto hinge and slide joints), MuJoCo's
// kinematics and collision detection run, and the figures below are gathered. Nothing is
// simulated: this judges the motion as a robot would have to execute it.
// Units: metres, radians (the summary and JSON in tools/replay/replay_report.h convert).

#include <mujoco/mujoco.h>

#include <string>
#include <vector>

#include "tools/replay/motion.h"

namespace wavefit::replay {

struct ReplayOptions {
  /// A geom whose lowest point is within this height of the floor touches it (for the slide).
  double contact_height_m = 0.005;
  /// A frame whose lowest point is higher than this floats.
  double float_height_m = 0.020;
  /// A joint this far past a limit is still within it (float32 storage rounds values at a limit).
  double range_tolerance_rad = 1e-6;
  bool IsValid(std::string* error) const;
};

/// |body_pos_w - MuJoCo's body origin| over frames and the bodies both name.
struct FkAgreement {
  struct Body {
    std::string name;
    double mean_m = 0, max_m = 0;
  };
  int bodies_compared = 0;
  double mean_m = 0, max_m = 0;
  std::string worst_body;
  int worst_frame = -1;
  std::vector<Body> per_body;
};

/// The robot's lowest point above the floor, per frame: the minimum over the geoms that can
/// collide with the floor of their lowest point's height (negative: below it).
struct FloorClearance {
  int geoms = 0;                 ///< Geoms taken into account; 0: no figures.
  std::vector<double> height_m;  ///< Per frame.
  double median_m = 0, p10_m = 0, p90_m = 0, min_m = 0, max_m = 0;
  int frames_above = 0;  ///< Frames higher than ReplayOptions::float_height_m.
  double fraction_above = 0;
};

/// MuJoCo's contacts between the robot and the floor geom.
struct FloorPenetration {
  int frames_in_contact = 0;  ///< Frames with at least one floor contact.
  double max_m = 0;           ///< max over contacts of -dist (0 when none penetrates).
  int worst_frame = -1;
  std::string worst_geom;
};

/// Horizontal slide of a geom's contact point between consecutive frames in which it touches
/// the floor: the material point lowest at the first frame, carried to the second by the geom's
/// motion, measured in the floor's plane.
struct ContactSlide {
  int samples = 0;  ///< (geom, consecutive frame pair) samples.
  double mean_m = 0, max_m = 0, total_m = 0;
  int worst_frame = -1;  ///< The second frame of the worst pair.
  std::string worst_geom;
};

/// Contacts MuJoCo reports between two robot geoms (its contype/conaffinity, exclude and parent
/// filters applied).
struct SelfContacts {
  int frames = 0;  ///< Frames with at least one.
  double max_penetration_m = 0;
  int worst_frame = -1;
  std::string worst_pair;  ///< "GEOM_A / GEOM_B".
};

struct JointOutOfRange {
  std::string name;
  int frames_out = 0;
  double worst_excess_rad = 0;
  int worst_frame = -1;
};

struct ReplayReport {
  int num_frames = 0;
  double fps = 0;
  FkAgreement fk;
  FloorClearance floor;
  FloorPenetration penetration;
  ContactSlide slide;
  SelfContacts self_contacts;
  std::vector<JointOutOfRange> joints_out_of_range;  ///< Only joints out of range in some frame.
  int joints_checked = 0;                            ///< Limited joints of the motion.
  std::vector<std::string>
      warnings;  ///< Bodies not in the model, model joints the motion lacks, ...
};

/// Replays `motion` on `model` (the floor is geom `floor_geom`, -1 for none). @returns false
/// with a one-line `error` when the motion names joints the model lacks (listed) or that are not
/// hinge or slide joints, or the model has no free joint for the root.
bool Replay(const mjModel* model,
            int floor_geom,
            const Motion& motion,
            const ReplayOptions& options,
            ReplayReport* report,
            std::string* error);

}  // namespace wavefit::replay
