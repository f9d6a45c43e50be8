// scaffold — mesh library. SPDX-License-Identifier: MIT
#include "nodes/mesh/props.h"

#include <algorithm>
#include <cmath>
#include <cstring>
#include <map>
#include <numeric>
#include <stdexcept>
#include <tuple>

#include "graph/diagnostics.h"
#include "nodes/geometry/triangle_tree.h"

namespace scaffold {

std::vector<uint16_t> prop_vertices(const Mesh& mesh, const std::vector<std::string>& names) {
  // Per material and per component, the name that chose it, plus one.
  std::vector<uint16_t> by_material(mesh.materials.size(), 0), by_component(mesh.component_names.size(), 0);
  for (size_t k = 0; k < names.size(); ++k) {
    bool found = false;
    for (size_t m = 0; m < mesh.materials.size(); ++m)
      if (mesh.materials[m].name == names[k] && !by_material[m]) by_material[m] = static_cast<uint16_t>(k + 1), found = true;
    for (size_t c = 0; c < mesh.component_names.size(); ++c)
      if (mesh.component_names[c] == names[k] && !by_component[c]) by_component[c] = static_cast<uint16_t>(k + 1), found = true;
    if (!found) {
      // Each with how many triangles it covers, which tells a small prop from a body.
      std::vector<size_t> of_material(mesh.materials.size(), 0), of_component(mesh.component_names.size(), 0);
      for (size_t i = 0; i < mesh.triangles.size(); ++i) {
        const int32_t m = mesh.triangle_materials.empty() ? -1 : mesh.triangle_materials[i];
        if (m >= 0 && static_cast<size_t>(m) < of_material.size()) ++of_material[m];
        const uint32_t c = mesh.components.empty() ? 0 : mesh.components[mesh.triangles[i].x];
        if (c < of_component.size()) ++of_component[c];
      }
      // Each name once, in the file's order, with the triangles of all it names.
      auto list = [](const auto& items, const std::vector<size_t>& counts, auto&& name_of) {
        std::vector<std::pair<std::string, size_t>> named;
        for (size_t i = 0; i < items.size(); ++i) {
          const std::string name = name_of(items[i]);
          if (name.empty()) continue;
          auto it = std::find_if(named.begin(), named.end(), [&](const auto& n) { return n.first == name; });
          if (it == named.end()) named.emplace_back(name, counts[i]);
          else it->second += counts[i];
        }
        std::string out;
        for (const auto& [name, count] : named)
          out += (out.empty() ? "'" : ", '") + name + "' (" + std::to_string(count) + (count == 1 ? " triangle)" : " triangles)");
        return out;
      };
      const std::string materials = list(mesh.materials, of_material, [](const Material& m) { return m.name; });
      const std::string meshes = list(mesh.component_names, of_component, [](const std::string& n) { return n; });
      throw std::runtime_error(mesh.source + ": props: no material or mesh is named '" + names[k] + "'; " +
                               (materials.empty() ? std::string("it has no named materials") : "its materials are " + materials) +
                               (meshes.empty() ? std::string(", and no named meshes") : "; its meshes are " + meshes));
    }
  }
  // On a prop's triangle (the name that chose it, plus one), unless also on a body triangle (-1).
  std::vector<int> on(mesh.vertex_count(), 0);
  for (size_t i = 0; i < mesh.triangles.size(); ++i) {
    const int32_t m = mesh.triangle_materials.empty() ? -1 : mesh.triangle_materials[i];
    const uint32_t c = mesh.components.empty() ? UINT32_MAX : mesh.components[mesh.triangles[i].x];
    uint16_t chosen = m >= 0 && static_cast<size_t>(m) < by_material.size() ? by_material[m] : 0;
    if (!chosen && c < by_component.size()) chosen = by_component[c];
    for (uint32_t v : {mesh.triangles[i].x, mesh.triangles[i].y, mesh.triangles[i].z})
      on[v] = !chosen || on[v] < 0 ? -1 : on[v] == 0 ? chosen : on[v];
  }
  std::vector<uint16_t> out(mesh.vertex_count(), 0);
  size_t props = 0, body = 0;
  for (size_t v = 0; v < out.size(); ++v) out[v] = on[v] > 0 ? static_cast<uint16_t>(on[v]) : 0, props += on[v] > 0, body += on[v] < 0;
  if (props > 0 && body == 0) throw std::runtime_error(mesh.source + ": props: the materials and meshes given cover the whole mesh, leaving no body");
  return out;
}

Mesh without_props(const Mesh& mesh, const std::vector<uint16_t>& on_prop, std::vector<uint32_t>& kept) {
  Mesh out;
  out.source = mesh.source;
  out.metres_per_unit = mesh.metres_per_unit;
  kept.clear();
  std::vector<int64_t> index(mesh.vertex_count(), -1);
  for (uint32_t v = 0; v < mesh.vertex_count(); ++v)
    if (!on_prop[v]) index[v] = static_cast<int64_t>(kept.size()), kept.push_back(v);
  auto take = [&](const auto& all, auto& some) {
    if (all.size() != mesh.vertex_count()) return;
    some.reserve(kept.size());
    for (uint32_t v : kept) some.push_back(all[v]);
  };
  take(mesh.positions, out.positions);
  take(mesh.normals, out.normals);
  take(mesh.components, out.components);
  out.component_names = mesh.component_names;
  out.component_extras = mesh.component_extras;
  if (mesh.skin) {
    out.skin = mesh.skin;
    out.skin->joints.clear(), out.skin->weights.clear(), out.skin->more_joints.clear(), out.skin->more_weights.clear();
    take(mesh.skin->joints, out.skin->joints);
    take(mesh.skin->weights, out.skin->weights);
    take(mesh.skin->more_joints, out.skin->more_joints);
    take(mesh.skin->more_weights, out.skin->more_weights);
  }
  for (const auto& t : mesh.triangles)
    if (index[t.x] >= 0 && index[t.y] >= 0 && index[t.z] >= 0)
      out.triangles.emplace_back(uint32_t(index[t.x]), uint32_t(index[t.y]), uint32_t(index[t.z]));
  return out;
}

namespace {
// The props' pieces, each chosen by one name: what its triangles connect, welded by position (a
// prop's UV seams split its vertices), and then what that name chose that touches or overlaps
// it, by boxes grown by a hundredth of the mesh's height (an axe's blade is modelled apart from its
// handle; two swords of one material, one in each hand, stay two). Per vertex its piece, -1 off
// the props; `chosen_by` gets each piece's name's index in prop_vertices's.
std::vector<int> prop_pieces(const Mesh& mesh, const std::vector<uint16_t>& on_prop, double height, std::vector<uint16_t>& chosen_by) {
  std::vector<uint32_t> up(mesh.vertex_count());
  std::iota(up.begin(), up.end(), 0u);
  auto find = [&](uint32_t v) {
    while (up[v] != v) v = up[v] = up[up[v]];
    return v;
  };
  auto join = [&](uint32_t a, uint32_t b) { up[find(a)] = find(b); };
  for (const auto& t : mesh.triangles)
    if (on_prop[t.x] && on_prop[t.x] == on_prop[t.y] && on_prop[t.y] == on_prop[t.z]) join(t.x, t.y), join(t.y, t.z);
  std::map<std::tuple<float, float, float, uint16_t>, uint32_t> at;  // a position (and name) -> its first vertex
  for (uint32_t v = 0; v < mesh.vertex_count(); ++v) {
    if (!on_prop[v]) continue;
    const glm::vec3 p = mesh.positions[v];
    const auto [it, fresh] = at.try_emplace({p.x, p.y, p.z, on_prop[v]}, v);
    if (!fresh) join(v, it->second);
  }
  struct Box {
    uint32_t root;
    uint16_t name;
    glm::vec3 lo, hi;
  };
  std::map<uint32_t, size_t> box_of;
  std::vector<Box> boxes;
  for (uint32_t v = 0; v < mesh.vertex_count(); ++v) {
    if (!on_prop[v]) continue;
    const uint32_t r = find(v);
    const auto [it, fresh] = box_of.try_emplace(r, boxes.size());
    if (fresh) boxes.push_back({r, on_prop[v], mesh.positions[v], mesh.positions[v]});
    Box& b = boxes[it->second];
    b.lo = glm::min(b.lo, mesh.positions[v]), b.hi = glm::max(b.hi, mesh.positions[v]);
  }
  const float grow = static_cast<float>(0.01 * height);
  for (size_t a = 0; a < boxes.size(); ++a)
    for (size_t b = a + 1; b < boxes.size(); ++b)
      // With a thousand pieces or more (hair cards), one prop a name.
      if (boxes[a].name == boxes[b].name &&
          (boxes.size() > 1000 ||
           (glm::all(glm::lessThanEqual(boxes[a].lo - grow, boxes[b].hi)) && glm::all(glm::lessThanEqual(boxes[b].lo - grow, boxes[a].hi)))))
        join(boxes[a].root, boxes[b].root);
  std::vector<int> piece(mesh.vertex_count(), -1);
  std::map<uint32_t, int> number;
  for (uint32_t v = 0; v < mesh.vertex_count(); ++v) {
    if (!on_prop[v]) continue;
    const auto [it, fresh] = number.try_emplace(find(v), static_cast<int>(number.size()));
    if (fresh) chosen_by.push_back(static_cast<uint16_t>(on_prop[v] - 1));
    piece[v] = it->second;
  }
  return piece;
}
}  // namespace

Parts with_props(const Mesh& mesh, const Mesh& body_mesh, const Parts& body, const std::vector<uint32_t>& kept,
                 const std::vector<uint16_t>& on_prop, const std::vector<std::string>& names, std::vector<std::string>& warnings) {
  const size_t V = mesh.vertex_count(), P = body.names.size();
  Parts out = body;
  out.labels.assign(V, 0);
  out.weights.assign(V * P, 0.0f);
  for (size_t k = 0; k < kept.size(); ++k) {
    out.labels[kept[k]] = body.labels[k];
    std::copy_n(&body.weights[k * P], P, &out.weights[kept[k] * P]);
  }
  float lo = mesh.positions[0].y, hi = lo;
  for (const auto& p : mesh.positions) lo = std::min(lo, p.y), hi = std::max(hi, p.y);
  const double height = hi - lo;
  std::vector<uint16_t> chosen_by;
  const std::vector<int> piece = prop_pieces(mesh, on_prop, height, chosen_by);
  if (chosen_by.empty()) return out;
  // A part the body has no vertex of was a prop (BCN_Epileptic.X's 'Head' mesh, its head): every
  // part needs its own outline downstream.
  std::vector<size_t> count(P, 0);
  for (uint16_t l : body.labels) ++count[l];
  for (size_t p = 0; p < P; ++p)
    if (count[p] == 0) {
      std::string given;
      for (uint16_t k : chosen_by)
        if (given.find("'" + names[k] + "'") == std::string::npos) given += (given.empty() ? "'" : ", '") + names[k] + "'";
      throw std::runtime_error(mesh.source + ": props: with " + given + " cut away, part '" + body.names[p] +
                               "' has no vertices left: a body part cannot be a prop");
    }
  // Where each prop vertex is nearest the body (CGAL's AABB tree over the body's triangles).
  const std::vector<glm::dvec3> points(body_mesh.positions.begin(), body_mesh.positions.end());
  const std::vector<glm::uvec3>& triangles = body_mesh.triangles;
  const geometry::TriangleTree tree(points, triangles);
  struct Near {
    double distance;
    glm::uvec3 corners;  // body vertices (indices into the mesh)
    glm::dvec3 bary;
  };
  std::vector<std::vector<Near>> near(chosen_by.size());
  for (uint32_t v = 0; v < V; ++v) {
    if (piece[v] < 0) continue;
    const glm::dvec3 p(mesh.positions[v]);
    const auto n = tree.nearest(p);
    if (n.triangle < 0) continue;
    const glm::uvec3 t = triangles[n.triangle];
    const glm::uvec3 corners(kept[t.x], kept[t.y], kept[t.z]);
    const glm::dvec3 at = n.bary.x * points[t.x] + n.bary.y * points[t.y] + n.bary.z * points[t.z];
    near[piece[v]].push_back({glm::length(p - at), corners, n.bary});
  }
  out.prop_of.assign(V, 0);
  for (size_t k = 0; k < chosen_by.size(); ++k) {
    // Every prop vertex has a nearest body triangle: prop_vertices leaves a body with triangles.
    const Near& closest = *std::min_element(near[k].begin(), near[k].end(), [](const Near& a, const Near& b) { return a.distance < b.distance; });
    const glm::dvec3 b = closest.bary;
    const int corner = b.x >= b.y && b.x >= b.z ? 0 : b.y >= b.z ? 1 : 2;  // the body vertex nearest it
    Parts::Prop prop;
    prop.name = names[chosen_by[k]];
    prop.part = out.labels[closest.corners[corner]];
    // The grip: the holder's vertices at the body triangles nearest the prop where it comes within
    // a fiftieth of the height of its closest: a fist round a handle, not the thigh the blade
    // hangs by.
    const double reach = closest.distance + 0.02 * height;
    for (const Near& n : near[k])
      if (n.distance <= reach)
        for (int c = 0; c < 3; ++c)
          if (out.labels[n.corners[c]] == prop.part) prop.grip.push_back(n.corners[c]);
    std::sort(prop.grip.begin(), prop.grip.end());
    prop.grip.erase(std::unique(prop.grip.begin(), prop.grip.end()), prop.grip.end());
    if (closest.distance > 0.05 * height) {
      warnings.push_back(mesh.source + ": prop '" + prop.name + "' comes no nearer the body than " + graph::brief_number(closest.distance) +
                         " (a twentieth of the mesh's height is " + graph::brief_number(0.05 * height) + ")" +
                         "; it follows part '" + out.names[prop.part] + "', the nearest, from there");
    }
    out.props.push_back(std::move(prop));
    const uint16_t id = static_cast<uint16_t>(out.props.size());
    for (uint32_t v = 0; v < V; ++v)
      if (piece[v] == static_cast<int>(k)) {
        out.prop_of[v] = id;
        out.labels[v] = out.props.back().part;
        out.weights[size_t(v) * P + out.props.back().part] = 1.0f;
      }
  }
  return out;
}

Parts segment_around_props(const Mesh& mesh, const std::vector<std::string>& names, std::vector<std::string>& warnings,
                           const std::function<Parts(const Mesh& body)>& segment) {
  if (names.empty()) return segment(mesh);
  const std::vector<uint16_t> on_prop = prop_vertices(mesh, names);
  std::vector<uint32_t> kept;
  const Mesh body = without_props(mesh, on_prop, kept);
  return with_props(mesh, body, segment(body), kept, on_prop, names, warnings);
}

}  // namespace scaffold
