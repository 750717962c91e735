#include "kinematics/limbs.h"

#include <algorithm>
#include <cctype>
#include <sstream>

namespace wavefit::kinematics {
namespace {

bool HasSideToken(const std::string& name) {
  std::string lower = name;
  std::transform(
      lower.begin(), lower.end(), lower.begin(), [](unsigned char c) { return std::tolower(c); });
  std::stringstream stream(lower);
  std::string token;
  while (std::getline(stream, token, '_')) {
    if (token == "l" || token == "r" || token == "left" || token == "right") return true;
  }
  return false;
}

}  // namespace

std::vector<Limb> FindLimbs(const Model& model) {
  const int num_bodies = model.num_bodies();
  // Top body of the limb each body belongs to, -1 for none (parents precede children).
  std::vector<int> top(num_bodies, -1);
  bool any = false;
  for (int b = 1; b < num_bodies; ++b) {
    const int parent = model.body(b).parent;
    if (top[parent] >= 0) {
      top[b] = top[parent];
    } else if (HasSideToken(model.body(b).name)) {
      top[b] = b;
      any = true;
    }
  }
  if (!any) {  // no side names: one limb per child joint of the root
    for (int b = 1; b < num_bodies; ++b)
      top[b] = model.body(b).parent == 0 ? b : top[model.body(b).parent];
  }
  std::vector<Limb> limbs;
  std::vector<int> limb_of(num_bodies, -1);
  for (int b = 1; b < num_bodies; ++b) {
    if (top[b] == b) {
      limb_of[b] = static_cast<int>(limbs.size());
      limbs.push_back(Limb{model.body(b).name, {}, {}});
    }
  }
  for (int b = 1; b < num_bodies; ++b) {
    if (top[b] >= 0 && model.body(b).joint >= 0)
      limbs[limb_of[top[b]]].dofs.push_back(model.joint(model.body(b).joint).dof);
  }
  for (int m = 0; m < model.num_markers(); ++m) {
    const int b = model.markers()[m].body;
    if (b >= 0 && top[b] >= 0) limbs[limb_of[top[b]]].markers.push_back(m);
  }
  return limbs;
}

}  // namespace wavefit::kinematics
