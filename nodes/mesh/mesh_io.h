// scaffold — mesh library. SPDX-License-Identifier: MIT
// Reading and writing meshes. glTF 2.0 through tinygltf; OBJ/PLY/OFF/STL through OpenMesh; FBX,
// Collada (.dae/.zae), .X, .blend, IQM, MD2 and the rest through Assimp, keeping bones and weights.
// Every loader returns the mesh in scaffold's canonical space (+Y up, facing +Z) after the
// up/forward conversion, with several meshes in one file merged into one, their world
// transforms applied, and a skinned mesh placed where its skeleton puts it at rest.
#pragma once

#include <cstdint>
#include <memory>
#include <string>
#include <utility>
#include <vector>

#include "nodes/mesh/mesh.h"

namespace scaffold {

// A file's axes, as LoadMesh and SaveMesh take them.
struct FileAxes {
  std::string up = "+y";       // the file's up axis: +x -x +y -y +z -z
  std::string forward = "+z";  // the way the character faces in the file
};
using LoadOptions = FileAxes;

// Loads any supported file. Throws std::runtime_error whose message starts with the path.
// `side_files`, if given, gets every other file the load read or looked for (textures beside the
// mesh, an OBJ's .mtl, a .gltf's buffers and images, what Assimp opened), absolute, so that a
// cache can tell when one changes.
// `not_kept`, if given, gets what of the file scaffold read past and does not keep, each once, so
// that nothing is lost unsaid: "a second set of texture coordinates (TEXCOORD_1)", "extension
// KHR_materials_clearcoat", "animation 'Walk': 2 channels of nodes that are not joints".
std::shared_ptr<Mesh> load_mesh(const std::string& path, const LoadOptions& options = {}, std::vector<std::string>* side_files = nullptr,
                                std::vector<std::string>* not_kept = nullptr);

// A mesh encoded for a file: its bytes, and the files that go beside it in its folder, by file
// name: an OBJ's .mtl, and the textures an OBJ or FBX names.
struct EncodedMesh {
  std::string bytes;
  std::vector<std::pair<std::string, std::string>> beside;
};

// Encodes a mesh for `path`'s extension (.glb, .gltf, .obj, .ply, .fbx, .stl). `parts`, if given, is written
// as glTF's `_PART` attribute and `extras.parts`, or as an OBJ group per part; the other formats
// leave them out (keeps_parts). Materials go into glTF (textures embedded), OBJ (a .mtl named
// after the file, `hero.mtl` for `hero.obj`, beside it) and FBX, each texture of those two as a
// file beside them, `hero_Skin.png`; PLY and STL leave them out. `axes` are the file's: an OBJ,
// PLY or STL is turned from canonical space into them, as LoadMesh turns it back. Throws
// std::runtime_error for an unsupported extension, a Parts value that does not fit the mesh, or
// axes other than canonical for glTF or FBX (whose axes are fixed by the format or named in the
// file); std::invalid_argument for a bad or parallel pair of axes.
// An FBX is binary (FBX 7.5, the form DCCs and engines write, which Blender reads) unless `fbx`
// asks for ASCII (which Autodesk's tools and Assimp read, and which diffs as text; Blender does not).
enum class FbxForm { Binary, Ascii };
EncodedMesh encode_mesh(const Mesh& mesh, const Parts* parts, const std::string& path, const FileAxes& axes = {},
                        FbxForm fbx = FbxForm::Binary);
// Whether encode_mesh writes parts into `path`'s format.
bool keeps_parts(const std::string& path);

// `bytes` as a data: URI ("data:image/png;base64,..."), base64 by tinygltf's encoder, the one a
// .gltf's embedded buffers use.
std::string data_uri(const std::string& mime, const std::string& bytes);

// True for the extensions encode_mesh writes.
bool can_write_mesh(const std::string& path);
// Those extensions, lower case: ".glb", ".gltf", ".obj", ".ply", ".fbx", ".stl".
const std::vector<std::string>& mesh_extensions_written();

// The axis change from a file's convention to scaffold's; throws std::invalid_argument for a
// bad or parallel pair. Exposed for tests.
glm::mat3 axis_conversion(const std::string& up, const std::string& forward);

namespace detail {
// "2 cameras ('Front', 'Side')", "1 object ('Sword')": how many things of a kind a file held, and
// their names (the unnamed left out; past `at_most` of them, "..."), for a LoadMesh warning.
std::string counted_names(size_t count, const std::string& kind, const std::vector<std::string>& names, size_t at_most = SIZE_MAX);
Mesh load_gltf(const std::string& path, std::vector<std::string>* side_files = nullptr, std::vector<std::string>* not_kept = nullptr);
// `name`: the mesh's and its node's (UTF-8).
std::string write_gltf(const Mesh& mesh, const Parts* parts, bool binary, const std::string& name);
Mesh load_assimp(const std::string& path, std::vector<std::string>* side_files = nullptr, std::vector<std::string>* not_kept = nullptr);
Mesh load_openmesh(const std::string& path, std::vector<std::string>* side_files = nullptr, std::vector<std::string>* not_kept = nullptr);
// Assimp exporter format ids: "obj", "plyb", "fbxa", "stlb"; an OBJ's .mtl and an OBJ's or FBX's
// textures are named after `stem`.
EncodedMesh write_assimp(const Mesh& mesh, const std::string& format_id, const Parts* parts = nullptr, const std::string& stem = "mesh");
}  // namespace detail

}  // namespace scaffold
