// scaffold — geometry library. SPDX-License-Identifier: MIT
#include "nodes/geometry/hull.h"

#include <CGAL/Exact_predicates_inexact_constructions_kernel.h>
#include <CGAL/box_intersection_d.h>
#include <CGAL/convex_hull_2.h>

#include <iterator>

namespace scaffold::geometry {

using K = CGAL::Exact_predicates_inexact_constructions_kernel;

std::vector<glm::dvec2> convex_hull(std::span<const glm::dvec2> points) {
  std::vector<K::Point_2> in;
  in.reserve(points.size());
  for (const auto& p : points) in.emplace_back(p.x, p.y);
  std::vector<K::Point_2> out;
  CGAL::convex_hull_2(in.begin(), in.end(), std::back_inserter(out));
  std::vector<glm::dvec2> hull;
  hull.reserve(out.size());
  for (const auto& p : out) hull.emplace_back(p.x(), p.y());
  return hull;
}

void edges_that_may_meet(std::span<const glm::dvec2> polygon, const std::function<void(size_t, size_t)>& visit) {
  using Box = CGAL::Box_intersection_d::Box_with_info_d<double, 2, size_t>;  // closed boxes: touching ones meet
  const size_t n = polygon.size();
  std::vector<Box> boxes;
  boxes.reserve(n);
  for (size_t i = 0; i < n; ++i) {
    const glm::dvec2 a = polygon[i], b = polygon[(i + 1) % n];
    boxes.emplace_back(CGAL::Bbox_2(std::min(a.x, b.x), std::min(a.y, b.y), std::max(a.x, b.x), std::max(a.y, b.y)), i);
  }
  CGAL::box_self_intersection_d(boxes.begin(), boxes.end(),
                                [&](const Box& a, const Box& b) { visit(std::min(a.info(), b.info()), std::max(a.info(), b.info())); });
}

std::vector<glm::dvec2> resample_closed(std::span<const glm::dvec2> poly, int n) {
  std::vector<double> len(poly.size() + 1, 0);
  for (size_t i = 0; i < poly.size(); ++i) len[i + 1] = len[i] + glm::length(poly[(i + 1) % poly.size()] - poly[i]);
  const double total = len.back();
  std::vector<glm::dvec2> out;
  if (total <= 0) return out;
  size_t seg = 0;
  for (int k = 0; k < n; ++k) {
    const double at = total * k / n;
    while (seg + 1 < poly.size() && len[seg + 1] < at) ++seg;
    const double span = len[seg + 1] - len[seg];
    const double u = span > 0 ? (at - len[seg]) / span : 0;
    out.push_back(poly[seg] + u * (poly[(seg + 1) % poly.size()] - poly[seg]));
  }
  return out;
}

}  // namespace scaffold::geometry
