// scaffold — nodes. SPDX-License-Identifier: MIT
// LoadMesh: a mesh file into canonical space (+Y up, facing +Z).
#include "graph/schema.h"
#include "nodes/mesh/mesh_io.h"

namespace scaffold {
namespace {

const graph::NodeSchema& load_mesh_schema() {
  static const graph::NodeSchema s =
      graph::NodeSchema("LoadMesh", 31,
                        "Load a mesh (glTF, OBJ, PLY, OFF, STL, FBX, Collada, .X, .blend, IQM, MD2, ...) "
                        "into +Y-up, +Z-facing space, skinned meshes at their rest pose")
          .input_file("path", "the mesh file")
          .choice("up", "+y", {"+x", "-x", "+y", "-y", "+z", "-z"}, "the file's up axis")
          .choice("forward", "+z", {"+x", "-x", "+y", "-y", "+z", "-z"}, "the way the character faces in the file")
          .output("mesh", "Mesh", "the mesh, several meshes in the file merged into one")
          .reads_more_files()  // textures beside the mesh, an OBJ's .mtl, a .gltf's buffers
          .compute([](graph::NodeContext& ctx) {
            std::vector<std::string> side_files, not_kept;
            const std::string path = ctx.input_file("path");
            auto mesh = load_mesh(path, LoadOptions{ctx.string("up"), ctx.string("forward")}, &side_files, &not_kept);
            for (const auto& f : side_files) ctx.note_read(f);
            for (const auto& what : not_kept) ctx.warn(path + ": not kept: " + what);
            ctx.set_output("mesh", std::move(mesh));
          });
  return s;
}
const graph::NodeRegistration kRegistration(load_mesh_schema);

}  // namespace
}  // namespace scaffold
