// scaffold — deformation library. SPDX-License-Identifier: MIT
#include "nodes/deform/skin_baseline.h"

#include <stdexcept>

#include "nodes/deform/props.h"

namespace scaffold::deform {

std::vector<glm::vec3> skin_baseline(const Mesh& mesh, const Parts& parts, const shape::ShapeVectors& source,
                                     const shape::ShapeVectors& target) {
  const size_t P = parts.names.size(), V = mesh.vertex_count();
  if (parts.labels.size() != V || parts.weights.size() != V * P) throw std::runtime_error("parts do not fit the mesh");
  std::vector<shape::ShapeVector> src(P), dst(P);
  for (size_t p = 0; p < P; ++p) {
    const auto* s = source.find(parts.names[p]);
    const auto* t = target.find(parts.names[p]);
    if (!s || !t)
      throw std::runtime_error(shape::missing_part_message(parts.names[p], s ? "target vector" : "source vector", (s ? target : source).names(), parts.names));
    src[p] = *s, dst[p] = *t;
    // A part fitted the other way round in one of the two is turned end over end to match.
    if (s->reversed != t->reversed) dst[p].rotation += M_PI;
  }
  std::vector<double> zc;
  for (const auto& c : part_centres(mesh, parts)) zc.push_back(c.z);
  std::vector<glm::vec3> out(V);
  for (size_t v = 0; v < V; ++v) {
    if (parts.on_prop(v)) continue;  // placed rigidly below (place_props)
    const glm::dvec2 xy(mesh.positions[v].x, mesh.positions[v].y);
    glm::dvec3 acc(0);
    double total = 0;
    for (size_t p = 0; p < P; ++p) {
      const double w = parts.weights[v * P + p];
      if (w <= 0) continue;
      const glm::dvec2 q = dst[p].to_world(src[p].to_unit(xy));
      const double z = zc[p] + (mesh.positions[v].z - zc[p]) * dst[p].width / src[p].width;
      acc += w * glm::dvec3(q, z), total += w;
    }
    out[v] = glm::vec3(total > 0 ? acc / total : glm::dvec3(mesh.positions[v]));
  }
  place_props(mesh, parts, out);
  return out;
}

}  // namespace scaffold::deform
