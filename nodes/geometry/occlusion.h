// scaffold — geometry library. SPDX-License-Identifier: MIT
// Does a straight segment cross a triangle mesh? Through CGAL's AABB tree, in the one translation
// unit that includes it.
#pragma once

#include <glm/glm.hpp>
#include <memory>
#include <span>

namespace scaffold::geometry {

class Occluder {
 public:
  // The triangles (`indices` in threes into `points`); degenerate ones are left out.
  Occluder(std::span<const glm::dvec3> points, std::span<const glm::uvec3> triangles);
  ~Occluder();
  Occluder(const Occluder&) = delete;
  Occluder& operator=(const Occluder&) = delete;
  // True if the open segment from `a` to `b` crosses any triangle.
  bool blocked(const glm::dvec3& a, const glm::dvec3& b) const;

 private:
  struct Tree;
  std::unique_ptr<Tree> tree_;
};

}  // namespace scaffold::geometry
