// scaffold — deformation library. SPDX-License-Identifier: MIT
#include "nodes/deform/props.h"

#include <cmath>

namespace scaffold::deform {

void place_props(const Mesh& original, const std::vector<uint16_t>& labels, const std::vector<uint16_t>& prop_of,
                 const std::vector<Parts::Prop>& props, std::vector<glm::vec3>& deformed) {
  const size_t V = original.vertex_count();
  if (props.empty() || prop_of.size() != V || labels.size() != V || deformed.size() != V) return;
  for (size_t k = 0; k < props.size(); ++k) {
    const Parts::Prop& prop = props[k];
    // The part's turn: the angle of the least-squares rotation in xy between its body vertices
    // about their means, at rest and deformed (as folds.h's part_turns, the props left out).
    glm::dvec3 m0(0), m1(0);
    size_t n = 0;
    for (size_t v = 0; v < V; ++v)
      if (labels[v] == prop.part && !prop_of[v]) m0 += glm::dvec3(original.positions[v]), m1 += glm::dvec3(deformed[v]), ++n;
    if (n == 0) continue;
    m0 /= double(n), m1 /= double(n);
    double dot = 0, cross = 0;
    for (size_t v = 0; v < V; ++v)
      if (labels[v] == prop.part && !prop_of[v]) {
        const glm::dvec3 a = glm::dvec3(original.positions[v]) - m0, b = glm::dvec3(deformed[v]) - m1;
        dot += a.x * b.x + a.y * b.y, cross += a.x * b.y - a.y * b.x;
      }
    const double turn = std::atan2(cross, dot), c = std::cos(turn), s = std::sin(turn);
    // The grip, at rest and deformed (the part's middle, for a prop gripped nowhere).
    glm::dvec3 g0 = m0, g1 = m1;
    if (!prop.grip.empty()) {
      g0 = g1 = glm::dvec3(0);
      for (uint32_t v : prop.grip) g0 += glm::dvec3(original.positions[v]), g1 += glm::dvec3(deformed[v]);
      g0 /= double(prop.grip.size()), g1 /= double(prop.grip.size());
    }
    for (size_t v = 0; v < V; ++v) {
      if (prop_of[v] != k + 1) continue;
      const glm::dvec3 d = glm::dvec3(original.positions[v]) - g0;
      deformed[v] = glm::vec3(g1 + glm::dvec3(c * d.x - s * d.y, s * d.x + c * d.y, d.z));
    }
  }
}

}  // namespace scaffold::deform
