// scaffold — mesh library. SPDX-License-Identifier: MIT
#include "nodes/mesh/props.h"

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <cstring>
#include <map>
#include <numeric>
#include <stdexcept>
#include <tuple>

#include "nodes/geometry/triangle_tree.h"

namespace scaffold {

std::vector<uint8_t> prop_vertices(const Mesh& mesh, const std::vector<std::string>& materials) {
  std::vector<uint8_t> chosen(mesh.materials.size(), 0);
  for (const std::string& name : materials) {
    bool found = false;
    for (size_t m = 0; m < mesh.materials.size(); ++m)
      if (mesh.materials[m].name == name) chosen[m] = 1, found = true;
    if (!found) {
      // Each with how many triangles it covers, which tells a small prop from a body.
      std::vector<size_t> covers(mesh.materials.size(), 0);
      for (int32_t m : mesh.triangle_materials)
        if (m >= 0 && static_cast<size_t>(m) < covers.size()) ++covers[m];
      std::string names;
      for (size_t m = 0; m < mesh.materials.size(); ++m)
        names += (names.empty() ? "'" : ", '") + mesh.materials[m].name + "' (" + std::to_string(covers[m]) + " triangles)";
      throw std::runtime_error(mesh.source + ": props: no material is named '" + name + "'; " +
                               (names.empty() ? std::string("the mesh has no materials") : "its materials are " + names));
    }
  }
  // 1: on a prop's triangle; 2: on a body triangle too, which makes it the body's.
  std::vector<uint8_t> on(mesh.vertex_count(), 0);
  for (size_t i = 0; i < mesh.triangles.size(); ++i) {
    const int m = mesh.triangle_materials.empty() ? -1 : mesh.triangle_materials[i];
    const bool prop = m >= 0 && chosen[m];
    for (uint32_t v : {mesh.triangles[i].x, mesh.triangles[i].y, mesh.triangles[i].z}) on[v] |= prop ? 1 : 2;
  }
  size_t props = 0, body = 0;
  for (uint8_t& o : on) props += o == 1, body += o >= 2, o = o == 1;
  if (props > 0 && body == 0) throw std::runtime_error(mesh.source + ": props: the materials given cover the whole mesh, leaving no body");
  return on;
}

Mesh without_props(const Mesh& mesh, const std::vector<uint8_t>& on_prop, std::vector<uint32_t>& kept) {
  Mesh out;
  out.source = mesh.source;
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
  if (mesh.skin) {
    out.skin = mesh.skin;
    out.skin->joints.clear(), out.skin->weights.clear();
    take(mesh.skin->joints, out.skin->joints);
    take(mesh.skin->weights, out.skin->weights);
  }
  for (const auto& t : mesh.triangles)
    if (index[t.x] >= 0 && index[t.y] >= 0 && index[t.z] >= 0)
      out.triangles.emplace_back(uint32_t(index[t.x]), uint32_t(index[t.y]), uint32_t(index[t.z]));
  return out;
}

namespace {
// The props' pieces, each of one material: what its triangles connect, welded by position (a
// prop's UV seams split its vertices), and then what of one material touches or overlaps, by
// boxes grown by a hundredth of the mesh's height (an axe's blade is modelled apart from its
// handle; two swords of one material, one in each hand, stay two). Per vertex its piece, -1 off
// the props; `material_of` gets each piece's material.
std::vector<int> prop_pieces(const Mesh& mesh, const std::vector<uint8_t>& on_prop, double height, std::vector<std::string>& material_of) {
  std::vector<uint32_t> up(mesh.vertex_count());
  std::iota(up.begin(), up.end(), 0u);
  auto find = [&](uint32_t v) {
    while (up[v] != v) v = up[v] = up[up[v]];
    return v;
  };
  auto join = [&](uint32_t a, uint32_t b) { up[find(a)] = find(b); };
  std::vector<int> material(mesh.vertex_count(), -1);
  for (size_t i = 0; i < mesh.triangles.size(); ++i) {
    const glm::uvec3 t = mesh.triangles[i];
    if (!on_prop[t.x] || !on_prop[t.y] || !on_prop[t.z]) continue;
    join(t.x, t.y), join(t.y, t.z);
    for (uint32_t v : {t.x, t.y, t.z}) material[v] = mesh.triangle_materials.empty() ? -1 : mesh.triangle_materials[i];
  }
  std::map<std::tuple<float, float, float, int>, uint32_t> at;  // a position (and material) -> its first vertex
  for (uint32_t v = 0; v < mesh.vertex_count(); ++v) {
    if (!on_prop[v]) continue;
    const glm::vec3 p = mesh.positions[v];
    const auto [it, fresh] = at.try_emplace({p.x, p.y, p.z, material[v]}, v);
    if (!fresh) join(v, it->second);
  }
  struct Box {
    uint32_t root;
    int material;
    glm::vec3 lo, hi;
  };
  std::map<uint32_t, size_t> box_of;
  std::vector<Box> boxes;
  for (uint32_t v = 0; v < mesh.vertex_count(); ++v) {
    if (!on_prop[v]) continue;
    const uint32_t r = find(v);
    const auto [it, fresh] = box_of.try_emplace(r, boxes.size());
    if (fresh) boxes.push_back({r, material[v], mesh.positions[v], mesh.positions[v]});
    Box& b = boxes[it->second];
    b.lo = glm::min(b.lo, mesh.positions[v]), b.hi = glm::max(b.hi, mesh.positions[v]);
  }
  const float grow = static_cast<float>(0.01 * height);
  for (size_t a = 0; a < boxes.size(); ++a)
    for (size_t b = a + 1; b < boxes.size(); ++b)
      // With a thousand pieces or more (hair cards), one prop a material.
      if (boxes[a].material == boxes[b].material &&
          (boxes.size() > 1000 ||
           (glm::all(glm::lessThanEqual(boxes[a].lo - grow, boxes[b].hi)) && glm::all(glm::lessThanEqual(boxes[b].lo - grow, boxes[a].hi)))))
        join(boxes[a].root, boxes[b].root);
  std::vector<int> piece(mesh.vertex_count(), -1);
  std::map<uint32_t, int> number;
  for (uint32_t v = 0; v < mesh.vertex_count(); ++v) {
    if (!on_prop[v]) continue;
    const auto [it, fresh] = number.try_emplace(find(v), static_cast<int>(number.size()));
    if (fresh) material_of.push_back(material[v] >= 0 ? mesh.materials[material[v]].name : "");
    piece[v] = it->second;
  }
  return piece;
}
}  // namespace

Parts with_props(const Mesh& mesh, const Parts& body, const std::vector<uint32_t>& kept, const std::vector<uint8_t>& on_prop,
                 std::vector<std::string>& warnings) {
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
  std::vector<std::string> material_of;
  const std::vector<int> piece = prop_pieces(mesh, on_prop, height, material_of);
  if (material_of.empty()) return out;
  // Where each prop vertex is nearest the body (CGAL's AABB tree over the body's triangles).
  std::vector<glm::dvec3> points(kept.size());
  for (size_t k = 0; k < kept.size(); ++k) points[k] = glm::dvec3(mesh.positions[kept[k]]);
  std::vector<glm::uvec3> triangles;
  std::vector<int64_t> index(V, -1);
  for (size_t k = 0; k < kept.size(); ++k) index[kept[k]] = static_cast<int64_t>(k);
  for (const auto& t : mesh.triangles)
    if (index[t.x] >= 0 && index[t.y] >= 0 && index[t.z] >= 0)
      triangles.emplace_back(uint32_t(index[t.x]), uint32_t(index[t.y]), uint32_t(index[t.z]));
  const geometry::TriangleTree tree(points, triangles);
  struct Near {
    double distance;
    glm::uvec3 corners;  // body vertices (indices into the mesh)
    glm::dvec3 bary;
  };
  std::vector<std::vector<Near>> near(material_of.size());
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
  for (size_t k = 0; k < material_of.size(); ++k) {
    if (near[k].empty()) continue;
    const Near& closest = *std::min_element(near[k].begin(), near[k].end(), [](const Near& a, const Near& b) { return a.distance < b.distance; });
    const int corner = static_cast<int>(std::max_element(&closest.bary.x, &closest.bary.x + 3) - &closest.bary.x);
    Parts::Prop prop;
    prop.material = material_of[k];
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
      char far[96];
      std::snprintf(far, sizeof far, "%.3g (a twentieth of the mesh's height is %.3g)", closest.distance, 0.05 * height);
      warnings.push_back(mesh.source + ": the prop of material '" + prop.material + "' comes no nearer the body than " + far +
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

Parts segment_around_props(const Mesh& mesh, const std::vector<std::string>& materials, std::vector<std::string>& warnings,
                           const std::function<Parts(const Mesh& body)>& segment) {
  if (materials.empty()) return segment(mesh);
  const std::vector<uint8_t> on_prop = prop_vertices(mesh, materials);
  std::vector<uint32_t> kept;
  return with_props(mesh, segment(without_props(mesh, on_prop, kept)), kept, on_prop, warnings);
}

}  // namespace scaffold
