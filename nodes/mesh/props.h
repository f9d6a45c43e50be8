// scaffold — mesh library. SPDX-License-Identifier: MIT
// Props: the pieces of a mesh a part holds (a dwarf's axe, a shield), chosen by their materials.
// Segment cuts the body without them, so that an axe neither draws the arm's joints into it nor
// widens the hand's outline, and then gives each prop to the part that holds it (Parts::Prop).
#pragma once

#include <functional>
#include <string>
#include <vector>

#include "nodes/mesh/mesh.h"

namespace scaffold {

// Per vertex, 1 on a prop: on a triangle of one of `materials` and on none of another's. Throws,
// naming the mesh and listing its materials, for a name none of its materials has, or when the
// props would leave no body.
std::vector<uint8_t> prop_vertices(const Mesh& mesh, const std::vector<std::string>& materials);

// The mesh without its props (`on_prop`): what segmentation reads of it (positions, normals,
// triangles, the skin's weights, components). `kept` gets the mesh's vertex of each of its own.
Mesh without_props(const Mesh& mesh, const std::vector<uint8_t>& on_prop, std::vector<uint32_t>& kept);

// `body`, the parts of the mesh without its props, over the whole mesh: each connected piece of
// the props (of one material) becomes a Parts::Prop, held by the part nearest it and gripped at
// the body vertices near where it is nearest the body. Its vertices take that part's label and
// weight alone. A prop further than a twentieth of the mesh's height from the body is told in
// `warnings`: it follows its part from afar.
Parts with_props(const Mesh& mesh, const Parts& body, const std::vector<uint32_t>& kept, const std::vector<uint8_t>& on_prop,
                 std::vector<std::string>& warnings);

// Segment's way with props: `segment` run on `mesh` without the props of `materials` (on all of
// it without any), its parts then given the props (with_props).
Parts segment_around_props(const Mesh& mesh, const std::vector<std::string>& materials, std::vector<std::string>& warnings,
                           const std::function<Parts(const Mesh& body)>& segment);

}  // namespace scaffold
