// scaffold — benchmarks. SPDX-License-Identifier: MIT
// Collada/human.zae at its own resolution and subdivided (each triangle into four at its edge
// midpoints), shared by the benchmark files; the subdivision is never timed.
#pragma once

#include <memory>
#include <string>

#include "nodes/anatomy/anatomy.h"
#include "nodes/mesh/mesh.h"
#include "nodes/shape/values.h"

namespace scaffold::bench {

// level 0: human.zae (15.6K vertices, 29K triangles); 1: 60K / 115K; 2: 235K / 461K.
const Mesh& human(int level);

// X/BCN_Epileptic.X (3,014 vertices, skinned, 54 joints) at level 0, subdivided as `human` (its
// skin weights averaged at the midpoints) at the levels above.
const Mesh& bcn(int level);

// Level 1 with the quarter of its triangles furthest to the character's left subdivided once
// more: about 100K vertices, the size the deformation targets are set for. The triangles along the
// subdivided region's edge are split to match, so the mesh has no hanging vertices (an earlier
// version's cracks cut the surface there, and the segmentation and the warp fell apart along them).
const Mesh& human_100k();

// Each part's vector fitted to its front outline (Hull + FitVector): a mesh's source vectors.
shape::ShapeVectors part_vectors(const Mesh& mesh, const Parts& parts);

// A sketch from graphs/sketches (heavy, heroic, cartoon, posed) fitted onto the mesh as LoadSketch
// fits it: its outlines in mesh space and the vectors FitVector fits to them.
struct Sketch {
  std::shared_ptr<shape::Outlines> outlines;
  shape::ShapeVectors vectors;
};
Sketch sketch_on(const std::string& name, const Mesh& mesh, const Parts& parts, const anatomy::Anatomy& anatomy);

}  // namespace scaffold::bench
