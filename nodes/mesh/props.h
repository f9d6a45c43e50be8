// scaffold — mesh library. SPDX-License-Identifier: MIT
// Props: the pieces of a mesh a part holds (a dwarf's axe, a shield), chosen by the names of their
// materials or of the file's meshes (its nodes, as a DCC names its objects). Segment cuts the body
// without them, so that an axe neither draws the arm's joints into it nor widens the hand's
// outline, and then gives each prop to the part that holds it (Parts::Prop).
#pragma once

#include <functional>
#include <string>
#include <vector>

#include "nodes/mesh/mesh.h"

namespace scaffold {

// Per vertex, the name in `names` that chose it plus one, 0 on the body: a vertex is a prop's if
// it is on a triangle whose material, or whose mesh (Mesh::component_names), has one of the names,
// and on no other triangle. Throws, naming the mesh and listing its materials and meshes, for a
// name none of them has, or when the props would leave no body.
std::vector<uint16_t> prop_vertices(const Mesh& mesh, const std::vector<std::string>& names);

// The mesh without its props (`on_prop`): what segmentation reads of it (positions, normals,
// triangles, the skin's weights, components). `kept` gets the mesh's vertex of each of its own.
Mesh without_props(const Mesh& mesh, const std::vector<uint16_t>& on_prop, std::vector<uint32_t>& kept);

// `body`, the parts of `body_mesh` (the mesh without its props, without_props), over the whole
// mesh: each connected piece of the props (of one name) becomes a Parts::Prop, held by the part
// nearest it and gripped at the body vertices near where it is nearest the body. Its vertices take that part's label and
// weight alone. A prop further than a twentieth of the mesh's height from the body is told in
// `warnings`: it follows its part from afar. Throws, naming the mesh, if a part has no body
// vertices (a body part was given as a prop).
Parts with_props(const Mesh& mesh, const Mesh& body_mesh, const Parts& body, const std::vector<uint32_t>& kept,
                 const std::vector<uint16_t>& on_prop, const std::vector<std::string>& names, std::vector<std::string>& warnings);

// Segment's way with props: `segment` run on `mesh` without the props `names` choose (on all of
// it without any), its parts then given the props (with_props).
Parts segment_around_props(const Mesh& mesh, const std::vector<std::string>& names, std::vector<std::string>& warnings,
                           const std::function<Parts(const Mesh& body)>& segment);

}  // namespace scaffold
