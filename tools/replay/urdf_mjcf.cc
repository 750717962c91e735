#include "tools/replay/urdf_mjcf.h"

#include <set>

#include "tools/replay/internal/xml_scan.h"

namespace wavefit::replay {

bool StripUrdfForMujoco(const std::string& urdf, std::string* stripped, std::string* root,
                        std::vector<std::string>* warnings, std::string* error) {
  std::vector<internal::XmlElement> elements;
  if (!internal::ScanXml(urdf, &elements, error)) return false;
  std::vector<std::string> links;
  std::set<std::string> children;
  std::vector<internal::XmlEdit> edits;
  int visuals = 0, meshes = 0;
  for (size_t i = 0; i < elements.size(); ++i) {
    const internal::XmlElement& e = elements[i];
    const internal::XmlElement* parent = e.parent >= 0 ? &elements[e.parent] : nullptr;
    if (e.name == "link" && parent != nullptr && parent->name == "robot" && e.Find("name")) {
      links.push_back(e.Find("name")->value);
    }
    if (e.name == "child" && parent != nullptr && parent->name == "joint" && e.Find("link")) {
      children.insert(e.Find("link")->value);
    }
    if (e.name == "visual") {
      edits.push_back({e.begin, e.end, ""});
      ++visuals;
    }
    // A mesh inside a collision's geometry: drop the whole collision element.
    if (e.name == "mesh" && parent != nullptr && parent->name == "geometry" && parent->parent >= 0 &&
        elements[parent->parent].name == "collision") {
      const internal::XmlElement& collision = elements[parent->parent];
      edits.push_back({collision.begin, collision.end, ""});
      ++meshes;
    }
  }
  root->clear();
  for (const std::string& link : links) {
    if (!children.count(link)) {
      *root = link;
      break;
    }
  }
  if (root->empty()) {
    *error = "no root link (every link is some joint's child)";
    return false;
  }
  if (visuals > 0) warnings->push_back("dropped " + std::to_string(visuals) + " <visual> elements (not replayed)");
  if (meshes > 0) {
    warnings->push_back("dropped " + std::to_string(meshes) + " mesh <collision> elements (their files are not read)");
  }
  *stripped = internal::ApplyXmlEdits(urdf, std::move(edits));
  return true;
}

bool FreeTheRoot(const std::string& mjcf, const std::string& root, std::string* freed, std::string* error) {
  std::vector<internal::XmlElement> elements;
  if (!internal::ScanXml(mjcf, &elements, error)) return false;
  for (const internal::XmlElement& e : elements) {
    if (e.name != "worldbody" || e.tag_end == e.end) continue;
    const size_t close = mjcf.rfind("</", e.end - 1);
    *freed = mjcf.substr(0, e.tag_end) + "\n<body name=\"" + root + "\"><freejoint name=\"" + root + "_free\"/>" +
             mjcf.substr(e.tag_end, close - e.tag_end) + "</body>\n" + mjcf.substr(close);
    return true;
  }
  *error = "MuJoCo's model of the URDF has no <worldbody>";
  return false;
}

}  // namespace wavefit::replay
