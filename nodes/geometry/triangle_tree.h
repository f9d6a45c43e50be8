// scaffold — geometry library. SPDX-License-Identifier: MIT
// Queries on a triangle mesh through CGAL's AABB tree, in the one translation unit that includes
// it: does a straight segment cross the mesh, and which triangle is nearest a point.
#pragma once

#include <glm/glm.hpp>
#include <memory>
#include <span>

namespace scaffold::geometry {

class TriangleTree {
 public:
  // The triangles (indices into `points`); degenerate ones are left out.
  TriangleTree(std::span<const glm::dvec3> points, std::span<const glm::uvec3> triangles);
  ~TriangleTree();
  TriangleTree(const TriangleTree&) = delete;
  TriangleTree& operator=(const TriangleTree&) = delete;
  // True if the open segment from `a` to `b` crosses any triangle.
  bool blocked(const glm::dvec3& a, const glm::dvec3& b) const;
  // The triangle nearest `p` (its index in the constructor's `triangles`) and the barycentric
  // coordinates of its point nearest `p`; index -1 if there is no triangle.
  struct Nearest {
    int triangle = -1;
    glm::dvec3 bary{0};
  };
  Nearest nearest(const glm::dvec3& p) const;

 private:
  struct Tree;
  std::unique_ptr<Tree> tree_;
};

}  // namespace scaffold::geometry
