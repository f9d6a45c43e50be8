// scaffold — geometry library. SPDX-License-Identifier: MIT
// CGAL's Surface_mesh_simplification, in the one translation unit that includes it. (OpenMesh's
// decimater, tried first, took 1.8 s at 58K vertices and 12 s at 230K, against CGAL's 0.6 and
// 3.5: every priority update looks properties up by dynamic_cast across its shared library.)
#include "nodes/geometry/decimate.h"

#include <CGAL/Simple_cartesian.h>
#include <CGAL/Surface_mesh.h>
#include <CGAL/Surface_mesh_simplification/Edge_collapse_visitor_base.h>
#include <CGAL/Surface_mesh_simplification/Policies/Edge_collapse/Count_stop_predicate.h>
#include <CGAL/Surface_mesh_simplification/Policies/Edge_collapse/LindstromTurk_cost.h>
#include <CGAL/Surface_mesh_simplification/edge_collapse.h>

namespace scaffold::geometry {
namespace {
using K = CGAL::Simple_cartesian<double>;
using SurfaceMesh = CGAL::Surface_mesh<K::Point_3>;
using VertexIndex = SurfaceMesh::Vertex_index;
namespace SMS = CGAL::Surface_mesh_simplification;

// An edge collapses onto one of its ends, left where it was.
struct KeepAnEnd {
  template <typename Profile>
  boost::optional<typename Profile::Point> operator()(const Profile& profile) const {
    return profile.p0();
  }
};

// Which input vertex each remaining vertex stands on: the one whose place the collapse kept.
struct Origins : SMS::Edge_collapse_visitor_base<SurfaceMesh> {
  SurfaceMesh::Property_map<VertexIndex, int> origin;
  int kept = -1;
  void OnCollapsing(const Profile& profile, const boost::optional<Point>&) { kept = origin[profile.v0()]; }
  void OnCollapsed(const Profile&, const VertexIndex& v) { origin[v] = kept; }
};
}  // namespace

Decimated decimate(const std::vector<glm::dvec3>& positions, const std::vector<glm::uvec3>& triangles, size_t target) {
  SurfaceMesh mesh;
  std::vector<VertexIndex> at;
  at.reserve(positions.size());
  for (const auto& p : positions) at.push_back(mesh.add_vertex(K::Point_3(p.x, p.y, p.z)));
  for (const auto& t : triangles) mesh.add_face(at[t.x], at[t.y], at[t.z]);  // a non-manifold one is refused
  Origins origins;
  origins.origin = mesh.add_property_map<VertexIndex, int>("v:origin", -1).first;
  for (size_t i = 0; i < at.size(); ++i) origins.origin[at[i]] = static_cast<int>(i);
  // A triangle mesh has about three edges per vertex.
  SMS::Count_stop_predicate<SurfaceMesh> stop(3 * target);
  // The collapse that least changes the surface first (Lindstrom and Turk's cost: the volume it
  // sweeps and the boundary it moves), so that the copy keeps its vertices where the surface
  // bends, a hand's fingers and a foot's heel, and spends few on a flat back. With the shortest
  // edge first, the copy's vertices were spread evenly: at 8,000 of them a hand was a mitten,
  // and a fine mesh's vertex there that followed the copy's repair (folds.h, CoarseCopy) folded
  // where the copy had none; the heavy sketch's edit at 104K vertices was left with 1,769 folds
  // after the carry, against 733 so, and took 34 ms, against 22.
  SMS::edge_collapse(mesh, stop, CGAL::parameters::get_cost(SMS::LindstromTurk_cost<SurfaceMesh>()).get_placement(KeepAnEnd()).visitor(origins));
  Decimated out;
  std::vector<std::pair<int, VertexIndex>> remaining;
  for (VertexIndex v : mesh.vertices())
    if (!mesh.is_isolated(v)) remaining.emplace_back(origins.origin[v], v);
  std::sort(remaining.begin(), remaining.end());
  auto index = mesh.add_property_map<VertexIndex, int>("v:index", -1).first;
  for (const auto& [o, v] : remaining) index[v] = static_cast<int>(out.kept.size()), out.kept.push_back(static_cast<uint32_t>(o));
  for (auto f : mesh.faces()) {
    glm::uvec3 t;
    int k = 0;
    for (VertexIndex v : CGAL::vertices_around_face(mesh.halfedge(f), mesh))
      if (k < 3) t[k++] = static_cast<uint32_t>(index[v]);
    if (k == 3) out.triangles.push_back(t);
  }
  return out;
}

}  // namespace scaffold::geometry
