// scaffold — geometry library. SPDX-License-Identifier: MIT
// A coarser copy of a surface: CGAL's edge-collapse simplification, each collapse keeping one of
// the edge's ends where it was, so that the copy's vertices are a subset of the surface's.
#pragma once

#include <glm/glm.hpp>
#include <vector>

namespace scaffold::geometry {

struct Decimated {
  std::vector<uint32_t> kept;          // the input vertices that remain, ascending
  std::vector<glm::uvec3> triangles;   // between them, as indices into `kept`
};

// Collapses edges of the triangles (indices into `positions`), the one that least changes the
// surface first (Lindstrom-Turk), until about `target` vertices remain. A triangle CGAL cannot
// take (one that would make an edge non-manifold) is left out of the copy; vertices on no
// triangle are dropped.
Decimated decimate(const std::vector<glm::dvec3>& positions, const std::vector<glm::uvec3>& triangles, size_t target);

}  // namespace scaffold::geometry
