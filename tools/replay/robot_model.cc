#include "tools/replay/robot_model.h"

#include <unistd.h>

#include <algorithm>
#include <cstdio>
#include <cstdlib>
#include <fstream>
#include <sstream>

#include "tools/replay/mjcf_prepass.h"
#include "tools/replay/urdf_mjcf.h"

namespace wavefit::replay {
namespace {

// MuJoCo's messages span lines ("...\n\nElement 'joint', line 12"): one line, parts joined by
// "; ", and the temporary file's name replaced by the user's.
std::string OneLine(std::string message, const std::string& temporary, const std::string& path) {
  for (size_t at; !temporary.empty() && (at = message.find(temporary)) != std::string::npos;) {
    message.replace(at, temporary.size(), path);
  }
  std::string line;
  bool pending_break = false;
  for (char c : message) {
    if (c == '\n' || c == '\r') {
      pending_break = true;
      continue;
    }
    if (pending_break && !line.empty()) line += "; ";
    pending_break = false;
    line += c;
  }
  return line;
}

// A private temporary file holding `text`; its name in `name`.
bool WriteTemporary(const std::string& text, std::string* name, std::string* error) {
  const char* tmpdir = std::getenv("TMPDIR");
  std::string pattern =
      std::string(tmpdir && *tmpdir ? tmpdir : "/tmp") + "/wavefit_replay_XXXXXX.xml";
  const int fd = ::mkstemps(&pattern[0], 4);
  if (fd < 0) {
    *error = "cannot create a temporary file in " + pattern.substr(0, pattern.rfind('/'));
    return false;
  }
  size_t written = 0;
  while (written < text.size()) {
    const ssize_t n = ::write(fd, text.data() + written, text.size() - written);
    if (n <= 0) break;
    written += static_cast<size_t>(n);
  }
  ::close(fd);
  *name = pattern;
  if (written != text.size()) {
    ::unlink(pattern.c_str());
    *error = "cannot write the temporary file " + pattern;
    return false;
  }
  return true;
}

void WarningToStderr(const char* message) {
  std::fprintf(stderr, "wavefit: MuJoCo warning: %s\n", OneLine(message, "", "").c_str());
}

[[noreturn]] void ErrorToStderr(const char* message) {
  std::fprintf(stderr, "wavefit: error: MuJoCo: %s\n", OneLine(message, "", "").c_str());
  std::exit(1);
}

// A URDF compiled by MuJoCo itself (tools/replay/urdf_mjcf.h) and written back as MJCF text.
bool CompileUrdf(const std::string& path, const std::string& urdf, std::string* mjcf,
                 std::vector<std::string>* warnings, std::string* error) {
  std::string stripped, root, temporary;
  if (!StripUrdfForMujoco(urdf, &stripped, &root, warnings, error) || !WriteTemporary(stripped, &temporary, error)) {
    *error = path + ": " + *error;
    return false;
  }
  char message[1000] = "";
  MjModelPtr model(mj_loadXML(temporary.c_str(), nullptr, message, sizeof(message)));
  std::string saved;
  const bool loaded = model != nullptr;
  if (loaded) {
    saved = temporary + ".xml";
    if (!mj_saveLastXML(saved.c_str(), model.get(), message, sizeof(message))) saved.clear();
  }
  ::unlink(temporary.c_str());
  if (!loaded || saved.empty()) {
    *error = path + ": " + OneLine(message[0] ? message : "MuJoCo could not compile the URDF", temporary, path);
    return false;
  }
  std::ifstream in(saved, std::ios::binary);
  std::ostringstream text;
  text << in.rdbuf();
  ::unlink(saved.c_str());
  if (!FreeTheRoot(text.str(), root, mjcf, error)) {
    *error = path + ": " + *error;
    return false;
  }
  return true;
}

}  // namespace

void InstallMujocoMessageHandlers() {
  mju_user_warning = &WarningToStderr;
  mju_user_error = &ErrorToStderr;
}

std::string GeomName(const mjModel* model, int geom) {
  const char* name = mj_id2name(model, mjOBJ_GEOM, geom);
  if (name && *name) return name;
  const char* body = mj_id2name(model, mjOBJ_BODY, model->geom_bodyid[geom]);
  return std::string(body && *body ? body : "body " + std::to_string(model->geom_bodyid[geom])) +
         " geom " + std::to_string(geom);
}

bool LoadRobotModel(const std::string& path, RobotModel* robot, std::string* error) {
  std::ifstream in(path, std::ios::binary);
  if (!in) {
    *error = path + ": cannot open file";
    return false;
  }
  std::ostringstream text;
  text << in.rdbuf();
  std::string mjcf = text.str();
  std::vector<std::string> urdf_warnings;
  if (path.size() > 5 && path.compare(path.size() - 5, 5, ".urdf") == 0 &&
      !CompileUrdf(path, text.str(), &mjcf, &urdf_warnings, error)) {
    return false;
  }
  MjcfPrepass prepass;
  if (!PrepareMjcf(path, mjcf, &prepass, error)) {
    *error = path + ": " + *error;
    return false;
  }
  std::string temporary;
  if (!WriteTemporary(prepass.xml, &temporary, error)) {
    *error = path + ": " + *error;
    return false;
  }
  char message[1000] = "";
  robot->model.reset(mj_loadXML(temporary.c_str(), nullptr, message, sizeof(message)));
  ::unlink(temporary.c_str());
  if (!robot->model) {
    *error = path + ": " +
             OneLine(message[0] ? message : "MuJoCo could not load the model", temporary, path);
    return false;
  }
  // Room for the contacts of deep penetrations (MuJoCo 2.2 sizes its contact list once).
  robot->model->nconmax = std::max(robot->model->nconmax, 1000);
  robot->warnings = urdf_warnings;
  for (const std::string& warning : prepass.Warnings()) robot->warnings.push_back(warning);
  if (message[0]) robot->warnings.push_back("MuJoCo: " + OneLine(message, temporary, path));
  const mjModel* m = robot->model.get();
  robot->floor_geom = -1;
  for (int g = 0; g < m->ngeom && robot->floor_geom < 0; ++g) {
    if (m->geom_bodyid[g] == 0 && m->geom_type[g] == mjGEOM_PLANE) robot->floor_geom = g;
  }
  return true;
}

}  // namespace wavefit::replay
