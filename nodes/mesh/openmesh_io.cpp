// scaffold — mesh library. SPDX-License-Identifier: MIT
// OBJ, PLY, OFF and STL through OpenMesh; the one translation unit that includes it.
#include <OpenMesh/Core/IO/MeshIO.hh>
#include <OpenMesh/Core/Mesh/TriMesh_ArrayKernelT.hh>
#include <OpenMesh/Core/System/omstream.hh>
#include <algorithm>
#include <cmath>
#include <array>
#include <filesystem>
#include <map>
#include <mutex>
#include <set>
#include <stdexcept>
#include <tuple>

#include "graph/atomic_file.h"
#include "nodes/mesh/file_check.h"
#include "nodes/mesh/mesh_io.h"
#include "nodes/render/image_plugin.h"

namespace scaffold::detail {
namespace {

struct Traits : OpenMesh::DefaultTraits {
  using Point = OpenMesh::Vec3f;
  using Normal = OpenMesh::Vec3f;
  using TexCoord2D = OpenMesh::Vec2f;
  using Color = OpenMesh::Vec4f;  // a PLY's bytes scaled to 0 to 1
  VertexAttributes(OpenMesh::Attributes::Normal | OpenMesh::Attributes::TexCoord2D | OpenMesh::Attributes::Color);
  HalfedgeAttributes(OpenMesh::Attributes::TexCoord2D | OpenMesh::Attributes::PrevHalfedge);
};
using OMesh = OpenMesh::TriMesh_ArrayKernelT<Traits>;

// OpenMesh reports to its own streams (the OBJ writer even announces every file it writes); keep
// that out of the user's output and turn what its reader complains about into our error text.
// The streams are OpenMesh's globals, turned once to a buffer of ours, and each read (one at a
// time) takes what was written since it began: its disconnect() does not free what connect()
// made, so connecting at every read leaked (found by fuzzing, under LeakSanitizer).
struct QuietOpenMesh {
  std::ostringstream& errors = buffer();
  QuietOpenMesh() { errors.str(""), errors.clear(); }

