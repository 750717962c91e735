#include "core/setup/osim_markers.h"

#include <tinyxml.h>

#include <Eigen/Geometry>
#include <functional>
#include <sstream>

#include "core/io/read_file.h"
#include "core/io/csv.h"

namespace wavefit::core {
namespace {

struct OsimBody {
  std::string parent;  // "" for a body on the ground
  Eigen::Isometry3d X_PB = Eigen::Isometry3d::Identity();
};

// Every element named `name` below `root`, depth first.
void FindAll(const TiXmlElement* root, const char* name, std::vector<const TiXmlElement*>* out) {
  for (const TiXmlElement* e = root->FirstChildElement(); e != nullptr; e = e->NextSiblingElement()) {
    if (e->ValueStr() == name) out->push_back(e);
    FindAll(e, name, out);
  }
}

std::string ChildText(const TiXmlElement* e, const char* name) {
  const TiXmlElement* child = e->FirstChildElement(name);
  return child != nullptr && child->GetText() != nullptr ? child->GetText() : "";
}

bool ParseVector(const std::string& text, Eigen::Vector3d* v) {
  std::istringstream in(text);
  for (int a = 0; a < 3; ++a) {
    if (!(in >> (*v)[a])) return false;
  }
  std::string rest;
  return !(in >> rest) && v->allFinite();
}

// The frame (translation, body-fixed XYZ Euler orientation) as OpenSim writes it.
Eigen::Isometry3d Frame(const std::string& translation, const std::string& orientation) {
  Eigen::Vector3d t = Eigen::Vector3d::Zero(), r = Eigen::Vector3d::Zero();
  ParseVector(translation, &t);
  ParseVector(orientation, &r);
  Eigen::Isometry3d X = Eigen::Isometry3d::Identity();
  X.linear() = (Eigen::AngleAxisd(r.x(), Eigen::Vector3d::UnitX()) * Eigen::AngleAxisd(r.y(), Eigen::Vector3d::UnitY()) *
                Eigen::AngleAxisd(r.z(), Eigen::Vector3d::UnitZ()))
                   .toRotationMatrix();
  X.translation() = t;
  return X;
}

// "/bodyset/femur_r" or "femur_r_offset" -> the last path component.
std::string LastComponent(const std::string& path) {
  const size_t slash = path.rfind('/');
  return slash == std::string::npos ? path : path.substr(slash + 1);
}

// Bodies and their poses in their parents at the default pose, from 3.x nested joints or 4.x
// joint sets.
std::map<std::string, OsimBody> ReadBodies(const TiXmlElement* root) {
  std::map<std::string, OsimBody> bodies;
  std::vector<const TiXmlElement*> list;
  FindAll(root, "Body", &list);
  for (const TiXmlElement* body : list) {
    const char* name = body->Attribute("name");
    if (name == nullptr || std::string(name) == "ground") continue;
    OsimBody b;
    const TiXmlElement* joint = body->FirstChildElement("Joint");
    const TiXmlElement* kind = joint != nullptr ? joint->FirstChildElement() : nullptr;
    if (kind != nullptr) {
      b.parent = ChildText(kind, "parent_body");
      b.X_PB = Frame(ChildText(kind, "location_in_parent"), ChildText(kind, "orientation_in_parent")) *
               Frame(ChildText(kind, "location"), ChildText(kind, "orientation")).inverse();
    }
    if (b.parent == "ground") b.parent.clear();
    bodies[name] = b;
  }
  // 4.x: joints in a <JointSet>, each with offset frames for its parent and child sockets.
  std::vector<const TiXmlElement*> joint_sets;
  FindAll(root, "JointSet", &joint_sets);
  for (const TiXmlElement* set : joint_sets) {
    const TiXmlElement* objects = set->FirstChildElement("objects");
    for (const TiXmlElement* joint = objects ? objects->FirstChildElement() : nullptr; joint != nullptr;
         joint = joint->NextSiblingElement()) {
      std::map<std::string, std::pair<std::string, Eigen::Isometry3d>> frames;  // name -> body, pose
      std::vector<const TiXmlElement*> offsets;
      FindAll(joint, "PhysicalOffsetFrame", &offsets);
      for (const TiXmlElement* f : offsets) {
        if (f->Attribute("name") == nullptr) continue;
        frames[f->Attribute("name")] = {LastComponent(ChildText(f, "socket_parent")),
                                        Frame(ChildText(f, "translation"), ChildText(f, "orientation"))};
      }
      auto resolve = [&](const std::string& socket, std::string* body, Eigen::Isometry3d* X) {
        const std::string name = LastComponent(socket);
        const auto it = frames.find(name);
        if (it != frames.end()) {
          *body = it->second.first;
          *X = it->second.second;
        } else {
          *body = name;
          *X = Eigen::Isometry3d::Identity();
        }
      };
      std::string parent, child;
      Eigen::Isometry3d X_PJ, X_CJ;
      resolve(ChildText(joint, "socket_parent_frame"), &parent, &X_PJ);
      resolve(ChildText(joint, "socket_child_frame"), &child, &X_CJ);
      if (child.empty()) continue;
      OsimBody b;
      b.parent = parent == "ground" ? "" : parent;
      b.X_PB = X_PJ * X_CJ.inverse();
      bodies[child] = b;
    }
  }
  return bodies;
}

}  // namespace

bool ReadOsimBodyMap(const std::string& path, std::map<std::string, std::string>* body_map, std::string* error) {
  io::CsvTable table;
  if (!io::ReadCsv(path, &table, error)) return false;
  const int osim = table.Column("osim_body"), link = table.Column("link");
  if (osim < 0 || link < 0) {
    *error = path + ": header must be osim_body,link";
    return false;
  }
  std::map<std::string, std::string> result;
  for (int r = 0; r < static_cast<int>(table.rows.size()); ++r) {
    const std::string& body = table.rows[r][osim];
    if (body.empty() || table.rows[r][link].empty()) {
      *error = table.ErrorAt(r, "missing osim_body or link");
      return false;
    }
    if (!result.emplace(body, table.rows[r][link]).second) {
      *error = table.ErrorAt(r, "duplicate osim_body '" + body + "'");
      return false;
    }
  }
  *body_map = std::move(result);
  return true;
}

bool ConvertOsimMarkers(const std::string& path,
                        const std::string& joints_path,
                        const std::map<std::string, std::string>& body_map,
                        const kinematics::Model& model,
                        std::vector<OsimMarkerRow>* rows,
                        std::string* error) {
  auto parse = [error](const std::string& file, TiXmlDocument* doc) {
    std::string text;
    if (!io::ReadFileBytes(file, &text, error)) return false;
    doc->Parse(text.c_str());
    if (doc->Error() || doc->RootElement() == nullptr) {
      *error = file + ": not an XML file (" + doc->ErrorDesc() + ")";
      return false;
    }
    return true;
  };
  TiXmlDocument doc, joints_doc;
  if (!parse(path, &doc)) return false;
  std::map<std::string, OsimBody> bodies = ReadBodies(doc.RootElement());
  if (!joints_path.empty()) {
    if (!parse(joints_path, &joints_doc)) return false;
    bodies = ReadBodies(joints_doc.RootElement());
  }
  std::vector<const TiXmlElement*> markers;
  FindAll(doc.RootElement(), "Marker", &markers);
  if (markers.empty()) {
    *error = path + ": no <Marker> elements";
    return false;
  }
  auto link_of = [&](const std::string& body) {
    const auto it = body_map.find(body);
    return it == body_map.end() ? std::string() : it->second;
  };
  // The pose of an OpenSim body in the ground at the default pose (unknown parents: identity).
  std::function<Eigen::Isometry3d(const std::string&)> X_GB = [&](const std::string& body) {
    const auto it = bodies.find(body);
    if (it == bodies.end() || it->second.parent.empty()) {
      return it == bodies.end() ? Eigen::Isometry3d::Identity() : it->second.X_PB;
    }
    return X_GB(it->second.parent) * it->second.X_PB;
  };
  Eigen::Matrix3d R_WG;  // OpenSim ground (Y up, Z right) -> ours (Z up, Y left)
  R_WG << 1, 0, 0, 0, 0, -1, 0, 1, 0;
  std::vector<OsimMarkerRow> result;
  for (const TiXmlElement* marker : markers) {
    OsimMarkerRow row;
    row.marker = marker->Attribute("name") != nullptr ? marker->Attribute("name") : "";
    std::string body = ChildText(marker, "body");
    if (body.empty()) body = LastComponent(ChildText(marker, "socket_parent_frame"));
    Eigen::Vector3d p;
    if (row.marker.empty() || body.empty() || !ParseVector(ChildText(marker, "location"), &p)) {
      *error = path + ": marker '" + row.marker + "' needs a name, a body and a location of 3 numbers";
      return false;
    }
    row.osim_body = body;
    row.link = link_of(body);
    if (row.link.empty()) {
      *error = path + ": marker '" + row.marker + "' is on OpenSim body '" + body + "', which the body map does not list";
      return false;
    }
    const int our_body = model.FindBody(row.link);
    if (our_body < 0) {
      *error = path + ": body map links '" + body + "' to '" + row.link + "', which is not in the model";
      return false;
    }
    // Up the OpenSim chain while the parent lands on the same link.
    for (auto it = bodies.find(body); it != bodies.end() && !it->second.parent.empty() &&
                                      link_of(it->second.parent) == row.link;
         it = bodies.find(body)) {
      p = it->second.X_PB * p;
      body = it->second.parent;
    }
    const Eigen::Isometry3d G = X_GB(body);
    // Offset from the OpenSim body origin, in our world orientation at the default pose.
    Eigen::Vector3d d = R_WG * (G.linear() * p);
    const auto it = bodies.find(body);
    if (it != bodies.end() && it->second.parent.empty()) {
      // The root: relative to the mean of its child joint centres, as ours.
      Eigen::Vector3d osim_sum = Eigen::Vector3d::Zero(), our_sum = Eigen::Vector3d::Zero();
      int n = 0;
      for (const auto& [name, child] : bodies) {
        if (child.parent != body) continue;
        const int ours = model.FindBody(link_of(name));
        if (ours < 0 || ours == our_body) continue;
        osim_sum += R_WG * (G.linear() * child.X_PB.translation());
        our_sum += model.body(ours).X_RB.translation() - model.body(our_body).X_RB.translation();
        ++n;
      }
      if (n > 0) d += (our_sum - osim_sum) / n;
    }
    row.link = model.body(our_body).name;
    row.p_BM = model.body(our_body).X_RB.linear().transpose() * d;
    result.push_back(row);
  }
  *rows = std::move(result);
  return true;
}

}  // namespace wavefit::core
