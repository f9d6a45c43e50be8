// scaffold — geometry library. SPDX-License-Identifier: MIT
// Convex hulls of 2D point sets, through CGAL (the one translation unit that includes it).
#pragma once

#include <glm/glm.hpp>
#include <span>
#include <vector>

namespace scaffold::geometry {

// The convex hull, counter-clockwise, without repeated or collinear points. Fewer than three
// distinct points give what is there.
std::vector<glm::dvec2> convex_hull(std::span<const glm::dvec2> points);

// `n` points at equal arc-length steps around a closed polygon, starting at its first vertex.
std::vector<glm::dvec2> resample_closed(std::span<const glm::dvec2> polygon, int n);

}  // namespace scaffold::geometry