 private:
  static std::ostringstream& buffer() {
    static std::ostringstream kept;
    static const bool turned = [] {
      omlog().disable();
      omout().disable();
      omerr().disconnect(std::cerr);
      return omerr().connect(kept);
    }();
    (void)turned;
    return kept;
  }
};

// The materials of the libraries an OBJ names (`mtllib a.mtl b.mtl`), beside it; each library
// goes into `side_files`, found or not, and one not found into `not_kept`.
std::map<std::string, MtlMaterial> material_libraries(const std::string& path, const ObjTriangles& obj, std::vector<std::string>* side_files,
                                                      std::vector<std::string>* not_kept) {
  std::map<std::string, MtlMaterial> out;
  for (const std::string& name : obj.libraries) {
    const std::string text = file_beside(path, name, side_files);
    if (text.empty() && not_kept) not_kept->push_back("the materials of '" + name + "', which is not beside the mesh");
    out.merge(mtl_materials(text));
  }
  return out;
}

// Whether a picture is grey throughout (a bump map's heights), not a normal map's colours; false
// for one that cannot be read (load_mesh says so).
bool grey_picture(const std::string& bytes) {
  const std::string mime = image_mime(bytes);
  render::Image image;
  try {
    image = mime.empty() ? render::decode_image(texture_as_png(bytes), ".png") : render::decode_image(bytes, image_extension(mime));
  } catch (const std::exception&) {
    return false;
  }
  if (image.channels < 3) return true;
  for (size_t i = 0; i + 2 < image.pixels.size(); i += image.channels)
    if (std::abs(image.pixels[i] - image.pixels[i + 1]) > 2 / 255.0f || std::abs(image.pixels[i] - image.pixels[i + 2]) > 2 / 255.0f)
      return false;
  return true;
}

}  // namespace

Mesh load_openmesh(const std::string& path, std::vector<std::string>* side_files, std::vector<std::string>* not_kept) {
  const std::string bytes = graph::read_file(path);
  const std::string ext = graph::lower_extension(path);
  check_mesh_file(path, bytes, ext);
  const bool obj = ext == ".obj";
  const ObjTriangles file_triangles = obj ? obj_triangles(bytes) : ObjTriangles{};
  const std::map<std::string, MtlMaterial> library = material_libraries(path, file_triangles, side_files, not_kept);
  OMesh om;
  om.request_vertex_normals();
  om.request_vertex_texcoords2D();
  om.request_halfedge_texcoords2D();
  om.request_vertex_colors();
  if (obj) om.request_face_texture_index();  // the .mtl's map_Kd, per face
  OpenMesh::IO::Options opt = OpenMesh::IO::Options::VertexNormal | OpenMesh::IO::Options::VertexTexCoord |
                              OpenMesh::IO::Options::FaceTexCoord | OpenMesh::IO::Options::VertexColor;
  {
    // OpenMesh's readers are one object each for the whole process, which keep what they read
    // (the OBJ reader its last .mtl's materials) and report through one global stream: one read
    // at a time, as LoadMesh nodes run in parallel.
    static std::mutex one_read;
    std::lock_guard<std::mutex> reading(one_read);
    QuietOpenMesh quiet;
    if (!OpenMesh::IO::read_mesh(om, path, opt)) {
      std::string why = quiet.errors.str();
      while (!why.empty() && (why.back() == '\n' || why.back() == ' ')) why.pop_back();
      throw std::runtime_error(path + ": cannot read" + (why.empty() ? "" : ": " + why));
    }
  }
  Mesh out;
  out.source = path;
  // (OpenMesh says it read an STL's texture coordinates, which STL has none of, and leaves them
  // uninitialised: every run wrote other UVs, and other bytes.)
  const bool face_uv = opt.check(OpenMesh::IO::Options::FaceTexCoord) && ext != ".stl";
  const bool vertex_uv = opt.check(OpenMesh::IO::Options::VertexTexCoord) && ext != ".stl";
  // (OpenMesh says it read an OBJ's normals where the file has none, and leaves them unset.)
  const bool has_normals = opt.check(OpenMesh::IO::Options::VertexNormal) && (!obj || !file_triangles.normals.empty());
  // OpenMesh leaves the colour of an OBJ vertex without one uninitialised: an OBJ's colours are
  // kept only if every vertex has one. Its STL reader says it read colours, and leaves them
  // uninitialised: STL has none.
  const bool has_colours = opt.check(OpenMesh::IO::Options::VertexColor) && ext != ".stl" &&
                           (!obj || file_triangles.coloured_vertices == file_triangles.vertices);
  // Without normals in the file, each of its vertices' own (area-weighted, as compute_normals
  // makes them; below, once the faces are matched to the file's), so that the copies of a vertex
  // along a UV seam share one: each had taken its own side's faces alone, and the seam showed as a
  // crease. Vertices the file itself holds twice (an STL's corners) keep their own, their facets'.
  std::vector<glm::vec3> unsplit_normals;
  // A vertex whose faces give it different UVs (a seam) is split, one copy per UV, as glTF needs;
  // and one the faces of two objects (`o`) share, one copy per object, as Blender's importer
  // splits it: `object`, the component (0: before any `o`; else the object's, plus one).
  // And one whose corners name different normals (`normal`, the file's `vn`; -1: OpenMesh's): by
  // the normal itself, since many exporters write a `vn` per corner, equal along smooth faces.
  std::map<std::tuple<int, float, float, uint32_t, std::array<float, 3>>, uint32_t> split;
  auto emit = [&](OMesh::VertexHandle v, OpenMesh::Vec2f uv, uint32_t object, int32_t normal, int file_vertex) -> uint32_t {
    const glm::vec3 nv = normal >= 0 ? file_triangles.normals[normal] : glm::vec3(0);
    auto key = std::make_tuple(v.idx(), uv[0], uv[1], object, std::array<float, 3>{nv.x, nv.y, nv.z});
    auto [it, fresh] = split.emplace(key, static_cast<uint32_t>(out.positions.size()));
    if (fresh) {
      const auto& p = om.point(v);
      out.positions.emplace_back(p[0], p[1], p[2]);
      const auto& n = om.normal(v);
      out.normals.emplace_back(normal >= 0 ? file_triangles.normals[normal] : has_normals ? glm::vec3(n[0], n[1], n[2]) : unsplit_normals[file_vertex]);
      // OBJ's v axis points up; glTF's (and scaffold's) points down.
      out.uvs.emplace_back(uv[0], 1.0f - uv[1]);
      if (has_colours) {
        const auto& c = om.color(v);
        out.colors.push_back(srgb_to_linear(glm::vec4(c[0], c[1], c[2], c[3])));
      }
      out.components.push_back(object);
    }
    return it->second;
  };
  // OBJ's textured materials, as OpenMesh reads a .mtl: per face the index of its material's
  // map_Kd (0: none). The base colour is white, the texture alone (as Blender's importer takes it).
  std::map<int, std::string> texture_files;
  OpenMesh::MPropHandleT<std::map<int, std::string>> mapping;
  if (obj && om.get_property_handle(mapping, "TextureMapping")) texture_files = om.property(mapping);
  // OpenMesh's reader keeps the last .mtl it read, of whatever file: where it found none for this
  // one, its texture indices are another file's. They are used only where the faces are not
  // matched to the file's triangles (whose `usemtl` names this file's own materials) and the one
  // library named is where OpenMesh opens it.
  const bool openmesh_read_library =
      file_triangles.libraries.size() == 1 &&
      std::filesystem::is_regular_file(std::filesystem::path(path).parent_path() / file_triangles.libraries[0]);
  // A texture statement of the .mtl (what follows map_Kd or map_Bump: options, then the file).
  auto map_texture = [&](const std::string& statement, const char* keyword) {
    const MtlMap map = mtl_map(statement);
    Texture t;
    t.bytes = texture_beside(path, map.file, side_files);
    t.mime = image_mime(t.bytes);
    // OBJ's v points up and scaffold's down: (u, v) looks up (o + s * (u, v)) in OBJ's frame,
    // so in scaffold's the offset's v is 1 - s_v - o_v.
    t.scale = map.scale;
    t.offset = glm::vec2(map.offset.x, 1 - map.scale.y - map.offset.y);
    if (t.bytes.empty() && not_kept) not_kept->push_back("the texture '" + map.file + "' (" + keyword + "), which is not beside the mesh");
    return std::make_pair(t, map);
  };
  // Its plain colours (Kd and d), which OpenMesh leaves uninitialised on a face with no material:
  // by the file's own `usemtl` lines (obj_triangles), each face matched to its file triangle.
  // OpenMesh adds the faces in the file's order, one it cannot join to its neighbours (a
  // non-manifold edge) on copies of its vertices, and leaves some out (in a polygon that visits a
  // vertex twice): a face is the next file triangle whose corners are where its own are. If one
  // matches none, no face is trusted.
  // With it, which of the file triangle's corners is the face's first (`file_turn`): the face's
  // k-th corner is the file's (turn + k) % 3.
  std::vector<int32_t> file_triangle(om.n_faces(), -1);
  std::vector<uint8_t> file_turn(om.n_faces(), 0);
  if (obj && file_triangles.vertices <= om.n_vertices()) {
    auto at = [&](uint32_t file_vertex) { return om.point(OMesh::VertexHandle(static_cast<int>(file_vertex))); };
    size_t next = 0;
    for (auto f : om.faces()) {
      std::array<OpenMesh::Vec3f, 3> p;
      int k = 0;
      for (auto u : om.fv_range(f)) p[std::min(k++, 2)] = om.point(u);
      auto turn = [&](const std::array<uint32_t, 3>& c) {
        for (int r = 0; r < 3; ++r)
          if (p[0] == at(c[r]) && p[1] == at(c[(r + 1) % 3]) && p[2] == at(c[(r + 2) % 3])) return r;
        return -1;
      };
      int r = -1;
      while (next < file_triangles.corners.size() && (r = turn(file_triangles.corners[next])) < 0) ++next;
      if (k != 3 || next == file_triangles.corners.size()) {
        file_triangle.assign(om.n_faces(), -1);
        break;
      }
      file_turn[f.idx()] = static_cast<uint8_t>(r);
      file_triangle[f.idx()] = static_cast<int32_t>(next++);
    }
  }
  const bool matched = !file_triangle.empty() && file_triangle.front() >= 0;
  // The face's k-th corner's place in its file triangle, where matched.
  auto file_corner = [&](OMesh::FaceHandle f, int k) { return (file_turn[f.idx()] + k) % 3; };
  // An OBJ's normals per corner (`f v/vt/vn`), which OpenMesh keeps one per vertex: a vertex
  // whose corners have different ones (a hard edge) is split, one copy per normal, as glTF needs,
  // each with its own. (OpenMesh gave every corner one of them, and the faces on the other side
  // of the edge were lit as if turned.)
  const bool corner_normals = has_normals && !file_triangles.normals.empty() && matched;
  // Each corner's vertex as the file numbers it, where its faces are matched (an OBJ's), else as
  // OpenMesh does; and, without normals in the file, each such vertex's normal.
  auto file_vertex_at = [&](OMesh::FaceHandle f, int corner, OMesh::VertexHandle v) {
    return matched ? static_cast<int>(file_triangles.corners[file_triangle[f.idx()]][file_corner(f, corner)]) : v.idx();
  };
  if (!has_normals) {
    unsplit_normals.assign(om.n_vertices(), glm::vec3(0));
    for (auto f : om.faces()) {
      std::array<int, 3> at{};
      std::array<glm::vec3, 3> p;
      int k = 0;
      for (auto u : om.fv_range(f)) {
        if (k < 3) at[k] = file_vertex_at(f, k, u), p[k] = glm::vec3(om.point(u)[0], om.point(u)[1], om.point(u)[2]);
        ++k;
      }
      if (k != 3) continue;
      const glm::vec3 n = glm::cross(p[1] - p[0], p[2] - p[0]);
      for (int c : at)
        if (c >= 0 && static_cast<size_t>(c) < unsplit_normals.size()) unsplit_normals[c] += n;
    }
    for (auto& n : unsplit_normals) n = glm::length(n) > 0 ? glm::normalize(n) : glm::vec3(0, 1, 0);  // as compute_normals
  }
  // Each material once: by its `usemtl` name where the face's file triangle is known, so that it
  // keeps the name the file gives it (an engine binds its shaders by it) and two materials on one
  // texture stay two; else by OpenMesh's texture index, named by its texture's file. Keyed
  // (0, usemtl index) or (1, texture index).
  std::map<std::pair<int, int>, int32_t> material_at;
  // What a material takes from the .mtl entry of its name beyond its colour and texture: its glow,
  // Ke, and map_Ke, which alone is the glow where Ke is black or missing; and its opacity map said.
  auto from_library = [&](Material& m, const std::string* name) {
    const auto it = name ? library.find(*name) : library.end();
    if (it == library.end()) return;
    // An opacity map (a hair card's map_d), which glTF holds only as the colour texture's alpha.
    if (!it->second.opacity_map.empty() && not_kept)
      not_kept->push_back("the opacity map '" + mtl_map(it->second.opacity_map).file + "' (map_d) of material '" + *name +
                          "': glTF holds opacity in the colour texture's alpha; put it there");
    m.set_glow(it->second.glow);
    if (it->second.glow_map.empty()) return;
    m.emissive = map_texture(it->second.glow_map, "map_Ke").first;
    if (!m.emissive.bytes.empty() && m.emissive_factor == glm::vec3(0)) m.emissive_factor = glm::vec3(1);
  };
  auto textured = [&](std::pair<int, int> key, const std::string& statement, const std::string* name) -> int32_t {
    auto [at, fresh] = material_at.emplace(key, static_cast<int32_t>(out.materials.size()));
    if (fresh) {
      // OpenMesh keeps what follows map_Kd whole: its options (-s 2 2 1, -bm 1), then the file.
      Material m;
      MtlMap map;
      std::tie(m.base_texture, map) = map_texture(statement, "map_Kd");
      std::string file = map.file;
      std::replace(file.begin(), file.end(), '\\', '/');
      m.name = name ? *name : std::filesystem::path(file).filename().string();
      from_library(m, name);
      out.materials.push_back(std::move(m));
    }
    return at->second;
  };
  auto face_material = [&](OMesh::FaceHandle f) -> int32_t {
    const int32_t used = file_triangle[f.idx()] < 0 ? -1 : file_triangles.material[file_triangle[f.idx()]];
    const std::string* name = used < 0 ? nullptr : &file_triangles.materials[used];
    const int texture = obj && !name && openmesh_read_library ? om.texture_index(f) : 0;
    if (const auto file = texture_files.find(texture); texture > 0 && file != texture_files.end())
      return textured(name ? std::pair(0, used) : std::pair(1, texture), file->second, name);
    if (!name) return -1;
    const auto it = library.find(*name);
    if (it == library.end()) return -1;
    // A texture OpenMesh did not map: its .mtl is named in another case than the disk spells it,
    // which OpenMesh does not look for (file_beside does).
    if (!it->second.colour_map.empty()) return textured({0, used}, it->second.colour_map, name);
    if (!it->second.coloured && it->second.glow == glm::vec3(0) && it->second.glow_map.empty()) return -1;
    auto [at, fresh] = material_at.emplace(std::pair(0, used), static_cast<int32_t>(out.materials.size()));
    if (fresh) {
      Material m;
      m.name = *name;
      m.base_color = it->second.colour;
      if (m.base_color.a < 1) m.alpha_mode = "BLEND";
      from_library(m, name);
      out.materials.push_back(std::move(m));
    }
    return at->second;
  };
  std::set<int32_t> normal_tried;  // materials whose normal map was looked for
  // The file's objects (`o`), each its own component, named so (a body, its eyes, the sword it
  // holds), as the writers keep them apart and as Segment's props find them; `g` groups, which
  // Blender's importer too leaves together by default, are not objects.
  const bool objects = !file_triangles.objects.empty() && matched;
  if (objects) {
    out.component_names.push_back("");  // the faces before any `o`
    out.component_names.insert(out.component_names.end(), file_triangles.objects.begin(), file_triangles.objects.end());
  }
  for (auto f : om.faces()) {
    const uint32_t object = objects ? static_cast<uint32_t>(file_triangles.object[file_triangle[f.idx()]] + 1) : 0;
    std::vector<uint32_t> ids;
    int corner = 0;
    for (auto h : om.fh_range(f)) {
      const auto v = om.to_vertex_handle(h);
      OpenMesh::Vec2f uv(0, 0);
      if (face_uv) uv = om.texcoord2D(h);
      else if (vertex_uv) uv = om.texcoord2D(v);
      // A face without texture coordinates in a file where others have them: OpenMesh leaves
      // its corners' unset (regr01.obj's read as NaN, which no glTF may hold, or as whatever the
      // memory held: each run wrote other bytes). Such a corner is at (0, 0).
      if (!std::isfinite(uv[0]) || !std::isfinite(uv[1])) uv = OpenMesh::Vec2f(0, 0);
      if (matched && corner < 3 && !file_triangles.corner_textured[file_triangle[f.idx()]][file_corner(f, corner)]) uv = OpenMesh::Vec2f(0, 0);
      const int32_t normal = corner_normals && corner < 3 ? file_triangles.corner_normals[file_triangle[f.idx()]][file_corner(f, corner)] : -1;
      const int file_vertex = file_vertex_at(f, std::min(corner, 2), v);
      ++corner;
      ids.push_back(emit(v, uv, object, normal, file_vertex));
    }
    if (ids.size() != 3) continue;
    out.triangles.emplace_back(ids[0], ids[1], ids[2]);
    out.triangle_materials.push_back(face_material(f));
    // Its material's normal map, which OpenMesh does not read: from the .mtl material its
    // `usemtl` names, once per material. A grey bump map is a height map, which glTF has no
    // place for (Blender reads map_Bump as a normal map; so does scaffold, and writes it so).
    const int32_t mat = out.triangle_materials.back();
    if (mat < 0 || file_triangle[f.idx()] < 0 || !normal_tried.insert(mat).second) continue;
    const int32_t used = file_triangles.material[file_triangle[f.idx()]];
    const auto it = used < 0 ? library.end() : library.find(file_triangles.materials[used]);
    if (it == library.end() || it->second.normal_map.empty()) continue;
    auto [normal, map] = map_texture(it->second.normal_map, "map_Bump");
    if (!normal.bytes.empty() && grey_picture(normal.bytes)) {
      if (not_kept) not_kept->push_back("the bump map '" + map.file + "', a height map (grey), which glTF has no place for");
      continue;
    }
    out.materials[mat].normal = std::move(normal);
    out.materials[mat].normal_scale = map.bump;
  }
  if (out.materials.empty()) out.triangle_materials.clear();
  if (!face_uv && !vertex_uv) out.uvs.clear();
  if (out.triangles.empty()) throw std::runtime_error(path + ": the file holds no faces");
  return out;
}

}  // namespace scaffold::detail
