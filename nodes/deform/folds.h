// scaffold — deformation library. SPDX-License-Identifier: MIT
// Flipped triangles, as Metrics counts them, and their repair after a warp.
#pragma once

#include <cmath>
#include <functional>
#include <memory>
#include <glm/glm.hpp>
#include <vector>

#include "nodes/geometry/decimate.h"
#include "nodes/mesh/mesh.h"
#include "nodes/mesh/surface.h"

namespace scaffold::deform {

// Each part's turn in the front view from `original` to `deformed`: the rotation that best takes
// its vertices' XY positions about their centre to the deformed ones (least squares, 2D
// Procrustes), in radians.
std::vector<double> part_turns(const Mesh& original, const std::vector<glm::vec3>& deformed, const std::vector<uint16_t>& labels,
                               size_t part_count);

// The flipped triangles: those whose normal turned more than a right angle from where the turn of
// their part puts the original normal: a fold, not a limb turning with its part. A triangle whose
// vertices lie in two or three parts is flipped only if that holds for each of their turns (it may
// turn with either side). `turns` as part_turns gives them.
std::vector<uint32_t> flipped_triangles(const Mesh& original, const std::vector<glm::vec3>& deformed, const std::vector<uint16_t>& labels,
                                        const std::vector<double>& turns);

struct TermMemo;  // folds.cpp
std::shared_ptr<TermMemo> new_term_memo();

// What repairing folds needs of a mesh, computed once with a warp's binding: vertices at one
// position welded (so that a seam cannot open), and each welded vertex's triangles (the mesh's)
// and neighbours.
struct FoldTopology {
  std::vector<int> weld;          // per mesh vertex, its welded vertex
  std::vector<int> vertex_of;     // per welded vertex, one mesh vertex at it
  std::vector<uint32_t> at_first, at;           // welded vertex -> every mesh vertex at it
  std::vector<uint32_t> tri_first, tri_of;      // welded vertex -> the triangles on it
  std::vector<int> nb_first, nb;                // welded vertex -> its welded neighbours
  std::vector<glm::vec3> rest_normal;           // per triangle, its normal at rest (not normalised)
  // What of each welded vertex's terms in the repair's energy depends on the mesh alone (its
  // edges' other ends, their triangles and weights: relax_folds), found for a vertex when a repair
  // first reaches it and kept for the repairs of the next edits. Not part of the topology's value:
  // never written to the cache, and shared by copies of it; a repair holds it while it runs (one
  // that finds it held makes its own).
  std::shared_ptr<TermMemo> terms = new_term_memo();
};
FoldTopology fold_topology(const Mesh& mesh);
FoldTopology fold_topology(const Mesh& mesh, const Surface& surface);  // make_surface(mesh)'s

// Per welded vertex (FoldTopology), whether it lies on its part's front-view outline: a vertex of
// `hulls[part]`, the convex hull of the part's vertices' XY. Under StWarp these land on the
// target's outline.
std::vector<uint8_t> outline_vertices(const Mesh& mesh, const std::vector<uint16_t>& labels, const FoldTopology& topology,
                                      const std::vector<std::vector<glm::dvec2>>& hulls);

// How far a fold repair may go.
enum class Unfold {
  None,     // leave the warp as it is
  Outline,  // hold every part's front-view outline (its vertices move in depth only) unless a fold
            // persists there: the drawing is followed as closely as the folds allow
  All,      // move outline vertices too
};

// From this many welded vertices on, a mesh counts as fine: a warp's folds on it are bands many
// edges wide. StWarp gives such a mesh a coarse copy (WarpOptions::coarse_from), and the repair
// no longer pulls a released outline vertex toward its drawing (relax_folds).
constexpr size_t kFineMeshVertices = 24000;

// A part's drawn outline in the front view, as its distance from `centre` at kAngles directions,
// direction(4 k / kAngles) for k = 0.. (empty: no drawing). The fold repair moves no vertex out of
// its part's drawing.
struct DrawnBound {
  static constexpr int kAngles = 720;
  glm::dvec2 centre{0};
  std::vector<float> radius;
  double inner = 0;  // the least radius: nearer the centre than this is inside
  // How far the drawing reaches from the centre toward `p` (linear between directions).
  double reach_toward(glm::dvec2 p) const;
  // Directions as places around a square, 0 to 4 (a pseudo-angle), and back.
  static double around(glm::dvec2 d);
  static glm::dvec2 direction(double around);
};

// Inline: the fold repair asks at every step. The floor of x (>= 0) is its integer part.
inline double DrawnBound::reach_toward(glm::dvec2 p) const {
  const double x = around(p - centre) / 4 * kAngles;
  const int whole = static_cast<int>(x);
  const int i = whole < kAngles ? whole : whole - kAngles, next = i + 1 < kAngles ? i + 1 : 0;  // selects, not divisions
  const double f = x - whole;
  return (1 - f) * radius[i] + f * radius[next];
}

// A direction's place around the square |x| + |y| = 1, from 0 to 4 counter-clockwise from +x:
// monotonic in the angle and free of trigonometry. One division and one select: on the upper half
// it is 1 - x / s (which is y / s where x >= 0), on the lower 3 + x / s (2 - y / s where x < 0),
// so no branch on the quadrant, which the fold repair's lookups could not predict.
inline double DrawnBound::around(glm::dvec2 d) {
  const double s = std::abs(d.x) + std::abs(d.y);
  if (s <= 0) return 0;
  const double u = d.x / s;
  return d.y >= 0 ? 1 - u : 3 + u;
}

// A coarser copy of a fine mesh's surface, on which the folds are repaired first (folds a warp
// makes cover the same area of the surface at any resolution, so on a fine mesh they are many
// edges wide, which the sweeps would take many rounds to cross): a subset of the welded vertices,
// each where it was, and triangles between them (decimate.h); and where each welded vertex of
// the fine mesh lies over it.
struct CoarseCopy {
  Mesh rest;                       // the copy at rest
  std::vector<uint32_t> vertex;    // per coarse vertex, a mesh vertex at it
  std::vector<uint16_t> labels;    // per coarse vertex, its part
  FoldTopology topology;           // of `rest`
  std::vector<uint8_t> outline;    // per coarse vertex, on its part's front outline
  std::vector<int> host;           // per welded vertex of the mesh, the coarse triangle nearest it (-1: none)
  std::vector<glm::vec3> bary;     // and the nearest point's barycentric coordinates in it
  // Derived from the above by index(): per coarse triangle the welded vertices over it (and their
  // `bary`, in the same order, read in turn as the copy's repair is carried down), and the copy's
  // mean edge length.
  std::vector<uint32_t> hosted_first, hosted;
  std::vector<glm::vec3> hosted_bary;
  float edge = 0;
  // Per coarse vertex, its frame at rest for carrying the repair down: the length of the sum of
  // its triangles' normals (0 where it has no frame: no neighbour, or a degenerate one) and the
  // frame's inverse (of that normal and its edge to its first neighbour).
  std::vector<float> rest_area;
  std::vector<glm::mat3> rest_frame_inverse;
  bool empty() const { return vertex.empty(); }
  void index();
  // Whether the copy is whole: its sizes agree and its indices are in range (a copy read from the
  // cache is checked once, before it is indexed and used).
  bool consistent(size_t welded) const;
};
// The copy at about `vertices` vertices of the mesh's welded `surface` (make_surface's); empty
// if that has fewer than three times as many.
CoarseCopy coarse_copy(const Mesh& mesh, const Surface& surface, const std::vector<uint16_t>& labels, const FoldTopology& topology,
                       const std::vector<uint8_t>& outline, size_t vertices);

// A vertex's parts and their shares in its warp: (part, share) pairs appended to `out`.
using SharesOf = std::function<void(uint32_t vertex, std::vector<std::pair<uint16_t, float>>& out)>;

// Repairs the folds a warp made. The energy: over the triangles around the folds, each edge's
// squared difference from a target edge, over the rest edge's length squared, so that a small
// triangle's shape counts as much as a big one's. A target is the warp's own edge, except on a
// flipped triangle (and, where a fold persists, the triangles around it), whose target is its
// rest edge turned as its vertices' parts turned (by their `shares_of` in the warp; else by its
// part's turn) and scaled as the warp scaled around it. Gauss-Seidel sweeps over the folds'
// vertices and rings around them lower it, round after round, until no triangle is flipped or
// the count stops falling; then each vertex of a fold that is left tries a few places (its
// neighbours' mean, halfway there, where the warp put it) and keeps the one with fewest of its
// triangles flipped. Vertices away from folds do not move, nor do vertices the warp left where
// they were (a part whose target is its source); with Unfold::Outline the `outline` vertices keep
// their x and y until a fold on them persists (on a mesh of fewer than kFineMeshVertices welded
// vertices, one released still pulls toward where the warp put it, in the first repair). No vertex moves
// out of its part's `drawn` outline (one the warp put outside moves no further beyond it, along
// the direction from the drawing's centre, than the warp put it), so that a repair near a wide
// neighbour's drawing does not widen the part. A repair that ends with more folds than it began with is undone. With a `coarse` copy
// and 1,000 folds or more, the folds are repaired on the copy first and each welded vertex moves
// as the copy moved beneath it (an outline vertex, with Unfold::Outline, in depth only); then the
// folds that are left are repaired on the mesh itself.
// A repair that leaves folds runs again from where it ended, until none is left or one is undone
// (twelve repairs at most); the parts' turns the flip test follows are taken from the warp, and again
// after the first repair. Last, the folds are judged by the parts' turns where the repairs left
// them, as Metrics judges them, and each vertex of a fold left tries places in depth alone (its x
// and y kept, so that the front view does not change; no further than two of its edges at rest
// or 0.3% of the mesh's diagonal). Returns how many triangles are still flipped, as
// flipped_triangles counts them with part_turns of the result.
//
// Written by hand: the repair runs at every sketch edit, so it must touch only the folds'
// neighbourhoods; a sparse solver over the same energy (Eigen's LDLT, tried) took 200-400 ms at
// 100K vertices.
size_t relax_folds(const Mesh& original, const std::vector<uint16_t>& labels, size_t part_count, const FoldTopology& topology,
                   const std::vector<uint8_t>& outline, const std::vector<DrawnBound>& drawn, std::vector<glm::vec3>& deformed,
                   Unfold how, const SharesOf& shares_of = {}, const CoarseCopy* coarse = nullptr);

}  // namespace scaffold::deform
