// scaffold — benchmarks. SPDX-License-Identifier: MIT
// Collada/human.zae at its own resolution and subdivided (each triangle into four at its edge
// midpoints), shared by the benchmark files; the subdivision is never timed.
#pragma once

#include "nodes/mesh/mesh.h"

namespace scaffold::bench {

// level 0: human.zae (15.6K vertices, 29K triangles); 1: 60K / 115K; 2: 235K / 461K.
const Mesh& human(int level);

}  // namespace scaffold::bench
