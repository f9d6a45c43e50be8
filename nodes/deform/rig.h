// scaffold — deformation library. SPDX-License-Identifier: MIT
// A skinned mesh's joints moved with a deformation of the mesh, so that the reshaped character
// still animates: an elbow stays at the elbow of an arm drawn longer, a hip inside a hip drawn
// wider.
#pragma once

#include "nodes/mesh/mesh.h"

namespace scaffold::deform {

// Moves each joint of `deformed`'s skin (a copy of `original`'s) as the deformation from
// `original`'s positions to `deformed`'s moved the surface around it: by the affine map that best
// takes the rest positions of the vertices near the joint to their deformed ones, applied to the
// joint's place, and that map's rotation applied to the joint's frame. The fit is least squares
// over the vertices the joint's bones move (skinned to it, to the joint it hangs from or to one
// hanging from it), each weighted by that skin weight and by a Gaussian of its distance from the
// joint, as wide as 1.5 times the distance to the nearest of them; a joint with too few such
// vertices near it fits over every vertex, by distance alone. A deformation that is one affine map everywhere moves every joint exactly
// as it moves the mesh. The inverse bind matrices follow, being the rest frames' inverses (Skin).
// The skin's animations are retargeted onto the moved rig: each joint's rotation keys (relative to
// its parent) are kept, so the animation plays as authored, and each bone keeps its new length; a
// root's travel is scaled as its height above the mesh's lowest point was. Nothing happens to a
// mesh without a skin.
void follow_with_skin(const Mesh& original, Mesh& deformed);

// The joints' world frames at `time` (seconds) of `animation` (keys interpolated linearly,
// rotations along the shortest arc; before the first key and after the last, held), and the
// mesh's vertices skinned by them (linear blend skinning from the rest frames, by all of each
// vertex's influences, up to eight).
std::vector<glm::mat4> pose_at(const Skin& skin, const Animation& animation, float time);
std::vector<glm::vec3> skinned(const Mesh& mesh, const std::vector<glm::mat4>& joint_world);

}  // namespace scaffold::deform
