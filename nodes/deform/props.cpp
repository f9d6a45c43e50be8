// scaffold — deformation library. SPDX-License-Identifier: MIT
#include "nodes/deform/props.h"

#include <algorithm>
#include <cmath>

#include "nodes/deform/folds.h"

namespace scaffold::deform {

void place_props(const Mesh& original, const std::vector<uint16_t>& labels, const std::vector<uint16_t>& prop_of,
                 const std::vector<Parts::Prop>& props, std::vector<glm::vec3>& deformed) {
  const size_t V = original.vertex_count();
  if (props.empty() || prop_of.size() != V || labels.size() != V || deformed.size() != V) return;
  // Each part's turn from its body vertices (part_turns), the props counted as a part of their
  // own, past the last, so that they do not pull on their holders'.
  std::vector<uint16_t> body_labels = labels;
  uint16_t parts = 0;
  for (uint16_t l : labels) parts = std::max<uint16_t>(parts, l + 1);
  for (const auto& p : props) parts = std::max<uint16_t>(parts, p.part + 1);
  for (size_t v = 0; v < V; ++v)
    if (prop_of[v]) body_labels[v] = parts;
  const std::vector<double> turns = part_turns(original, deformed, body_labels, parts + 1u);
  for (size_t k = 0; k < props.size(); ++k) {
    const Parts::Prop& prop = props[k];
    if (prop.grip.empty()) continue;  // with_props grips every prop; a payload without one is left be
    const double c = std::cos(turns[prop.part]), s = std::sin(turns[prop.part]);
    // The grip, at rest and deformed.
    glm::dvec3 g0(0), g1(0);
    for (uint32_t v : prop.grip) g0 += glm::dvec3(original.positions[v]), g1 += glm::dvec3(deformed[v]);
    g0 /= double(prop.grip.size()), g1 /= double(prop.grip.size());
    for (size_t v = 0; v < V; ++v) {
      if (prop_of[v] != k + 1) continue;
      const glm::dvec3 d = glm::dvec3(original.positions[v]) - g0;
      deformed[v] = glm::vec3(g1 + glm::dvec3(c * d.x - s * d.y, s * d.x + c * d.y, d.z));
    }
  }
}

}  // namespace scaffold::deform
