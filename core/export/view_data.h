#pragma once

// What the page written by `wavefit view` shows of one or more fits, as JSON: per displayed frame
// the pose of every body (forward kinematics of the fitted trajectory), the measured markers
// (null while occluded), the fitted markers and their errors; the model's drawable geometry
// (bone segments between joint origins, URDF collision primitives); joint limit violations as
// timeline events; and report.json's summary and event sections as the fit wrote them.
//
// Layout of the JSON (metres, seconds, quaternions x y z w; flat arrays are frame-major and hold
// integers: lengths in steps of "length_step_m", quaternion components in steps of "unit_step"):
//   {"version": 1, "length_step_m": 1e-4, "unit_step": 1e-5, "fits": [{
//      "label", "rate_hz", "times": [F],
//      "bodies": [{"name", "parent", "joint", "bones": [{"a": [3], "b": [3], "radius"}],
//                  "shapes": [{"type", "link", "xyz": [3], "quat": [4], "size"|"radius"+"length"}]}],
//      "markers": [{"name", "body", "link"}],
//      "poses": [F * bodies * 7], "measured": [F * markers * 3, null in gaps],
//      "fitted": [F * markers * 3], "errors": [F * markers, null in gaps], "frame_rms": [F],
//      "limit_events": [{"kind", "label", "start_s", "end_s", "worst"}],
//      "report": {summary fields and "events", "data_quality", "contacts", "limits" if present}}]}

#include <string>
#include <vector>

#include "core/fit/observations.h"
#include "core/fit/trajectory.h"
#include "core/io/marker_data.h"
#include "kinematics/collision_shapes.h"
#include "kinematics/model.h"

namespace wavefit::core {

/// One fit to show. The pointers are borrowed for the call.
struct ViewFit {
  std::string label;  ///< e.g. the fit's method or folder name.
  const kinematics::Model* model = nullptr;
  std::vector<kinematics::CollisionShape> shapes;
  const Observations* observations = nullptr;  ///< The measured markers the fit was made on.
  const Trajectory* trajectory = nullptr;      ///< The fit (coefficients.json).
  std::string report_json;                     ///< report.json's text ("" if none).
};

struct ViewDataOptions {
  /// Frames per second shown: every k-th capture frame with k = round(capture rate / rate) (at
  /// least 1); 0: every capture frame.
  double rate = 0;
  /// Radius of the drawn bones, m.
  double bone_radius = 0.025;

  bool IsValid(std::string* error) const;
};

/// Checks that a fit folder belongs to `model`: the trajectory's DOFs are the model's, and the
/// fitted markers the fit wrote (markers_fit.trc) are the model's markers, where forward
/// kinematics of the trajectory puts them (within `tolerance_m`) on frames `times`.
/// @returns false with a one-line error naming `fitted.source` or the model's source.
bool CheckFitMatchesModel(const kinematics::Model& model,
                          const Trajectory& trajectory,
                          const io::MarkerData& fitted,
                          const std::vector<double>& times,
                          double tolerance_m,
                          std::string* error);

/// The JSON described above. @returns false with a one-line error when a fit is incomplete,
/// report_json does not parse, or options are invalid.
bool BuildViewData(const std::vector<ViewFit>& fits,
                   const ViewDataOptions& options,
                   std::string* json,
                   std::string* error);

/// A self-contained HTML page: `data_json` in a <script type="application/json"
/// id="wavefit-data"> element (every '<' written as \u003c) and `script` inline after it.
/// @pre `script` contains no "</script" (the bundle's build checks this).
std::string ViewPageHtml(const std::string& title, const std::string& data_json, const std::string& script);

}  // namespace wavefit::core
