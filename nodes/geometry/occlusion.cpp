// scaffold — geometry library. SPDX-License-Identifier: MIT
#include "nodes/geometry/occlusion.h"

#include <CGAL/AABB_traits.h>
#include <CGAL/AABB_tree.h>
#include <CGAL/AABB_triangle_primitive.h>
#include <CGAL/Simple_cartesian.h>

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
}  // namespace

struct Occluder::Tree {
  Triangles triangles;
  AabbTree tree;
};

Occluder::Occluder(std::span<const glm::dvec3> points, std::span<const glm::uvec3> triangles) : tree_(std::make_unique<Tree>()) {
  tree_->triangles.reserve(triangles.size());
  for (const auto& t : triangles) {
    K::Triangle_3 tri(point(points[t.x]), point(points[t.y]), point(points[t.z]));
    if (!tri.is_degenerate()) tree_->triangles.push_back(tri);
  }
  tree_->tree.insert(tree_->triangles.cbegin(), tree_->triangles.cend());
  tree_->tree.build();
}

Occluder::~Occluder() = default;

bool Occluder::blocked(const glm::dvec3& a, const glm::dvec3& b) const {
  if (tree_->triangles.empty()) return false;
  return tree_->tree.do_intersect(K::Segment_3(point(a), point(b)));
}

}  // namespace scaffold::geometry
