// scaffold — deformation library. SPDX-License-Identifier: MIT
// Props (Parts::Prop) moved rigidly by a deformation of the body that holds them.
#pragma once

#include <vector>

#include "nodes/mesh/mesh.h"

namespace scaffold::deform {

// Puts each prop's vertices of `deformed` (on the prop: `prop_of`, Parts's) where its part takes
// it: the prop as at rest in `original`, turned about z by its part's turn in the front view (the
// turn that best takes the part's body vertices from `original` to `deformed`) about the mean of
// its grip, which goes where `deformed` puts the grip. Its size is kept: an axe does not grow
// with a thicker arm. Nothing happens without props.
void place_props(const Mesh& original, const std::vector<uint16_t>& labels, const std::vector<uint16_t>& prop_of,
                 const std::vector<Parts::Prop>& props, std::vector<glm::vec3>& deformed);
inline void place_props(const Mesh& original, const Parts& parts, std::vector<glm::vec3>& deformed) {
  place_props(original, parts.labels, parts.prop_of, parts.props, deformed);
}

}  // namespace scaffold::deform
