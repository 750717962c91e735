#pragma once

// A URDF robot as MuJoCo 2.2 replays it. MuJoCo compiles URDF itself, but its import fixes the
// root link to the world and needs every mesh file: the URDF's visuals and mesh collisions are
// dropped first, and the compiled model, written back as MJCF, gets its tree wrapped in a body
// named after the root link with a free joint, so that an exported motion's root pose moves it.

#include <string>
#include <vector>

namespace wavefit::replay {

/// `urdf` without its <visual> elements and its <collision> elements of mesh geometry; `root`
/// receives the root link's name (the link that is no joint's child). `warnings` receives one
/// line per kind of element dropped. @returns false with an error ("line N: ...", "no root link").
bool StripUrdfForMujoco(const std::string& urdf, std::string* stripped, std::string* root,
                        std::vector<std::string>* warnings, std::string* error);

/// MJCF text as mj_saveLastXML writes it, its <worldbody> content moved into a body named `root`
/// with a free joint. @returns false with an error when there is no <worldbody>.
bool FreeTheRoot(const std::string& mjcf, const std::string& root, std::string* freed, std::string* error);

}  // namespace wavefit::replay
