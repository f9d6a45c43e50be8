// scaffold — deformation library. SPDX-License-Identifier: MIT
// The skeletal baseline the thesis compares against (Fig. 12): linear blend skinning where each
// part's bone is scaled and turned toward its target vector.
#pragma once

#include <vector>

#include "nodes/mesh/mesh.h"
#include "nodes/shape/values.h"

namespace scaffold::deform {

// Each part p maps its source vector's frame onto its target's (an affine map of the front view:
// turned, scaled along and across its axis, moved; depth scaled by the width ratio); a vertex
// blends the maps of its parts by Segment's smooth weights. Throws naming a part without vectors.
std::vector<glm::vec3> skin_baseline(const Mesh& mesh, const Parts& parts, const shape::ShapeVectors& source,
                                     const shape::ShapeVectors& target);

}  // namespace scaffold::deform
