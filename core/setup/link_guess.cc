#include "core/setup/link_guess.h"

#include <Eigen/Geometry>
#include <Eigen/SVD>
#include <algorithm>
#include <cctype>
#include <cmath>
#include <limits>
#include <set>

#include "core/io/read_file.h"
#include "kinematics/limbs.h"
#include "kinematics/marker_set.h"

namespace wavefit::core {
namespace {

struct Keyword {
  const char* text;
  const char* segment;
};

// Landmark codes and words after the side, most specific first (a foot before a shank, so
// "TOE" wins over nothing else; "FOREARM" before "UPPERARM").
const Keyword kSided[] = {
    {"HEE", "foot"},       {"TOE", "foot"},       {"MT1", "foot"},       {"MT2", "foot"},
    {"MT5", "foot"},       {"MIDFOOT", "foot"},   {"FOOT", "foot"},      {"CAL", "foot"},
    {"FMH", "foot"},       {"VMH", "foot"},       {"TIB", "shank"},      {"SHN", "shank"},
    {"SHANK", "shank"},    {"ANK", "shank"},      {"MAL", "shank"},      {"FIB", "shank"},
    {"THI", "thigh"},      {"KNE", "thigh"},      {"TROC", "thigh"},     {"FEM", "thigh"},
    {"FIN", "hand"},       {"HAND", "hand"},      {"MCP", "hand"},       {"PALM", "hand"},
    {"FOREARM", "forearm"}, {"FRM", "forearm"},   {"WR", "forearm"},     {"RAD", "forearm"},
    {"ULN", "forearm"},    {"UPPERARM", "upper_arm"}, {"UPA", "upper_arm"}, {"BIC", "upper_arm"},
    {"ELB", "upper_arm"},  {"HUM", "upper_arm"},  {"TRI", "upper_arm"},  {"FHD", "head"},
    {"BHD", "head"},       {"HEAD", "head"},      {"TEMP", "head"},      {"EAR", "head"},
    {"SHO", "thorax"},     {"ACR", "thorax"},     {"BAC", "thorax"},     {"BAK", "thorax"},
    {"SCAP", "thorax"},    {"ASI", "pelvis"},     {"PSI", "pelvis"},     {"FWT", "pelvis"},
    {"BWT", "pelvis"},     {"ILI", "pelvis"},
};
// Midline names (no side).
const Keyword kMidline[] = {
    {"HEAD", "head"},   {"VERTEX", "head"}, {"C7", "thorax"},  {"T10", "thorax"}, {"T8", "thorax"},
    {"CLAV", "thorax"}, {"STRN", "thorax"}, {"STER", "thorax"}, {"SACR", "pelvis"}, {"PELV", "pelvis"},
};

const char* Match(const std::string& text, const Keyword* table, size_t size) {
  for (size_t i = 0; i < size; ++i) {
    if (text.find(table[i].text) != std::string::npos) return table[i].segment;
  }
  return nullptr;
}

std::string Upper(const std::string& text) {
  std::string out;
  for (unsigned char c : text) out += static_cast<char>(std::toupper(c));
  return out;
}

std::string WithoutSeparators(const std::string& text) {
  std::string out;
  for (char c : text) {
    if (c != '.' && c != '_' && c != '-' && c != ' ') out += c;
  }
  return out;
}

bool IsSeparator(char c) { return c == '.' || c == '_' || c == '-' || c == ' '; }

// "l", "r" or "" from a link name's side token (l, r, left, right between underscores).
std::string SideOfLink(const std::string& name) {
  std::string token;
  std::string side;
  const std::string lower = Upper(name);
  for (size_t i = 0; i <= lower.size(); ++i) {
    if (i == lower.size() || lower[i] == '_') {
      if (side.empty() && (token == "L" || token == "LEFT")) side = "l";
      if (side.empty() && (token == "R" || token == "RIGHT")) side = "r";
      token.clear();
    } else {
      token += lower[i];
    }
  }
  return side;
}

// The rigid transform (R, t) with y ~ R x + t in the least-squares sense (Kabsch).
void RigidFit(const std::vector<Eigen::Vector3d>& x,
              const std::vector<Eigen::Vector3d>& y,
              Eigen::Matrix3d* R,
              Eigen::Vector3d* t) {
  Eigen::Vector3d mx = Eigen::Vector3d::Zero(), my = Eigen::Vector3d::Zero();
  for (size_t i = 0; i < x.size(); ++i) {
    mx += x[i];
    my += y[i];
  }
  mx /= static_cast<double>(x.size());
  my /= static_cast<double>(y.size());
  Eigen::Matrix3d H = Eigen::Matrix3d::Zero();
  for (size_t i = 0; i < x.size(); ++i) H += (x[i] - mx) * (y[i] - my).transpose();
  Eigen::JacobiSVD<Eigen::Matrix3d> svd(H, Eigen::ComputeFullU | Eigen::ComputeFullV);
  Eigen::Matrix3d D = Eigen::Matrix3d::Identity();
  D(2, 2) = (svd.matrixV() * svd.matrixU().transpose()).determinant() < 0 ? -1 : 1;
  *R = svd.matrixV() * D * svd.matrixU().transpose();
  *t = my - *R * mx;
}

}  // namespace

bool SegmentFromMarkerName(const std::string& label, std::string* segment) {
  std::string name = Upper(label.substr(label.rfind(':') == std::string::npos ? 0 : label.rfind(':') + 1));
  while (!name.empty() && IsSeparator(name.front())) name.erase(name.begin());
  std::string side, rest;
  if (name.rfind("LEFT", 0) == 0 || name.rfind("RIGHT", 0) == 0) {
    side = name[0] == 'L' ? "l" : "r";
    rest = WithoutSeparators(name.substr(name[0] == 'L' ? 4 : 5));
  } else if (name.size() > 1 && (name[0] == 'L' || name[0] == 'R')) {
    side = name[0] == 'L' ? "l" : "r";
    rest = WithoutSeparators(name.substr(1));
  }
  if (!side.empty()) {
    if (const char* found = Match(rest, kSided, std::size(kSided))) {
      const std::string s = found;
      *segment = s == "pelvis" || s == "thorax" || s == "head" ? s : side + "_" + s;
      return true;
    }
  }
  if (const char* found = Match(WithoutSeparators(name), kMidline, std::size(kMidline))) {
    *segment = found;
    return true;
  }
  return false;
}

std::map<std::string, int> SegmentBodies(const kinematics::Model& model) {
  std::map<std::string, int> bodies;
  if (model.num_bodies() == 0) return bodies;
  bodies["pelvis"] = 0;
  std::set<int> in_limbs;
  std::map<int, int> arm_parents;  // body the arms hang from -> count
  for (const kinematics::Limb& limb : kinematics::FindLimbs(model)) {
    const std::string side = SideOfLink(limb.name);
    if (side.empty() || limb.dofs.empty()) continue;
    std::vector<int> limb_bodies;
    for (int dof : limb.dofs) limb_bodies.push_back(model.joint(dof - 6).child_body);
    for (int b : limb_bodies) in_limbs.insert(b);
    const int top = model.FindBody(limb.name);
    if (top < 0) continue;
    const int parent = model.body(top).parent;
    const bool leg = parent == 0 && model.body(top).X_RB.translation().z() <= 0.05;
    if (!leg) arm_parents[parent]++;
    // The deepest body (lowest at q = 0 among equals) and the joints from the top down to it.
    int deepest = top;
    for (int b : limb_bodies) {
      const auto& B = model.body(b);
      const auto& D = model.body(deepest);
      if (B.depth > D.depth || (B.depth == D.depth && B.X_RB.translation().z() < D.X_RB.translation().z())) {
        deepest = b;
      }
    }
    std::vector<int> path_joints;
    for (int b = deepest; b != top && b >= 0; b = model.body(b).parent) path_joints.push_back(model.body(b).joint);
    std::reverse(path_joints.begin(), path_joints.end());
    std::vector<int> longest = path_joints;
    std::sort(longest.begin(), longest.end(), [&](int a, int b) {
      return model.joint(a).X_PC.translation().norm() > model.joint(b).X_PC.translation().norm();
    });
    if (longest.size() > 2) longest.resize(2);
    std::sort(longest.begin(), longest.end());  // joint index order = root to leaf along a path
    const char* names[3] = {leg ? "thigh" : "upper_arm", leg ? "shank" : "forearm", leg ? "foot" : "hand"};
    for (size_t i = 0; i < longest.size(); ++i) bodies[side + "_" + names[i]] = model.joint(longest[i]).parent_body;
    bodies[side + "_" + names[2]] = deepest;
  }
  int thorax = 0;
  for (const auto& [body, count] : arm_parents) {
    if (count > arm_parents[thorax]) thorax = body;
  }
  bodies["thorax"] = thorax;
  // Head: the deepest body below the thorax outside the limbs.
  int head = thorax;
  for (int b = thorax + 1; b < model.num_bodies(); ++b) {
    if (in_limbs.count(b)) continue;
    bool below = false;
    for (int a = model.body(b).parent; a >= 0; a = model.body(a).parent) below = below || a == thorax;
    if (below && model.body(b).depth > model.body(head).depth) head = b;
  }
  bodies["head"] = head;
  return bodies;
}

std::vector<LinkGuess> GuessLinks(const kinematics::Model& model,
                                  const io::MarkerData& data,
                                  const LinkGuessOptions& options) {
  const std::map<std::string, int> segments = SegmentBodies(model);
  std::vector<LinkGuess> guesses(data.num_markers());
  std::vector<int> body(data.num_markers(), -1);
  for (int m = 0; m < data.num_markers(); ++m) {
    guesses[m].marker = data.names[m];
    std::string segment;
    if (!SegmentFromMarkerName(data.names[m], &segment)) continue;
    const auto it = segments.find(segment);
    if (it == segments.end()) continue;
    guesses[m].segment = segment;
    guesses[m].rule = "name";
    body[m] = it->second;
  }
  // Rigid clusters.
  const std::vector<int> named = [&] {
    std::vector<int> list;
    for (int m = 0; m < data.num_markers(); ++m) {
      if (body[m] >= 0) list.push_back(m);
    }
    return list;
  }();
  for (int m = 0; m < data.num_markers(); ++m) {
    if (body[m] >= 0) continue;
    double best_sd = options.rigid_tolerance_m;
    int partner = -1;
    for (int n : named) {
      double sum = 0, sum2 = 0;
      int count = 0;
      for (int k = 0; k < data.num_frames(); ++k) {
        if (!data.is_visible(k, m) || !data.is_visible(k, n)) continue;
        const double d = (data.position(k, m) - data.position(k, n)).norm();
        sum += d;
        sum2 += d * d;
        ++count;
      }
      if (count < 10) continue;
      const double mean = sum / count;
      const double sd = std::sqrt(std::max(0.0, sum2 / count - mean * mean));
      if (sd < best_sd) {
        best_sd = sd;
        partner = n;
      }
    }
    if (partner >= 0) {
      body[m] = body[partner];
      guesses[m].rule = "cluster with " + data.names[partner];
    }
  }
  // Nearest body after a coarse pose.
  std::vector<int> rest;
  for (int m = 0; m < data.num_markers(); ++m) {
    if (body[m] < 0) rest.push_back(m);
  }
  if (!rest.empty() && named.size() >= 3) {
    int best_frame = -1, best_count = 2;
    for (int k = 0; k < data.num_frames(); ++k) {
      int count = 0;
      for (int n : named) count += data.is_visible(k, n);
      if (count > best_count) {
        best_count = count;
        best_frame = k;
      }
    }
    if (best_frame >= 0) {
      std::string urdf_text, unread;
      if (!model.source().empty() && !io::ReadFileBytes(model.source(), &urdf_text, &unread)) urdf_text.clear();
      const std::vector<Eigen::Vector3d> centres = kinematics::SegmentCentres(model, urdf_text);
      std::vector<Eigen::Vector3d> x, y;
      for (int n : named) {
        if (!data.is_visible(best_frame, n)) continue;
        x.push_back(model.body(body[n]).X_RB * centres[body[n]]);
        y.push_back(data.position(best_frame, n));
      }
      Eigen::Matrix3d R;
      Eigen::Vector3d t;
      RigidFit(x, y, &R, &t);
      for (int m : rest) {
        if (!data.is_visible(best_frame, m)) continue;
        const Eigen::Vector3d p_R = R.transpose() * (data.position(best_frame, m) - t);
        double nearest = std::numeric_limits<double>::infinity();
        for (int b = 0; b < model.num_bodies(); ++b) {
          const double d = kinematics::DistanceFromBone(model, b, model.body(b).X_RB.inverse() * p_R);
          if (d < nearest) {
            nearest = d;
            body[m] = b;
          }
        }
        guesses[m].rule = "nearest body";
      }
    }
  }
  for (int m = 0; m < data.num_markers(); ++m) {
    if (body[m] >= 0) guesses[m].link = model.body(body[m]).name;
  }
  return guesses;
}

}  // namespace wavefit::core
