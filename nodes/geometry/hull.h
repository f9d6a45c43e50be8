// scaffold — geometry library. SPDX-License-Identifier: MIT
// Convex hulls of 2D point sets and the edges of a polygon that may meet, through CGAL (the one
// translation unit that includes it).
#pragma once

#include <functional>
#include <glm/glm.hpp>
#include <span>
#include <vector>

namespace scaffold::geometry {

// The convex hull, counter-clockwise, without repeated or collinear points. Fewer than three
// distinct points give what is there.
std::vector<glm::dvec2> convex_hull(std::span<const glm::dvec2> points);

// Every pair (i, j), i < j, of a closed polygon's edges (edge i from vertex i to the next) whose
// bounding boxes meet, each once: the pairs that can cross, found by CGAL's box intersection in
// O(n log n) and the pairs, where testing every pair is O(n squared) (an outline of 200,000
// points took 78 s).
void edges_that_may_meet(std::span<const glm::dvec2> polygon, const std::function<void(size_t, size_t)>& visit);

// `n` points at equal arc-length steps around a closed polygon, starting at its first vertex.
std::vector<glm::dvec2> resample_closed(std::span<const glm::dvec2> polygon, int n);

}  // namespace scaffold::geometry
