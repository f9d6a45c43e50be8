// scaffold — mesh library. SPDX-License-Identifier: MIT
// Body parts from a mesh (paper section 4).
#pragma once

#include <string>
#include <vector>

#include "nodes/anatomy/anatomy.h"
#include "nodes/mesh/mesh.h"
#include "nodes/shape/values.h"

namespace scaffold {

// Parts from the mesh's own skin: each bone drives the part its name matches in the anatomy's
// bone patterns (a bone no pattern names drives its nearest named ancestor's part); a vertex's
// part weights are its skin weights summed per part, and its label the strongest part. The
// skeleton is the rig's joints, each bone from a joint to its child, driven by the joint's part.
// `warnings` lists the bones no pattern names. Throws std::runtime_error if the mesh has no
// skin or no bone matches.
Parts segment_from_skin(const Mesh& mesh, const anatomy::Anatomy& anatomy, std::vector<std::string>& warnings);

// Warns when `parts`, named by a skin's bones, have most of their sided parts on the other side of
// the body from the anatomy's (its left at -x, where a character facing +z has it at +x): the
// mesh faces away from +z in its file. (Placed by the embedding, or by a joints file's positions,
// the sides follow the mesh, and this cannot tell; check_facing looks at its feet.) Returns
// whether it warned.
bool check_sides(const Mesh& mesh, const Parts& parts, const anatomy::Anatomy& anatomy, std::vector<std::string>& warnings);

// Each part's front-view outline (paper 4 b): its vertices projected onto XY, their convex hull
// (CGAL), resampled at `samples` points at equal arc-length steps, with the part's anatomical
// direction in XY (Parts' axes on this mesh's part centres: the rule the sketch uses, so both
// sides agree, and on a deformed mesh the direction its parts now have). Throws
// std::runtime_error naming a part with fewer than three distinct projected points.
shape::Outlines part_hulls(const Mesh& mesh, const Parts& parts, int samples);

}  // namespace scaffold
