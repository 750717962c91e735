#include "tools/replay/mjcf_prepass.h"

#include <sys/stat.h>
#include <unistd.h>

#include <map>
#include <set>

#include "tools/replay/internal/xml_scan.h"

namespace wavefit::replay {
namespace {

using internal::XmlAttribute;
using internal::XmlEdit;
using internal::XmlElement;

// Joint attributes of MuJoCo 2.3 and later that 2.2's schema rejects. They limit or compensate
// actuator forces, which replaying positions never uses.
const char* const kNewerJointAttributes[] = {
    "actuatorfrcrange", "actuatorfrclimited", "actuatorgravcomp"};

bool FileExists(const std::string& path) {
  struct stat st;
  return ::stat(path.c_str(), &st) == 0 && S_ISREG(st.st_mode);
}

std::string Join(const std::string& directory, const std::string& relative) {
  if (!relative.empty() && relative[0] == '/') return relative;
  if (directory.empty()) return relative;
  return directory.back() == '/' ? directory + relative : directory + "/" + relative;
}

// The absolute directory of `path`: MuJoCo resolves asset paths against it.
std::string AbsoluteDirectory(const std::string& path) {
  const size_t slash = path.rfind('/');
  std::string directory = slash == std::string::npos ? "" : path.substr(0, slash + 1);
  if (!directory.empty() && directory[0] == '/') return directory;
  char cwd[4096];
  if (::getcwd(cwd, sizeof(cwd)) == nullptr) return directory;
  return Join(cwd, directory.empty() ? "." : directory);
}

std::string Stem(const std::string& file) {
  const size_t slash = file.rfind('/');
  std::string name = slash == std::string::npos ? file : file.substr(slash + 1);
  const size_t dot = name.rfind('.');
  return dot == std::string::npos ? name : name.substr(0, dot);
}

bool HasAncestor(const std::vector<XmlElement>& elements, int i, const std::string& name) {
  for (int p = elements[i].parent; p >= 0; p = elements[p].parent) {
    if (elements[p].name == name) return true;
  }
  return false;
}

std::string EnclosingBodyName(const std::vector<XmlElement>& elements, int i) {
  for (int p = elements[i].parent; p >= 0; p = elements[p].parent) {
    if (elements[p].name == "worldbody") return "world";
    if (elements[p].name != "body") continue;
    const XmlAttribute* name = elements[p].Find("name");
    return name ? name->value : "(unnamed body)";
  }
  return "";
}

std::string AttributeText(const std::string& name, const std::string& value) {
  return " " + name + "=\"" + value + "\"";
}

// Where to insert attributes into a start tag: before its '>' or '/>'.
size_t AttributeInsertPoint(const std::string& xml, const XmlElement& element) {
  const size_t close = element.tag_end - 1;
  return close > element.begin && xml[close - 1] == '/' ? close - 1 : close;
}

// "a, b (2), c": each name once, in order of first appearance, with its count when repeated.
std::string JoinNames(const std::vector<std::string>& names) {
  std::vector<std::string> order;
  std::map<std::string, int> counts;
  for (const std::string& name : names) {
    if (counts[name]++ == 0) order.push_back(name);
  }
  std::string text;
  for (const std::string& name : order) {
    text += (text.empty() ? "" : ", ") + name +
            (counts[name] > 1 ? " (" + std::to_string(counts[name]) + ")" : "");
  }
  return text;
}

// Compiler settings: absolute asset directories, autolimits; returns the directory mesh files
// are looked up in.
std::string RewriteCompiler(const std::string& path,
                            const std::string& xml,
                            const std::vector<XmlElement>& elements,
                            int root,
                            MjcfPrepass* result,
                            std::vector<XmlEdit>* edits) {
  const std::string model_directory = AbsoluteDirectory(path);
  std::map<std::string, std::string> directories;
  bool has_autolimits = false;
  int first = -1;
  for (int i = 0; i < static_cast<int>(elements.size()); ++i) {
    if (elements[i].name != "compiler") continue;
    if (first < 0) first = i;
    has_autolimits |= elements[i].Find("autolimits") != nullptr;
    for (const char* name : {"assetdir", "meshdir", "texturedir"}) {
      const XmlAttribute* attribute = elements[i].Find(name);
      if (attribute == nullptr) continue;
      directories[name] = Join(model_directory, attribute->value);
      edits->push_back({attribute->begin, attribute->end, AttributeText(name, directories[name])});
    }
  }
  std::string added;
  if (!has_autolimits) {
    added += AttributeText("autolimits", "true");
    result->autolimits_set = true;
  }
  for (const char* name : {"meshdir", "texturedir"}) {
    if (directories.count(name) || directories.count("assetdir")) continue;
    directories[name] = model_directory;
    added += AttributeText(name, model_directory);
  }
  if (first >= 0)
    edits->push_back({AttributeInsertPoint(xml, elements[first]),
                      AttributeInsertPoint(xml, elements[first]),
                      added});
  else if (!added.empty())
    edits->push_back({elements[root].tag_end, elements[root].tag_end, "<compiler" + added + "/>"});
  return directories.count("meshdir") ? directories["meshdir"] : directories["assetdir"];
}

void DropNewerAttributes(const std::vector<XmlElement>& elements,
                         MjcfPrepass* result,
                         std::vector<XmlEdit>* edits) {
  std::map<std::string, int> counts;
  for (const XmlElement& element : elements) {
    if (element.name != "joint") continue;
    for (const char* name : kNewerJointAttributes) {
      const XmlAttribute* attribute = element.Find(name);
      if (attribute == nullptr) continue;
      edits->push_back({attribute->begin, attribute->end, ""});
      ++counts[name];
    }
  }
  for (const char* name : kNewerJointAttributes) {
    if (counts.count(name))
      result->dropped_attributes.push_back(std::string(name) + " (" + std::to_string(counts[name]) +
                                           ")");
  }
}

void DropAbsentMeshes(const std::vector<XmlElement>& elements,
                      const std::string& mesh_directory,
                      MjcfPrepass* result,
                      std::vector<XmlEdit>* edits) {
  std::set<std::string> dropped;
  for (int i = 0; i < static_cast<int>(elements.size()); ++i) {
    const XmlElement& element = elements[i];
    const XmlAttribute* file = element.Find("file");
    if (element.name != "mesh" || file == nullptr || !HasAncestor(elements, i, "asset")) continue;
    if (FileExists(Join(mesh_directory, file->value))) continue;
    const XmlAttribute* name = element.Find("name");
    const std::string mesh = name ? name->value : Stem(file->value);
    dropped.insert(mesh);
    result->dropped_meshes.push_back(mesh);
    edits->push_back({element.begin, element.end, ""});
  }
  for (int i = 0; i < static_cast<int>(elements.size()); ++i) {
    const XmlElement& element = elements[i];
    const XmlAttribute* mesh = element.Find("mesh");
    if (element.name != "geom" || mesh == nullptr || !dropped.count(mesh->value) ||
        HasAncestor(elements, i, "default"))
      continue;
    const XmlAttribute* name = element.Find("name");
    result->dropped_geoms.push_back(name ? name->value
                                         : EnclosingBodyName(elements, i) + "/" + mesh->value);
    edits->push_back({element.begin, element.end, ""});
  }
}

void AddFloorIfMissing(const std::string& xml,
                       const std::vector<XmlElement>& elements,
                       MjcfPrepass* result,
                       std::vector<XmlEdit>* edits) {
  int worldbody = -1;
  for (const XmlElement& element : elements) {
    const XmlAttribute* type = element.Find("type");
    if (element.name == "geom" && type && type->value == "plane" && element.parent >= 0 &&
        elements[element.parent].name == "worldbody") {
      return;
    }
  }
  for (int i = 0; i < static_cast<int>(elements.size()) && worldbody < 0; ++i) {
    if (elements[i].name == "worldbody" && elements[i].end != elements[i].tag_end) worldbody = i;
  }
  // contype and conaffinity 1 collide with every geom that collides with anything by default.
  const std::string kFloor =
      "<geom name=\"wavefit_floor\" type=\"plane\" size=\"0 0 1\" pos=\"0 0 0\" contype=\"1\" "
      "conaffinity=\"1\"/>";
  if (worldbody >= 0) {
    edits->push_back({elements[worldbody].tag_end, elements[worldbody].tag_end, kFloor});
  } else if (elements[0].end != elements[0].tag_end) {
    // No worldbody with content: give the model one holding just the floor, before </mujoco>.
    const size_t at = xml.rfind("</", elements[0].end);
    edits->push_back({at, at, "<worldbody>" + kFloor + "</worldbody>"});
  } else {
    return;
  }
  result->floor_added = true;
}

}  // namespace

std::vector<std::string> MjcfPrepass::Warnings() const {
  std::vector<std::string> lines;
  if (!dropped_attributes.empty()) {
    lines.push_back("dropped joint attributes MuJoCo 2.2 does not know: " +
                    JoinNames(dropped_attributes));
  }
  if (!dropped_meshes.empty()) {
    lines.push_back("dropped " + std::to_string(dropped_meshes.size()) +
                    " mesh assets whose files are absent: " + JoinNames(dropped_meshes));
  }
  if (!dropped_geoms.empty()) {
    lines.push_back("dropped " + std::to_string(dropped_geoms.size()) +
                    " geoms using those meshes: " + JoinNames(dropped_geoms));
  }
  if (autolimits_set)
    lines.push_back(
        "set compiler autolimits=\"true\" (MuJoCo 2.3's default): a joint range limits the joint");
  if (floor_added) lines.push_back("no floor plane in the worldbody: added one at z = 0");
  return lines;
}

bool PrepareMjcf(const std::string& path,
                 const std::string& xml,
                 MjcfPrepass* result,
                 std::string* error) {
  *result = MjcfPrepass();
  std::vector<XmlElement> elements;
  if (!internal::ScanXml(xml, &elements, error)) return false;
  if (elements.empty() || elements[0].name != "mujoco") {
    *error = "the root element is not <mujoco>";
    return false;
  }
  std::vector<XmlEdit> edits;
  const std::string mesh_directory = RewriteCompiler(path, xml, elements, 0, result, &edits);
  DropNewerAttributes(elements, result, &edits);
  DropAbsentMeshes(elements, mesh_directory, result, &edits);
  const std::string model_directory = AbsoluteDirectory(path);
  for (const XmlElement& element : elements) {
    const XmlAttribute* file = element.Find("file");
    if (element.name == "include" && file)
      edits.push_back(
          {file->begin, file->end, AttributeText("file", Join(model_directory, file->value))});
  }
  AddFloorIfMissing(xml, elements, result, &edits);
  result->xml = internal::ApplyXmlEdits(xml, edits);
  return true;
}

}  // namespace wavefit::replay
