// scaffold — mesh library. SPDX-License-Identifier: MIT
// A mesh's surface as the segmentation methods need it: at unit height about its centre (so that
// nothing depends on the file's units), vertices at one position welded (UV seams), and the edge
// graph for geodesic distances.
#pragma once

#include <glm/glm.hpp>
#include <limits>
#include <vector>

#include "nodes/mesh/mesh.h"

namespace scaffold {

struct Surface {
  glm::dvec3 mid{0};      // the mesh's bounding-box centre
  double height = 1;      // and its Y extent: positions here are (p - mid) / height
  std::vector<int> weld;  // per mesh vertex, its welded vertex
  std::vector<glm::dvec3> pos;            // per welded vertex
  std::vector<glm::uvec3> triangles;      // in welded vertices; degenerate ones left out
  size_t degenerate = 0;                  // how many were left out
  // The edge graph, compressed rows: the neighbours of v are adj[first[v] .. first[v + 1]).
  std::vector<int> first, adj;
  std::vector<double> length;             // per entry of adj
  glm::dvec3 to_unit(const glm::vec3& p) const { return (glm::dvec3(p) - mid) / height; }
  glm::vec3 to_mesh(const glm::dvec3& p) const { return glm::vec3(p * height + mid); }
};

Surface make_surface(const Mesh& mesh);

// The surface's connected pieces over its edges (vertices on no triangle belong to none): per
// welded vertex its piece, -1 for none, and each piece's vertices and area.
struct Pieces {
  std::vector<int> of;
  std::vector<std::vector<int>> members;
  std::vector<double> area;
  size_t largest() const;  // by area: the body, not the piece with the most vertices
};
Pieces find_pieces(const Surface& s);

// Connects every connected piece of the edge graph (eyes, teeth, a separate head) to the largest
// one by an edge between their closest vertices, so that geodesic distances reach everywhere.
// Returns how many pieces were joined.
size_t bridge_components(Surface& s);

// Dijkstra's geodesic distances over the edge graph from `sources` (all at 0); with `previous`,
// each vertex's predecessor on its shortest path (-1 at a source or where nothing reaches).
// With a `limit`, only vertices within it are reached (the rest stay infinite), so that a
// neighbourhood costs what it covers.
std::vector<double> geodesic(const Surface& s, const std::vector<int>& sources, std::vector<int>* previous = nullptr,
                             double limit = std::numeric_limits<double>::infinity());

}  // namespace scaffold
