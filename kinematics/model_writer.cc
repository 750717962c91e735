#include "kinematics/model_writer.h"

#include <tinyxml.h>

#include <cstdio>
#include <sstream>

#include "core/io/atomic_file.h"

namespace wavefit::kinematics {
namespace {

std::string FormatNumber(double value) {
  char text[32];
  std::snprintf(text, sizeof(text), "%.9g", value);
  return text;
}

// Multiplies the xyz attribute of `origin` (if any) by `scale`. @returns false for a malformed
// xyz (the loader would have rejected it, so this means the file changed since loading).
bool ScaleOrigin(TiXmlElement* origin, double scale) {
  if (origin == nullptr) return true;
  const char* xyz = origin->Attribute("xyz");
  if (xyz == nullptr) return true;
  std::istringstream in(xyz);
  double v[3];
  if (!(in >> v[0] >> v[1] >> v[2])) return false;
  const std::string scaled =
      FormatNumber(scale * v[0]) + " " + FormatNumber(scale * v[1]) + " " + FormatNumber(scale * v[2]);
  origin->SetAttribute("xyz", scaled.c_str());
  return true;
}

}  // namespace

bool WriteScaledUrdf(const Model& model, const std::string& path, std::string* error) {
  if (model.source().empty()) {
    *error = path + ": cannot write the URDF: the model was not loaded from a file";
    return false;
  }
  TiXmlDocument doc;
  if (!doc.LoadFile(model.source().c_str())) {
    *error = model.source() + ": cannot read as XML: " + doc.ErrorDesc();
    return false;
  }
  TiXmlElement* robot = doc.RootElement();
  if (robot == nullptr || std::string(robot->Value()) != "robot") {
    *error = model.source() + ": no <robot> element";
    return false;
  }
  auto scale_of_link = [&](const char* link, double* scale) {
    if (link == nullptr) return false;
    const int body = model.FindBody(link);
    if (body < 0) return false;
    *scale = model.body_scales()[body];
    return true;
  };
  for (TiXmlElement* joint = robot->FirstChildElement("joint"); joint != nullptr;
       joint = joint->NextSiblingElement("joint")) {
    const TiXmlElement* parent = joint->FirstChildElement("parent");
    const char* name = joint->Attribute("name");
    const std::string joint_name = name ? name : "?";
    double scale = 1;
    const char* parent_link = parent != nullptr ? parent->Attribute("link") : nullptr;
    if (!scale_of_link(parent_link, &scale)) {
      *error = model.source() + ": joint '" + joint_name +
               "': parent link not in the model (file changed since loading?)";
      return false;
    }
    TiXmlElement* origin = joint->FirstChildElement("origin");
    const int index = model.FindJoint(joint_name);
    if (index >= 0) {
      // A movable joint: its origin as the model has it (body scales and any per-joint offset
      // factors), re-expressed from the body frame in the parent link's frame:
      // X_PC = X_BL origin, so origin.t = R_BL^T (p_PC - p_BL).
      const LinkFrame* frame = model.FindLink(parent_link);
      const Eigen::Vector3d p = frame->X_BL.linear().transpose() *
                                (model.joint(index).X_PC.translation() - frame->X_BL.translation());
      if (origin == nullptr) {
        joint->InsertEndChild(TiXmlElement("origin"));
        origin = joint->LastChild("origin")->ToElement();
      }
      const std::string xyz = FormatNumber(p.x()) + " " + FormatNumber(p.y()) + " " + FormatNumber(p.z());
      origin->SetAttribute("xyz", xyz.c_str());
    } else if (!ScaleOrigin(origin, scale)) {
      *error = model.source() + ": joint '" + joint_name + "': malformed origin xyz";
      return false;
    }
  }
  for (TiXmlElement* link = robot->FirstChildElement("link"); link != nullptr;
       link = link->NextSiblingElement("link")) {
    double scale = 1;
    if (!scale_of_link(link->Attribute("name"), &scale)) continue;  // not part of the tree
    for (const char* child : {"inertial", "visual", "collision"}) {
      for (TiXmlElement* e = link->FirstChildElement(child); e != nullptr;
           e = e->NextSiblingElement(child)) {
        if (!ScaleOrigin(e->FirstChildElement("origin"), scale)) {
          *error = model.source() + ": link '" + link->Attribute("name") + "': malformed origin xyz";
          return false;
        }
      }
    }
  }
  std::string scales;
  for (int b = 0; b < model.num_bodies(); ++b) {
    if (model.body_scales()[b] == 1.0) continue;
    scales += " " + model.body(b).name + "=" + FormatNumber(model.body_scales()[b]);
  }
  const std::string note = " Scaled by wavefit from " + model.source() +
                           " (body scales:" + (scales.empty() ? " none" : scales) + ") ";
  robot->Parent()->InsertBeforeChild(robot, TiXmlComment(note.c_str()));
  TiXmlPrinter printer;
  printer.SetIndent("  ");
  doc.Accept(&printer);
  return io::WriteFileAtomically(path, printer.CStr(), error);
}

bool WriteMarkerSet(const Model& model,
                    const std::string& path,
                    const std::string& comment,
                    std::string* error) {
  std::ostringstream out;
  if (!comment.empty()) {
    std::istringstream lines(comment);
    for (std::string line; std::getline(lines, line);) out << "# " << line << "\n";
  }
  out << "marker,link,x,y,z,weight,stiffness\n";
  for (const Marker& marker : model.markers()) {
    out << marker.name << "," << model.body(marker.body).name << "," << FormatNumber(marker.p_BM.x())
        << "," << FormatNumber(marker.p_BM.y()) << "," << FormatNumber(marker.p_BM.z()) << ","
        << FormatNumber(marker.weight) << ","
        << (marker.stiffness >= 0 ? FormatNumber(marker.stiffness) : std::string()) << "\n";
  }
  return io::WriteFileAtomically(path, out.str(), error);
}

}  // namespace wavefit::kinematics
