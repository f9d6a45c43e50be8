// scaffold — deformation library. SPDX-License-Identifier: MIT
// A mesh's blend shapes moved with a deformation of the mesh, so that a reshaped face still
// smiles and blinks: each offset turned and stretched as the surface around its vertex was.
#pragma once

#include "nodes/mesh/mesh.h"

namespace scaffold::deform {

// Carries each blend shape of `deformed` (a copy of `original`'s, its positions deformed and its
// normals recomputed) through the deformation: each vertex's offset by the deformation's gradient
// there, the linear map that best takes the places two rings of triangles around it from
// `original` to `deformed` in least squares (on a flat patch, its normal too). Copies of a vertex
// at one place (along a UV seam) share it. A deformation that is one affine map everywhere moves
// every offset on a curved surface exactly as it moves the mesh. A blend shape with normal offsets
// gets them anew: the normals of the deformed mesh with its offsets added, against those without.
// Nothing happens to a mesh without blend shapes. With `classes` (normal_classes of `original`),
// the normals are those compute_normals makes with them: smooth across the seams.
void follow_with_morphs(const Mesh& original, Mesh& deformed, const NormalClasses* classes = nullptr);

// The mesh's vertices with its blend shapes applied at their weights at `time` (seconds) of
// `animation` (keys interpolated linearly; before the first key and after the last, held), or at
// their weights at rest without one.
std::vector<glm::vec3> shaped(const Mesh& mesh, const Animation* animation = nullptr, float time = 0);

// What every deformer does once it has moved the vertices of `deformed` (a copy of `original`):
// check that every vertex went to a finite place, recompute the normals, move the skin's joints
// (follow_with_skin) and the blend shapes (follow_with_morphs). Throws std::runtime_error naming
// the parts (`parts` label the vertices) whose vertices did not: a target vector out of all
// proportion (a width of 1e300) would otherwise reach a file as NaN, which no reader takes.
void finish_deformation(const Mesh& original, const Parts& parts, Mesh& deformed);

}  // namespace scaffold::deform
