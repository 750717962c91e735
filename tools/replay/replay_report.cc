#include "tools/replay/replay_report.h"

#include <cmath>
#include <cstdarg>
#include <cstdio>
#include <nlohmann/json.hpp>

#include "core/io/atomic_file.h"

namespace wavefit::replay {
namespace {

constexpr double kMm = 1e3, kCm = 1e2, kDeg = 180.0 / M_PI;

std::string Format(const char* format, ...) {
  char buffer[1024];
  va_list args;
  va_start(args, format);
  std::vsnprintf(buffer, sizeof(buffer), format, args);
  va_end(args);
  return buffer;
}

// A frame's index and, when the rate is known, its time.
std::string FrameText(int frame, double fps) {
  return fps > 0 ? Format("frame %d, %.3f s", frame, frame / fps) : Format("frame %d", frame);
}

}  // namespace

std::string ReplaySummary(const ReplayReport& r, const ReplayOptions& options) {
  std::string text =
      Format("frames: %d%s\n", r.num_frames, r.fps > 0 ? Format(" at %g fps", r.fps).c_str() : "");
  if (r.fk.bodies_compared > 0) {
    text += Format("FK agreement (%d bodies): mean %.1f mm, worst %.1f mm (%s, %s)\n",
                   r.fk.bodies_compared,
                   r.fk.mean_m * kMm,
                   r.fk.max_m * kMm,
                   r.fk.worst_body.c_str(),
                   FrameText(r.fk.worst_frame, r.fps).c_str());
  } else {
    text += "FK agreement: no body of the motion is in the model\n";
  }
  const FloorClearance& f = r.floor;
  if (!f.height_m.empty()) {
    text += Format(
        "lowest point above the floor (%d geoms): median %.1f mm, 10%% %.1f mm, 90%% %.1f mm; "
        "%d frames (%.1f%%) above %.0f mm\n",
        f.geoms,
        f.median_m * kMm,
        f.p10_m * kMm,
        f.p90_m * kMm,
        f.frames_above,
        100 * f.fraction_above,
        options.float_height_m * kMm);
  }
  const FloorPenetration& p = r.penetration;
  text += Format("floor penetration: max %.1f mm", p.max_m * kMm) +
          (p.worst_frame >= 0 ? " (" + p.worst_geom + ", " + FrameText(p.worst_frame, r.fps) + ")"
                              : std::string()) +
          Format("; %d frames in contact\n", p.frames_in_contact);
  const ContactSlide& s = r.slide;
  text += Format("slide while touching (<%.0f mm): mean %.2f cm, max %.2f cm",
                 options.contact_height_m * kMm,
                 s.mean_m * kCm,
                 s.max_m * kCm) +
          (s.worst_frame >= 0 ? " (" + s.worst_geom + ", " + FrameText(s.worst_frame, r.fps) + ")"
                              : std::string()) +
          Format(", total %.1f cm over %d contact-frames\n", s.total_m * kCm, s.samples);
  const SelfContacts& c = r.self_contacts;
  text += Format("self-contacts: %d frames", c.frames) +
          (c.frames > 0 ? Format(", max penetration %.1f mm (", c.max_penetration_m * kMm) +
                              c.worst_pair + ", " + FrameText(c.worst_frame, r.fps) + ")"
                        : std::string()) +
          "\n";
  text += Format(
      "joints out of range: %zu of %d limited", r.joints_out_of_range.size(), r.joints_checked);
  for (const JointOutOfRange& j : r.joints_out_of_range) {
    text += Format("%s %s (%d frames, worst %.1f deg)",
                   &j == &r.joints_out_of_range.front() ? ":" : ",",
                   j.name.c_str(),
                   j.frames_out,
                   j.worst_excess_rad * kDeg);
  }
  return text + "\n";
}

std::string ReplayJson(const ReplayReport& r,
                       const ReplayOptions& options,
                       const std::string& mjcf_path,
                       const std::string& motion_path) {
  using nlohmann::json;
  json fk_bodies = json::object();
  for (const FkAgreement::Body& b : r.fk.per_body)
    fk_bodies[b.name] = {{"mean_mm", b.mean_m * kMm}, {"max_mm", b.max_m * kMm}};
  json joints = json::array();
  for (const JointOutOfRange& j : r.joints_out_of_range) {
    joints.push_back({{"joint", j.name},
                      {"frames_out", j.frames_out},
                      {"worst_excess_deg", j.worst_excess_rad * kDeg},
                      {"worst_frame", j.worst_frame}});
  }
  const FloorClearance& f = r.floor;
  json floor = {{"geoms", f.geoms}, {"float_threshold_mm", options.float_height_m * kMm}};
  if (!f.height_m.empty()) {
    floor.update({{"median_mm", f.median_m * kMm},
                  {"p10_mm", f.p10_m * kMm},
                  {"p90_mm", f.p90_m * kMm},
                  {"min_mm", f.min_m * kMm},
                  {"max_mm", f.max_m * kMm},
                  {"frames_above", f.frames_above},
                  {"fraction_above", f.fraction_above}});
  }
  json out = {{"mjcf", mjcf_path},
              {"motion", motion_path},
              {"frames", r.num_frames},
              {"fps", r.fps},
              {"fk",
               {{"bodies_compared", r.fk.bodies_compared},
                {"mean_mm", r.fk.mean_m * kMm},
                {"max_mm", r.fk.max_m * kMm},
                {"worst_body", r.fk.worst_body},
                {"worst_frame", r.fk.worst_frame},
                {"per_body", fk_bodies}}},
              {"floor", floor},
              {"floor_penetration",
               {{"max_mm", r.penetration.max_m * kMm},
                {"worst_frame", r.penetration.worst_frame},
                {"worst_geom", r.penetration.worst_geom},
                {"frames_in_contact", r.penetration.frames_in_contact}}},
              {"slide",
               {{"contact_height_mm", options.contact_height_m * kMm},
                {"contact_frames", r.slide.samples},
                {"mean_cm", r.slide.mean_m * kCm},
                {"max_cm", r.slide.max_m * kCm},
                {"total_cm", r.slide.total_m * kCm},
                {"worst_frame", r.slide.worst_frame},
                {"worst_geom", r.slide.worst_geom}}},
              {"self_contacts",
               {{"frames", r.self_contacts.frames},
                {"max_penetration_mm", r.self_contacts.max_penetration_m * kMm},
                {"worst_frame", r.self_contacts.worst_frame},
                {"worst_pair", r.self_contacts.worst_pair}}},
              {"joints_checked", r.joints_checked},
              {"joints_out_of_range", joints},
              {"warnings", r.warnings}};
  return out.dump(2) + "\n";
}

bool WriteReplayJson(const std::string& path,
                     const ReplayReport& report,
                     const ReplayOptions& options,
                     const std::string& mjcf_path,
                     const std::string& motion_path,
                     std::string* error) {
  return io::WriteFileAtomically(path, ReplayJson(report, options, mjcf_path, motion_path), error);
}

}  // namespace wavefit::replay
