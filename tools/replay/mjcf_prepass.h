#pragma once

// The text pre-pass that lets MuJoCo 2.2 (Debian 12's) load an MJCF written for a newer
// MuJoCo and shipped without its meshes:
//
// - joint attributes 2.2 does not know (actuatorfrcrange, actuatorfrclimited, actuatorgravcomp:
//   actuator-force limits and gravity compensation, which a kinematic replay does not use) are
//   dropped;
// - mesh assets whose files are absent are dropped, and with them the geoms that use them
//   (visual meshes, in the files we replay on; collision primitives stay);
// - compiler autolimits="true" is set unless the file says otherwise, as MuJoCo 2.3+ assumes,
//   so that a `range` alone limits a joint;
// - asset directories and include files are made absolute, since the rewritten text is loaded
//   from a temporary file elsewhere;
// - a floor plane (z = 0, colliding with everything) is added to the worldbody when it has no
//   plane, so that floor contacts can be computed.
//
// Everything else is left byte for byte, so MuJoCo's line numbers still point into the original.
// Included files are not rewritten.

#include <string>
#include <vector>

namespace wavefit::replay {

struct MjcfPrepass {
  std::string xml;                              ///< The rewritten text.
  std::vector<std::string> dropped_attributes;  ///< "joint actuatorfrcrange (29)", one per name.
  std::vector<std::string> dropped_meshes;      ///< Mesh asset names.
  std::vector<std::string> dropped_geoms;       ///< Geom names, or "BODY/MESH" for unnamed ones.
  bool autolimits_set = false;
  bool floor_added = false;

  /// One line per kind of change, for warnings ("dropped 35 mesh assets whose files are absent:
  /// pelvis, ..."); empty when nothing was changed that a user should know of.
  std::vector<std::string> Warnings() const;
};

/// Rewrites the MJCF text `xml` read from `path` (whose directory resolves relative asset
/// paths). @returns false with a one-line `error` ("line 12: ...") when the text is not XML
/// enough to rewrite or has no <mujoco> root.
bool PrepareMjcf(const std::string& path,
                 const std::string& xml,
                 MjcfPrepass* result,
                 std::string* error);

}  // namespace wavefit::replay
