// scaffold — mesh library. SPDX-License-Identifier: MIT
#include "nodes/mesh/segment.h"

#include <algorithm>
#include <cmath>
#include <set>
#include <stdexcept>

#include "nodes/geometry/hull.h"

namespace scaffold {

Parts segment_from_skin(const Mesh& mesh, const anatomy::Anatomy& an, std::vector<std::string>& warnings) {
  if (!mesh.skin || mesh.skin->joint_count() == 0) throw std::runtime_error(mesh.source + ": the mesh has no skin to segment by");
  const Skin& skin = *mesh.skin;
  const size_t J = skin.joint_count(), P = an.parts.size(), V = mesh.vertex_count();
  // The part each joint's bone drives: its own pattern, else its nearest named ancestor's.
  std::vector<int> own(J), part(J, -1);
  std::vector<std::string> unnamed;
  for (size_t j = 0; j < J; ++j) {
    own[j] = an.part_of_bone(skin.joint_names[j]);
    if (own[j] < 0) unnamed.push_back(skin.joint_names[j]);
  }
  for (size_t j = 0; j < J; ++j)
    for (int k = static_cast<int>(j); k >= 0 && part[j] < 0; k = skin.parents[k]) part[j] = own[k];
  if (std::all_of(own.begin(), own.end(), [](int p) { return p < 0; }))
    throw std::runtime_error(mesh.source + ": no bone of its skin matches the bone patterns of anatomy '" + an.name + "'");
  if (!unnamed.empty()) {
    std::string list;
    for (const auto& n : unnamed) list += (list.empty() ? "" : ", ") + n;
    warnings.push_back(std::to_string(unnamed.size()) + " bone(s) match no pattern of anatomy '" + an.name +
                       "' and drive their nearest named ancestor's part: " + list);
  }
  Parts out;
  for (const auto& p : an.parts) out.names.push_back(p.name);
  out.labels.assign(V, 0);
  out.weights.assign(V * P, 0.f);
  size_t orphans = 0;
  const int root = an.root();
  for (size_t v = 0; v < V; ++v) {
    float* w = &out.weights[v * P];
    float total = 0;
    for (int k = 0; k < 4; ++k) {
      const float x = skin.weights[v][k];
      if (x <= 0) continue;
      const int p = part[skin.joints[v][k]];
      if (p < 0) continue;
      w[p] += x;
      total += x;
    }
    if (total <= 0) {  // bound to nothing we can name: the root part
      ++orphans;
      w[root] = 1;
      total = 1;
    }
    for (size_t p = 0; p < P; ++p) w[p] /= total;
    out.labels[v] = static_cast<uint16_t>(std::max_element(w, w + P) - w);
  }
  if (orphans) warnings.push_back(std::to_string(orphans) + " vertices are bound to no named bone and go to the root part '" + an.parts[root].name + "'");
  for (size_t j = 0; j < J; ++j) {
    out.joint_names.push_back(skin.joint_names[j]);
    out.joint_positions.push_back(glm::vec3(skin.rest_world[j][3]));
  }
  out.axes = anatomy::anatomical_axes(an);
  for (size_t j = 0; j < J; ++j)
    if (skin.parents[j] >= 0 && part[skin.parents[j]] >= 0) {
      out.bones.emplace_back(skin.parents[j], static_cast<int>(j));
      out.bone_parts.push_back(part[skin.parents[j]]);
    }
  return out;
}

bool check_sides(const Mesh& mesh, const Parts& parts, const anatomy::Anatomy& an, std::vector<std::string>& warnings) {
  const size_t P = an.parts.size();
  if (parts.labels.size() != mesh.vertex_count() || parts.names.size() != P) return false;
  std::vector<double> x(P, 0);
  std::vector<size_t> count(P, 0);
  for (size_t v = 0; v < mesh.vertex_count(); ++v) x[parts.labels[v]] += mesh.positions[v].x, ++count[parts.labels[v]];
  for (size_t p = 0; p < P; ++p) x[p] = count[p] ? x[p] / double(count[p]) : std::nan("");  // the character's left at +x, facing +z
  const std::vector<std::string> across = anatomy::limbs_across(an, x);
  if (across.empty()) return false;
  warnings.push_back(mesh.source + ": its parts " + anatomy::listed(across) + ", named by its bones, are each on the other side of the body from where anatomy '" +
                     an.name + "' has them, as a character seen from behind: it faces away from +z, and a sketch (a front view) would pull "
                     "each limb through the body. Give LoadMesh the axis it faces (forward = \"-z\" for a file whose character faces -z) "
                     "and check the before picture");
  return true;
}

shape::Outlines part_hulls(const Mesh& mesh, const Parts& parts, int samples) {
  if (parts.labels.size() != mesh.vertex_count())
    throw std::runtime_error("parts do not fit the mesh: " + std::to_string(parts.labels.size()) + " labels for " +
                             std::to_string(mesh.vertex_count()) + " vertices");
  const size_t P = parts.names.size();
  std::vector<std::vector<glm::dvec2>> pts(P);
  for (size_t v = 0; v < mesh.vertex_count(); ++v)
    if (!parts.on_prop(v)) pts[parts.labels[v]].emplace_back(mesh.positions[v].x, mesh.positions[v].y);
  const std::vector<glm::dvec3> directions = anatomy::directions_along(parts.axes, part_centres(mesh, parts));
  shape::Outlines out;
  out.space = "mesh";
  for (size_t p = 0; p < P; ++p) {
    const auto hull = geometry::convex_hull(pts[p]);
    if (hull.size() < 3)
      throw std::runtime_error("part '" + parts.names[p] + "' has " + std::to_string(hull.size()) +
                               " distinct projected point(s); a hull needs three (is the part missing from this mesh?)");
    shape::Outline o;
    o.name = parts.names[p];
    o.points = geometry::resample_closed(hull, samples);
    o.origin = mesh.source + " part '" + o.name + "'";
    // The part's anatomical direction in the front view, on this mesh.
    if (p < directions.size()) {
      const glm::dvec2 dir(directions[p]);
      if (glm::length(dir) > 1e-12) o.direction = glm::normalize(dir);
    }
    out.items.push_back(std::move(o));
  }
  return out;
}

}  // namespace scaffold
