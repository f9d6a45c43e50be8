// scaffold — mesh library. SPDX-License-Identifier: MIT
// Format dispatch, the axis conversion into canonical space, and the checks every loaded mesh
// passes before any node sees it.
#include "nodes/mesh/mesh_io.h"

#include "graph/atomic_file.h"

#include <algorithm>
#include <cmath>
#include <glm/gtc/quaternion.hpp>
#include <filesystem>
#include <stdexcept>
#include <system_error>

namespace scaffold {
namespace fs = std::filesystem;

namespace {
using graph::lower_extension;

glm::vec3 axis(const std::string& name, const char* which) {
  static const std::pair<const char*, glm::vec3> table[] = {{"+x", {1, 0, 0}}, {"-x", {-1, 0, 0}}, {"+y", {0, 1, 0}},
                                                            {"-y", {0, -1, 0}}, {"+z", {0, 0, 1}}, {"-z", {0, 0, -1}}};
  for (const auto& [n, v] : table)
    if (name == n) return v;
  throw std::invalid_argument(std::string(which) + " must be one of +x -x +y -y +z -z, not '" + name + "'");
}

// A name as UTF-8, which glTF's JSON requires: as it is if it is UTF-8 already, else read as
// Latin-1, as files from older tools often are (regr01.obj's "Terraind\xe6k"). UTF-8 as RFC 3629
// has it, and as the JSON writer checks it: no overlong form, no surrogate, nothing past U+10FFFF
// (a name that passed a looser test stopped the .glb's writer; found by fuzzing).
std::string as_utf8(const std::string& name) {
  auto in = [](unsigned char c, unsigned lo, unsigned hi) { return c >= lo && c <= hi; };
  bool valid = true;
  for (size_t i = 0; i < name.size() && valid;) {
    const auto at = [&](size_t k) { return i + k < name.size() ? static_cast<unsigned char>(name[i + k]) : 0; };
    const unsigned char c = at(0);
    size_t n = 0;
    if (c < 0x80) n = 1;
    else if (in(c, 0xC2, 0xDF)) n = in(at(1), 0x80, 0xBF) ? 2 : 0;
    else if (in(c, 0xE0, 0xEF)) {
      const unsigned lo = c == 0xE0 ? 0xA0 : 0x80, hi = c == 0xED ? 0x9F : 0xBF;
      n = in(at(1), lo, hi) && in(at(2), 0x80, 0xBF) ? 3 : 0;
    } else if (in(c, 0xF0, 0xF4)) {
      const unsigned lo = c == 0xF0 ? 0x90 : 0x80, hi = c == 0xF4 ? 0x8F : 0xBF;
      n = in(at(1), lo, hi) && in(at(2), 0x80, 0xBF) && in(at(3), 0x80, 0xBF) ? 4 : 0;
    }
    valid = n > 0;
    i += n;
  }
  if (valid) return name;
  std::string out;
  for (unsigned char c : name) {
    if (c < 0x80) out += static_cast<char>(c);
    else out += static_cast<char>(0xC0 | (c >> 6)), out += static_cast<char>(0x80 | (c & 0x3F));
  }
  return out;
}

// Turns a mesh by `c`, a rotation taking axes to axes (every entry 0 or +-1, so exact in floats):
// its vertices, normals, blend shapes and skeleton at rest.
void turn(Mesh& m, const glm::mat3& c) {
  for (auto& p : m.positions) p = c * p;
  for (auto& n : m.normals) n = c * n;
  for (auto& t : m.morphs) {
    for (auto& d : t.positions) d = c * d;
    for (auto& d : t.normals) d = c * d;
  }
  if (m.skin) {
    for (auto& w : m.skin->rest_world) w = glm::mat4(c) * w;
    // A root joint's keys are in the mesh's space, and turn with it.
    const glm::quat q = glm::quat_cast(c);
    for (auto& a : m.animations)
      for (auto& t : a.tracks) {
        if (m.skin->parents[t.joint] >= 0) continue;
        for (auto& p : t.translations) p = c * p;
        for (auto& r : t.rotations) {
          const glm::quat turned = q * glm::quat(r.w, r.x, r.y, r.z);
          r = glm::vec4(turned.x, turned.y, turned.z, turned.w);
        }
      }
  }
}
}  // namespace

namespace detail {
std::string counted_names(size_t count, const std::string& kind, const std::vector<std::string>& names, size_t at_most) {
  std::string list;
  size_t listed = 0;
  for (const std::string& n : names) {
    if (n.empty()) continue;
    if (listed++ == at_most) {
      list += ", ...";
      break;
    }
    list += (list.empty() ? "" : ", ") + ("'" + n + "'");
  }
  return std::to_string(count) + " " + kind + (count == 1 ? "" : "s") + (list.empty() ? "" : " (" + list + ")");
}
}  // namespace detail

glm::mat3 axis_conversion(const std::string& up, const std::string& forward) {
  const glm::vec3 u = axis(up, "up"), f = axis(forward, "forward");
  if (std::abs(glm::dot(u, f)) > 0.5f) {
    // forward's default (+z) with a Z-up file: say what such files face.
    const std::string hint = u.z != 0 ? "; a Z-up file faces along y, Blender's and 3ds Max's -y: give forward = \"-y\" (or \"+y\")"
                                      : "; give a forward across up";
    throw std::invalid_argument("up '" + up + "' and forward '" + forward + "' are parallel" + hint);
  }
  // The character's left is up x forward; it maps to +X, up to +Y and forward to +Z. Rows of the
  // matrix are those three file-space directions (glm is column-major, hence the transpose).
  const glm::vec3 l = glm::cross(u, f);
  return glm::transpose(glm::mat3(l, u, f));
}

std::shared_ptr<Mesh> load_mesh(const std::string& path, const LoadOptions& options, std::vector<std::string>* side_files,
                                std::vector<std::string>* not_kept) {
  const glm::mat3 c = axis_conversion(options.up, options.forward);
  std::error_code ec;
  if (!fs::exists(path, ec)) throw std::runtime_error(path + ": no such file");
  if (fs::is_directory(path, ec)) throw std::runtime_error(path + ": is a folder, not a mesh file");
  if (fs::file_size(path, ec) == 0) throw std::runtime_error(path + ": the file is empty");

  const std::string ext = lower_extension(path);
  // A DCC's own scene, or a file that goes with a mesh, which no reader here (nor Assimp) reads:
  // say what it is and what to give instead, where Assimp says only that it has no reader.
  static const std::pair<const char*, const char*> kNotMeshes[] = {
      {".ma", "a Maya scene, which only Maya reads"},          {".mb", "a Maya scene, which only Maya reads"},
      {".max", "a 3ds Max scene, which only 3ds Max reads"},   {".c4d", "a Cinema 4D scene, which only Cinema 4D reads"},
      {".hip", "a Houdini scene, which only Houdini reads"},   {".hipnc", "a Houdini scene, which only Houdini reads"},
      {".usd", "a USD stage, which Debian 12's Assimp does not read"}, {".usda", "a USD stage, which Debian 12's Assimp does not read"},
      {".usdc", "a USD stage, which Debian 12's Assimp does not read"}, {".usdz", "a USD stage, which Debian 12's Assimp does not read"},
      {".abc", "an Alembic cache, which Assimp does not read"}, {".ztl", "a ZBrush tool, which only ZBrush reads"},
      {".zpr", "a ZBrush project, which only ZBrush reads"},   {".spp", "a Substance Painter project, which only Painter reads"}};
  for (const auto& [e, what] : kNotMeshes)
    if (ext == e)
      throw std::runtime_error(path + ": " + what + ": export the character from it as glTF (.glb), FBX or OBJ, and load that");
  if (ext == ".mtl") throw std::runtime_error(path + ": an OBJ's material library, not a mesh: load the .obj that names it");
  if (ext == ".bin") throw std::runtime_error(path + ": a .gltf's buffer, not a mesh on its own: load the .gltf that names it");
  Mesh m;
  std::vector<std::string> dropped;
  if (ext == ".gltf" || ext == ".glb") m = detail::load_gltf(path, side_files, &dropped);
  else if (ext == ".obj" || ext == ".ply" || ext == ".off" || ext == ".stl") m = detail::load_openmesh(path, side_files, &dropped);
  else m = detail::load_assimp(path, side_files, &dropped);
  for (auto& material : m.materials)
    for (Texture* t : material.textures()) {
      // A texture on a second set of texture coordinates the mesh does not have, where it has
      // one: that one. Assimp gives a Collada texture the set number the file names
      // (kwxport_test_vcolors.dae's only set is "set 1"), not the mesh's own channel.
      if (t->uv_set == 1 && m.uvs1.empty() && !m.uvs.empty()) t->uv_set = 0;
      // One on texture coordinates the mesh does not have at all colours nothing, and a glTF that
      // binds it is invalid.
      if (!t->bytes.empty() && (t->uv_set == 0 ? m.uvs.empty() : m.uvs1.empty())) {
        t->bytes.clear(), t->mime.clear();
        dropped.push_back("a texture of material '" + as_utf8(material.name) + "', on texture coordinates the mesh does not have");
      }
      // One in a format glTF does not hold (a game's .tga, a .bmp): as PNG, so that it goes into
      // every file SaveMesh writes and Render draws it. One that no reader takes is left out, its
      // UVs kept, so that it can be put back by hand.
      if (!t->bytes.empty() && t->mime.empty()) {
        try {
          t->bytes = texture_as_png(t->bytes);
          t->mime = "image/png";
        } catch (const std::exception& e) {
          t->bytes.clear();
          dropped.push_back("a texture of material '" + as_utf8(material.name) + "', which no reader could read (" + e.what() + ")");
        }
      }
    }
  if (not_kept)
    for (auto& what : dropped)
      if (std::find(not_kept->begin(), not_kept->end(), what) == not_kept->end()) not_kept->push_back(std::move(what));
  m.source = path;

  if (c != glm::mat3(1)) turn(m, c);
  // Every name a writer puts into a glTF's JSON, as UTF-8.
  for (auto& material : m.materials) material.name = as_utf8(material.name);
  for (auto& object : m.component_names) object = as_utf8(object);
  for (auto& shape : m.morphs) shape.name = as_utf8(shape.name);
  for (auto& animation : m.animations) animation.name = as_utf8(animation.name);
  m.copyright = as_utf8(m.copyright);
  for (auto& colour : m.colors) colour = clamp_colour(colour);  // a glTF's floats may stray out of 0 to 1
  if (m.skin)
    for (auto& joint : m.skin->joint_names) joint = as_utf8(joint);
  validate_mesh(m);
  // Unit normals; a blend shape's normal offsets are scaled with their vertex's normal, which
  // leaves the normal it gives (the sum, made unit, as glTF's readers take it) as it was.
  for (size_t v = 0; v < m.normals.size(); ++v) {
    const float l = glm::length(m.normals[v]);
    const bool unit = l > 0 && std::isfinite(l);
    m.normals[v] = unit ? m.normals[v] / l : glm::vec3(0);
    for (auto& t : m.morphs)
      if (unit && v < t.normals.size()) t.normals[v] /= l;
  }
  if (m.normals.empty() || std::any_of(m.normals.begin(), m.normals.end(), [](const glm::vec3& n) { return n == glm::vec3(0); }))
    compute_normals(m);
  return std::make_shared<Mesh>(std::move(m));
}

const std::vector<std::string>& mesh_extensions_written() {
  static const std::vector<std::string> all = {".glb", ".gltf", ".obj", ".ply", ".fbx", ".stl"};
  return all;
}

bool can_write_mesh(const std::string& path) {
  const auto& all = mesh_extensions_written();
  return std::find(all.begin(), all.end(), lower_extension(path)) != all.end();
}

bool keeps_parts(const std::string& path) {
  const std::string ext = lower_extension(path);
  return ext == ".glb" || ext == ".gltf" || ext == ".obj";
}

EncodedMesh encode_mesh(const Mesh& canonical, const Parts* parts, const std::string& path, const FileAxes& axes, FbxForm fbx) {
  const std::string ext = lower_extension(path);
  if (parts && parts->labels.size() != canonical.positions.size())
    throw std::runtime_error("parts do not fit the mesh: " + std::to_string(parts->labels.size()) + " labels for " +
                             std::to_string(canonical.positions.size()) + " vertices");
  const glm::mat3 c = axis_conversion(axes.up, axes.forward);
  const bool turned = c != glm::mat3(1);
  if (turned && (ext == ".glb" || ext == ".gltf"))
    throw std::runtime_error(path + ": a glTF file is +Y up and faces +Z by the glTF specification, and every glTF reader takes it so; "
                             "up and forward are for .obj, .ply and .stl files");
  if (turned && ext == ".fbx")
    throw std::runtime_error(path + ": an FBX file names its axes in its header (scaffold writes +Y up, facing +Z), and the "
                             "applications that read it turn it into their own; up and forward are for .obj, .ply and .stl files");
  // The inverse of LoadMesh's conversion: a rotation's inverse is its transpose.
  Mesh in_file_axes;
  if (turned) {
    in_file_axes = canonical;
    turn(in_file_axes, glm::transpose(c));
  }
  const Mesh& mesh = turned ? in_file_axes : canonical;
  // The object is named after the file, as an application that imports several shows them.
  const std::string stem = std::filesystem::path(path).stem().string();
  const std::string object = stem.empty() ? "mesh" : as_utf8(stem);
  if (ext == ".glb") return {detail::write_gltf(mesh, parts, true, object), {}};
  if (ext == ".gltf") return {detail::write_gltf(mesh, parts, false, object), {}};
  if (ext == ".obj") return detail::write_assimp(mesh, "obj", parts, stem);
  // Binary PLY unless the mesh has colours: Debian 12's Assimp 5.2 writes a binary PLY's colours
  // as floats under a header that says bytes, so no reader can read it (assimp issue #3827, fixed
  // in 5.4); its ASCII PLY is right.
  if (ext == ".ply") return detail::write_assimp(mesh, mesh.colors.empty() ? "plyb" : "ply");
  // FBX through Assimp's writer, binary unless asked, mended where Debian 12's Assimp errs (write_assimp).
  if (ext == ".fbx") return detail::write_assimp(mesh, fbx == FbxForm::Ascii ? "fbxa" : "fbx", nullptr, stem);
  if (ext == ".stl") return detail::write_assimp(mesh, "stlb");
  throw std::runtime_error(path + ": cannot write '" + ext + "' files; use .glb, .gltf, .obj, .ply, .fbx or .stl");
}

}  // namespace scaffold
