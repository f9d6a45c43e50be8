// scaffold — mesh library. SPDX-License-Identifier: MIT
// Automatic skeleton embedding: the anatomy's skeleton template placed inside a mesh, whatever
// skin it has, by landmarks on the surface (docs/segmentation.md says why this method).
#pragma once

#include <map>
#include <string>
#include <vector>

#include "nodes/anatomy/anatomy.h"
#include "nodes/mesh/mesh.h"

namespace scaffold {

// Joint positions for every joint of the anatomy's skeleton template, in mesh space:
//  1. the joints at the tips of the tree (the top of the head, hand and toe tips) go to the
//     mesh's extremities: a tip on the rest pose's midline to the farthest midline vertex in its
//     direction; the others to the persistent maxima of geodesic distance from the root joint's
//     place (and the farthest vertex in each tip's direction), matched by their rest positions;
//  2. the joints along each limb follow the loops of geodesic distance from its tip: each on the
//     line from the joint before through the centre of the loop 0.6 of the bone further, at the
//     bone's rest length, the limb's length corrected where the loop jumps (armpit, crotch);
//  3. the joints where limbs meet (pelvis, neck) and those between them (spine) go where the
//     rest pose puts them against the limbs' roots placed in 2 (a per-axis scale and offset,
//     fitted by least squares).
// The mesh is taken at unit size and its pieces (eyes, a separate head) joined to the largest,
// so the result does not depend on units, holes or components. Throws std::runtime_error naming
// the anatomy file if a joint has no rest position, or the mesh if it has too few extremities.
// A tip among `given` (a joints file's, in mesh space) is the surface vertex nearest it, and no
// other tip takes that extremity, so that the limb is embedded from where the TD put its end (an
// arm raised behind the head, whose hand the rest pose's matching would miss); the other joints
// given are the caller's to keep.
std::map<std::string, glm::vec3> embed_skeleton(const Mesh& mesh, const anatomy::Anatomy& anatomy, std::vector<std::string>& warnings,
                                                const std::map<std::string, glm::vec3>& given = {});

// Whether the mesh stands as the anatomy's rest pose does (+Y up, facing +Z), judged from the
// proportions of their boxes and what stands at their top and bottom: a warning appended to
// `warnings` if the mesh lies along x or z where the rest pose is upright, shows the rest pose's
// top and bottom the other way up (two pieces at the top and one at the bottom, for a humanoid),
// or is deeper than broad where the rest pose is broader than deep (or the other way round), as a
// file with another up or forward axis loads; with what to give LoadMesh. Nothing when the anatomy
// has no rest positions. Returns whether it warned.
bool check_orientation(const Mesh& mesh, const anatomy::Anatomy& anatomy, std::vector<std::string>& warnings);

// Whether a mesh that stands as the rest pose does faces +Z or away from it, which its box cannot
// tell: the rest pose's tips near the ground that point along z (a humanoid's toes, ahead of its
// ankles) against where the mesh's surface at that height lies along z from the surface over it
// (a foot's sole ahead of its shin). A warning appended where every one lies the other way, with
// what to give LoadMesh; nothing where the anatomy has no such tips (spider8), or the feet point
// down. For a mesh cut by the embedding or a joints file: a skinned one's bones tell it surer
// (check_sides).
void check_facing(const Mesh& mesh, const anatomy::Anatomy& anatomy, std::vector<std::string>& warnings);

}  // namespace scaffold
