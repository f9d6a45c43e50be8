// scaffold — mesh library. SPDX-License-Identifier: MIT
// A coarser copy of a surface: OpenMesh's decimater, which keeps a subset of the vertices where
// they were (each step collapses an edge into one of its ends).
#pragma once

#include <glm/glm.hpp>
#include <vector>

namespace scaffold {

struct Decimated {
  std::vector<uint32_t> kept;          // the input vertices that remain, ascending
  std::vector<glm::uvec3> triangles;   // between them, as indices into `kept`
};

// Collapses edges of the triangles (indices into `positions`), shortest first, until about
// `target` vertices remain, never flipping a face. A triangle OpenMesh cannot take (one that
// would make an edge non-manifold) is left out of the coarse copy; vertices on no triangle are
// dropped.
Decimated decimate(const std::vector<glm::dvec3>& positions, const std::vector<glm::uvec3>& triangles, size_t target);

}  // namespace scaffold
