// scaffold — geometry library. SPDX-License-Identifier: MIT
#include "nodes/geometry/triangle_tree.h"

#include <CGAL/AABB_traits.h>
#include <CGAL/AABB_tree.h>
#include <CGAL/AABB_triangle_primitive.h>
#include <CGAL/Simple_cartesian.h>

#include <algorithm>
#include <vector>

namespace scaffold::geometry {

namespace {
// Plain double arithmetic: a near miss either way only moves a vertex's heat source to a
// neighbouring bone, and exact predicates would cost several times as much per query.
using K = CGAL::Simple_cartesian<double>;
using Triangles = std::vector<K::Triangle_3>;
using Primitive = CGAL::AABB_triangle_primitive<K, Triangles::const_iterator>;
using AabbTree = CGAL::AABB_tree<CGAL::AABB_traits<K, Primitive>>;
K::Point_3 point(const glm::dvec3& p) { return {p.x, p.y, p.z}; }
glm::dvec3 vec(const K::Point_3& p) { return {p.x(), p.y(), p.z()}; }
}  // namespace

struct TriangleTree::Tree {
  Triangles triangles;
  std::vector<int> index;  // per kept triangle, its index in the input
  AabbTree tree;
};

TriangleTree::TriangleTree(std::span<const glm::dvec3> points, std::span<const glm::uvec3> triangles) : tree_(std::make_unique<Tree>()) {
  tree_->triangles.reserve(triangles.size());
  for (size_t i = 0; i < triangles.size(); ++i) {
    const auto& t = triangles[i];
    K::Triangle_3 tri(point(points[t.x]), point(points[t.y]), point(points[t.z]));
    if (!tri.is_degenerate()) tree_->triangles.push_back(tri), tree_->index.push_back(static_cast<int>(i));
  }
  tree_->tree.insert(tree_->triangles.cbegin(), tree_->triangles.cend());
  tree_->tree.build();
}

TriangleTree::~TriangleTree() = default;

bool TriangleTree::blocked(const glm::dvec3& a, const glm::dvec3& b) const {
  if (tree_->triangles.empty()) return false;
  return tree_->tree.do_intersect(K::Segment_3(point(a), point(b)));
}

TriangleTree::Nearest TriangleTree::nearest(const glm::dvec3& p) const {
  Nearest out;
  if (tree_->triangles.empty()) return out;
  const auto [q, it] = tree_->tree.closest_point_and_primitive(point(p));
  out.triangle = tree_->index[it - tree_->triangles.cbegin()];
  // The nearest point's barycentric coordinates, by least squares in the triangle's plane.
  const glm::dvec3 a = vec(it->vertex(0)), e1 = vec(it->vertex(1)) - a, e2 = vec(it->vertex(2)) - a, d = vec(q) - a;
  const double d11 = glm::dot(e1, e1), d12 = glm::dot(e1, e2), d22 = glm::dot(e2, e2), den = d11 * d22 - d12 * d12;
  const double u = den > 0 ? (d22 * glm::dot(d, e1) - d12 * glm::dot(d, e2)) / den : 0;
  const double v = den > 0 ? (d11 * glm::dot(d, e2) - d12 * glm::dot(d, e1)) / den : 0;
  out.bary = glm::clamp(glm::dvec3(1 - u - v, u, v), 0.0, 1.0);
  out.bary /= out.bary.x + out.bary.y + out.bary.z;
  return out;
}

}  // namespace scaffold::geometry
