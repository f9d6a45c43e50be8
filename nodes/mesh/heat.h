// scaffold — mesh library. SPDX-License-Identifier: MIT
// Bone-heat weights (Baran and Popovic 2007, section 4): each bone heats the vertices for which
// it is the nearest bone, and the heat diffuses over the surface.
#pragma once

#include <map>
#include <string>
#include <vector>

#include "nodes/anatomy/anatomy.h"
#include "nodes/mesh/mesh.h"

namespace scaffold {

// Joint positions by name, from a joints file: {"format": 1, "joints": {"neck": [x, y, z], ...}}.
// Throws std::runtime_error naming the file.
std::map<std::string, glm::vec3> load_joints(const std::string& text, const std::string& path);

// Throws std::runtime_error if `joints` lacks a joint the anatomy's skeleton template needs,
// naming `source` (the joints file), the anatomy line of the bone that needs it, and the nearest
// name `joints` has (most often the joint misspelt).
void require_joints(const anatomy::Anatomy& anatomy, const std::map<std::string, glm::vec3>& joints, const std::string& source);

// Parts by bone heat from the anatomy's skeleton template placed at `joints`: for every bone b,
// solve (-L + M H) w_b = M H p_b, with L the cotangent Laplacian, M the lumped vertex areas, H the
// heat (1 / d^2 to the nearest bone) and p_b the indicator of the vertices whose nearest bone is b;
// one sparse Cholesky factorisation serves every bone. With M, the system is the same at any scale
// (a mesh in centimetres or kilometres gets the same labels). Vertices at one position (UV seams)
// are welded for the solve; degenerate triangles are skipped. Throws naming a joint the template
// needs and the file lacks.
Parts segment_by_heat(const Mesh& mesh, const anatomy::Anatomy& anatomy, const std::map<std::string, glm::vec3>& joints,
                      std::vector<std::string>& warnings);

}  // namespace scaffold
