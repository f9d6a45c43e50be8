// scaffold — nodes. SPDX-License-Identifier: MIT
// SaveMesh: writes a mesh atomically (.glb, .gltf, .obj, .ply, .fbx, .stl), with body parts as
// glTF's `_PART` attribute or an OBJ group per part when given, an OBJ's materials as a .mtl and
// texture files beside it, an FBX's textures as files beside it; an OBJ, PLY or STL in the axes
// given, as LoadMesh reads them. An unchanged output keeps its mtime.
#include <algorithm>
#include <set>
#include <sstream>

#include "graph/atomic_file.h"
#include "graph/schema.h"
#include "nodes/mesh/mesh_io.h"

namespace scaffold {
namespace {

const graph::NodeSchema& save_mesh_schema() {
  static const graph::NodeSchema s =
      graph::NodeSchema("SaveMesh", 20,
                        "Write a mesh to .glb/.gltf (normals, UVs, vertex colours, skin, animations, materials, blend shapes, `_PART`), .obj (with its .mtl and textures), .fbx (binary or ASCII: skin, animations, blend shapes, textures beside it), .ply or .stl, atomically")
          .input("mesh", "Mesh", "the mesh to write")
          .optional_input("parts", "Parts", "body parts: glTF's `_PART` vertex attribute, or an OBJ group per part")
          .output_file("path", "the file to write; the extension picks the format", mesh_extensions_written())
          .choice("up", "+y", {"+x", "-x", "+y", "-y", "+z", "-z"},
                  "the file's up axis, as LoadMesh's (.obj, .ply, .stl; glTF and FBX are +Y up)")
          .choice("forward", "+z", {"+x", "-x", "+y", "-y", "+z", "-z"},
                  "the way the character faces in the file, as LoadMesh's (.obj, .ply, .stl; glTF and FBX face +Z)")
          .choice("fbx", "binary", {"binary", "ascii"},
                  "an FBX's form: binary (FBX 7.5, the form DCCs and engines write, which Blender reads) or ascii (text that diffs, which Autodesk's tools and Assimp read and Blender does not)")
          .compute([](graph::NodeContext& ctx) {
            const std::string path = ctx.output_file("path");
            if (!can_write_mesh(path)) throw graph::NodeError(path + ": unsupported extension; use .glb, .gltf, .obj, .ply, .fbx or .stl");
            auto mesh = ctx.input<Mesh>("mesh");
            auto parts = ctx.input<Parts>("parts");
            if (parts && !keeps_parts(path))
              ctx.warn(path + ": parts are not written to this format; .glb and .gltf keep them as the _PART attribute, .obj as a group per part");
            const std::string ext = graph::lower_extension(path);
            if (mesh->metres_per_unit != 1 && (ext == ".obj" || ext == ".ply" || ext == ".stl")) {
              std::ostringstream unit;
              unit << mesh->metres_per_unit;
              ctx.warn(path + ": the mesh's unit is " + unit.str() + " m (its file's), which this format cannot say; a reader that takes "
                       "metres shows it " + (mesh->metres_per_unit < 1 ? "larger" : "smaller") + " than it is (.glb, .gltf and .fbx say it)");
            }
            if (!mesh->copyright.empty() && (ext == ".fbx" || ext == ".ply" || ext == ".stl"))
              ctx.warn(path + ": the file's copyright notice is not written to this format; .glb, .gltf and .obj keep it");
            if (!mesh->colors.empty() && ext == ".stl")
              ctx.warn(path + ": STL holds no vertex colours; .glb, .gltf, .fbx, .obj and .ply keep them");
            // An OBJ keeps a texture's offset and scale (the .mtl's -o and -s), not its rotation.
            if ((ext == ".obj" || ext == ".fbx") && std::any_of(mesh->materials.begin(), mesh->materials.end(), [&](const Material& m) {
                  for (const Texture* t : {&m.base_texture, &m.normal})
                    if (t->transformed() && (ext == ".fbx" || t->rotation != 0)) return true;
                  return false;
                }))
              ctx.warn(path + ": textures placed by a transform (KHR_texture_transform) are written without it" +
                       (ext == ".obj" ? std::string(" where it turns them (an OBJ keeps an offset and a scale)") : std::string()) +
                       "; .glb and .gltf keep it");
            if (ext != ".glb" && ext != ".gltf") {
              std::set<std::string> extensions;
              // (A glow's strength goes into an OBJ's Ke, at its full brightness.)
              for (const auto& m : mesh->materials)
                for (const auto& [name, json] : m.gltf_extensions)
                  if (!(ext == ".obj" && name == "KHR_materials_emissive_strength")) extensions.insert(name);
              std::string names;
              for (const auto& e : extensions) names += (names.empty() ? "" : ", ") + e;
              if (!names.empty()) ctx.warn(path + ": glTF material extensions are not written to this format (" + names + "); .glb and .gltf keep them");
              if (std::any_of(mesh->materials.begin(), mesh->materials.end(), [](const Material& m) {
                    const auto t = m.textures();
                    return std::any_of(t.begin(), t.end(), [](const Texture* x) { return !x->bytes.empty() && !x->sampled_by_default(); });
                  }))
                ctx.warn(path + ": textures' sampling (nearest filtering, clamped or mirrored wrapping) is not written to this format; .glb and .gltf keep it");
              if (!mesh->component_extras.empty() || (mesh->skin && !mesh->skin->joint_extras.empty()) ||
                  std::any_of(mesh->materials.begin(), mesh->materials.end(), [](const Material& m) { return !m.gltf_extras.empty(); }))
                ctx.warn(path + ": custom properties (glTF extras) of objects, joints and materials are not written to this format; .glb and .gltf keep them");
            }
            if (ext == ".obj" || ext == ".fbx") {
              std::string names;
              size_t count = 0;
              for (const auto& m : mesh->materials)
                for (const Texture* t : {&m.base_texture, &m.normal})  // what these formats write of a material
                  if (!t->bytes.empty() && !read_beside_obj_and_fbx(t->mime)) {
                    names += (count++ ? ", '" : "'") + m.name + "'";
                    break;
                  }
              if (count)
                ctx.warn(path + ": material" + (count == 1 ? " " + names + " has a KTX2 texture, which is" : "s " + names + " have KTX2 textures, which are") +
                         " not written (no OBJ or FBX reader reads KTX2); .glb and .gltf keep " + (count == 1 ? "it" : "them"));
            }
            // The file's objects (a body, its eyes, a sword), each a node of a .glb, an object of an
            // FBX and an `o` of an OBJ, but for an OBJ whose groups are the parts.
            if (const size_t objects = mesh_objects(*mesh, "").size(); objects >= 2 && (ext == ".ply" || ext == ".stl" || (ext == ".obj" && parts)))
              ctx.warn(path + ": the mesh's " + std::to_string(objects) + " objects are written as one" +
                       (ext == ".obj" ? std::string(", its groups the parts (without parts, an OBJ keeps each as an object)")
                                      : std::string("; .glb, .gltf, .fbx and .obj keep them apart")));
            if (!mesh->uvs1.empty() && (ext == ".obj" || ext == ".ply" || ext == ".stl"))
              ctx.warn(path + ": a second set of texture coordinates is not written to this format; .glb, .gltf and .fbx keep it");
            if (ext == ".fbx" && std::any_of(mesh->materials.begin(), mesh->materials.end(), [](const Material& m) {
                  return m.base_texture.uv_set == 1 || m.normal.uv_set == 1;
                }))
              ctx.warn(path + ": a texture looked up with the second set of texture coordinates is written as if with the first (Debian "
                       "12's Assimp writes no FBX texture's UV set); .glb and .gltf keep it");
            if (!mesh->morphs.empty() && (ext == ".obj" || ext == ".ply" || ext == ".stl"))
              ctx.warn(path + ": " + std::to_string(mesh->morphs.size()) + " blend shape" + (mesh->morphs.size() == 1 ? " is" : "s are") +
                       " not written to this format; .glb, .gltf and .fbx keep them");
            // What goes beside the file first (an OBJ's .mtl, textures), so that it never names a
            // file not yet written.
            const EncodedMesh encoded = encode_mesh(*mesh, parts.get(), path, FileAxes{ctx.string("up"), ctx.string("forward")},
                                                    ctx.string("fbx") == "ascii" ? FbxForm::Ascii : FbxForm::Binary);
            ctx.write_output("path", encoded.bytes, encoded.beside);
          });
  return s;
}
const graph::NodeRegistration kRegistration(save_mesh_schema);

}  // namespace
}  // namespace scaffold
