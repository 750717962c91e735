#include "kinematics/model_writer.h"

#include <tinyxml.h>

#include <cstdio>
#include <sstream>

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

bool ScaledUrdfText(const Model& model,
                    const std::string& source_urdf_text,
                    std::string* urdf_text,
                    std::string* error) {
  // CR LF and lone CR become LF first, as TiXmlDocument::LoadFile does, so the text gives the
  // same document as the file.
  std::string text;
  text.reserve(source_urdf_text.size());
  for (size_t i = 0; i < source_urdf_text.size(); ++i) {
    if (source_urdf_text[i] != '\r') {
      text += source_urdf_text[i];
    } else if (i + 1 == source_urdf_text.size() || source_urdf_text[i + 1] != '\n') {
      text += '\n';
    }
  }
  TiXmlDocument doc;
  doc.Parse(text.c_str());
  if (doc.Error()) {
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
  *urdf_text = printer.CStr();
  return true;
}

std::string MarkerSetCsvText(const Model& model,
                             const std::map<std::string, double>& stiffness,
                             const std::string& comment) {
  std::ostringstream out;
  if (!comment.empty()) {
    std::istringstream lines(comment);
    for (std::string line; std::getline(lines, line);) out << "# " << line << "\n";
  }
  out << "marker,link,x,y,z,weight,stiffness\n";
  for (const Marker& marker : model.markers()) {
    const auto k = stiffness.find(marker.name);
    out << marker.name << "," << model.body(marker.body).name << "," << FormatNumber(marker.p_BM.x())
        << "," << FormatNumber(marker.p_BM.y()) << "," << FormatNumber(marker.p_BM.z()) << ","
        << FormatNumber(marker.weight) << ","
        << (k != stiffness.end() ? FormatNumber(k->second) : std::string()) << "\n";
  }
  return out.str();
}

}  // namespace wavefit::kinematics
