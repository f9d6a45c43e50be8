// scaffold — deformation library. SPDX-License-Identifier: MIT
// Flipped triangles, as Metrics counts them, and their repair after a warp.
#pragma once

#include <glm/glm.hpp>
#include <vector>

#include "nodes/mesh/mesh.h"

namespace scaffold::deform {

// Each part's turn in the front view from `original` to `deformed`: the rotation that best takes
// its vertices' XY positions about their centre to the deformed ones (least squares, 2D
// Procrustes), in radians.
std::vector<double> part_turns(const Mesh& original, const std::vector<glm::vec3>& deformed, const std::vector<uint16_t>& labels,
                               size_t part_count);

// The flipped triangles: those whose normal turned more than a right angle from where the turn of
// their part (their first vertex's) puts the original normal: a fold, not a limb turning with its
// part. `turns` as part_turns gives them.
std::vector<uint32_t> flipped_triangles(const Mesh& original, const std::vector<glm::vec3>& deformed, const std::vector<uint16_t>& labels,
                                        const std::vector<double>& turns);

// What repairing folds needs of a mesh, computed once with a warp's binding: vertices at one
// position welded (so that a seam cannot open), and each welded vertex's triangles (the mesh's)
// and neighbours.
struct FoldTopology {
  std::vector<int> weld;          // per mesh vertex, its welded vertex
  std::vector<int> vertex_of;     // per welded vertex, one mesh vertex at it
  std::vector<uint32_t> at_first, at;           // welded vertex -> every mesh vertex at it
  std::vector<uint32_t> tri_first, tri_of;      // welded vertex -> the triangles on it
  std::vector<int> nb_first, nb;                // welded vertex -> its welded neighbours
};
FoldTopology fold_topology(const Mesh& mesh);

// How far a fold repair may go.
enum class Unfold {
  None,     // leave the warp as it is
  Outline,  // keep every part's front-view outline: vertices on it move in depth only, and only
            // a fold's own vertices move (the drawing is followed as closely as without repair)
  All,      // also move outline vertices, and up to two rings around a fold that persists
            // (the fewest folds, parts a little less true to their drawing)
};

// Relaxes the folds a warp made: the vertices of flipped triangles (and, with Unfold::All and
// where a fold persists, rings around them) take the mean of their own and their neighbours'
// displacements, round after round, until no triangle is flipped or `rounds` have passed.
// Vertices away from folds do not move, nor do vertices the warp left where they were; a repair
// that ends with more folds than it began with is undone. Returns how many triangles are still
// flipped.
size_t relax_folds(const Mesh& original, const std::vector<uint16_t>& labels, size_t part_count, const FoldTopology& topology,
                   std::vector<glm::vec3>& deformed, Unfold how, int rounds = 60);

}  // namespace scaffold::deform
