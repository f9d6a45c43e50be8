// scaffold — mesh library. SPDX-License-Identifier: MIT
#include "nodes/mesh/mesh.h"

#include <algorithm>
#include <cstring>
#include <filesystem>
#include <map>
#include <sstream>
#include <nlohmann/json.hpp>

#include "graph/atomic_file.h"
#include "graph/diagnostics.h"
#include "nodes/render/image_plugin.h"

#include <glm/gtc/quaternion.hpp>

#include <cmath>
#include <stdexcept>

namespace scaffold {

namespace {
const bool kMeshRegistered =
    graph::register_value_type_of<Mesh>("a triangle mesh: positions, normals, UVs, vertex colours, materials, blend shapes, animations, optional skin");
const bool kPartsRegistered =
    graph::register_value_type_of<Parts>("body parts: per-vertex labels and smooth weights, and the skeleton");
}  // namespace

glm::vec2 Texture::place(glm::vec2 uv) const {
  // KHR_texture_transform's matrix: translation * rotation * scale, its rotation
  // [cos sin; -sin cos] (counter-clockwise in UV space, whose v points down).
  const glm::vec2 s = scale * uv;
  const float c = std::cos(rotation), n = std::sin(rotation);
  return offset + glm::vec2(c * s.x + n * s.y, -n * s.x + c * s.y);
}

std::string image_mime(const std::string& bytes) {
  if (bytes.size() >= 8 && bytes.compare(0, 8, "\x89PNG\r\n\x1a\n") == 0) return "image/png";
  if (bytes.size() >= 3 && static_cast<unsigned char>(bytes[0]) == 0xFF && static_cast<unsigned char>(bytes[1]) == 0xD8 &&
      static_cast<unsigned char>(bytes[2]) == 0xFF)
    return "image/jpeg";
  if (bytes.size() >= 12 && bytes.compare(0, 4, "RIFF") == 0 && bytes.compare(8, 4, "WEBP") == 0) return "image/webp";
  if (bytes.size() >= 12 && bytes.compare(0, 12, "\xABKTX 20\xBB\r\n\x1A\n") == 0) return "image/ktx2";
  return "";
}

std::string image_extension(const std::string& mime) {
  return mime == "image/png" ? ".png" : mime == "image/webp" ? ".webp" : mime == "image/ktx2" ? ".ktx2" : ".jpg";
}

void note_side_file(std::vector<std::string>& side_files, const std::string& file, const std::string& mesh_path) {
  const auto absolute = [](const std::string& p) { return std::filesystem::absolute(p).lexically_normal().string(); };
  const std::string at = absolute(file);
  if ((mesh_path.empty() || at != absolute(mesh_path)) && std::find(side_files.begin(), side_files.end(), at) == side_files.end())
    side_files.push_back(at);
}

std::filesystem::path on_disk_ignoring_case(std::filesystem::path folder, const std::filesystem::path& relative) {
  namespace fs = std::filesystem;
  std::error_code ec;
  for (const fs::path& part : relative) {
    const std::string name = part.string();
    if (name.empty() || name == "." || name == ".." || fs::exists(folder / part, ec)) {
      folder /= part;
      continue;
    }
    std::string found;
    for (fs::directory_iterator it(folder, ec), end; !ec && it != end; it.increment(ec)) {
      const std::string entry = it->path().filename().string();
      if (graph::same_ignoring_case(entry, name) && (found.empty() || entry < found)) found = entry;
    }
    if (found.empty()) return {};
    folder /= found;
  }
  return folder;
}

std::string file_beside(const std::string& mesh_path, std::string relative, std::vector<std::string>* looked_at) {
  std::replace(relative.begin(), relative.end(), '\\', '/');  // ".\\tex.jpg"
  const std::filesystem::path folder = std::filesystem::path(mesh_path).parent_path(), at = folder / relative;
  if (looked_at) note_side_file(*looked_at, at.string());
  std::error_code ec;
  if (std::filesystem::is_regular_file(at, ec)) return graph::read_file(at.lexically_normal().string());
  // A path from the root of a Windows drive ("\\..\\LWO\\earth.jpg", as Debian's
  // Collada/earthCylindrical.DAE names its texture), which is not there from this machine's root,
  // is looked for from the mesh's folder.
  if (!relative.empty() && relative[0] == '/') relative.erase(0, relative.find_first_not_of('/'));
  if (relative.empty() || std::filesystem::path(relative).is_absolute()) return "";
  const std::filesystem::path found = on_disk_ignoring_case(folder, relative);
  if (found.empty() || !std::filesystem::is_regular_file(found, ec)) return "";
  if (looked_at) note_side_file(*looked_at, found.string());  // the cache watches the file read, too
  return graph::read_file(found.lexically_normal().string());
}

std::string texture_beside(const std::string& mesh_path, std::string relative, std::vector<std::string>* looked_at) {
  std::replace(relative.begin(), relative.end(), '\\', '/');
  std::string bytes = file_beside(mesh_path, relative, looked_at);
  // Named by a path on the machine that made it (C:\Users\art\hero\skin.png, /home/art/skin.png)
  // or in a folder the mesh has left: the file of that name beside the mesh, where Blender's
  // importers look too.
  const std::string name = std::filesystem::path(relative).filename().string();
  if (bytes.empty() && !name.empty() && name != relative) bytes = file_beside(mesh_path, name, looked_at);
  return bytes;
}

std::string texture_as_png(const std::string& bytes) {
  auto starts = [&](std::string_view magic) { return bytes.compare(0, magic.size(), magic) == 0; };
  const char* format = starts("BM")                                                               ? ".bmp"
                       : starts("DDS ")                                                           ? ".dds"
                       : starts(std::string_view("II*\0", 4)) || starts(std::string_view("MM\0*", 4)) ? ".tif"
                       : starts("GIF8")                                                           ? ".gif"
                       : starts("8BPS")                                                           ? ".psd"
                                                                                                  : ".tga";
  const render::Image image = render::decode_image(bytes, format);
  // Grey, grey and alpha, RGB, RGBA (and more: the first three and the alpha) as RGB or RGBA.
  const int ch = image.channels, alpha = image.alpha;
  const bool grey = (alpha >= 0 ? ch - 1 : ch) < 3;
  const size_t n = static_cast<size_t>(image.width) * image.height;
  bool translucent = false;
  if (alpha >= 0)
    for (size_t i = 0; i < n && !translucent; ++i) translucent = image.pixels[i * ch + alpha] < 1;
  const int out_ch = translucent ? 4 : 3;
  std::vector<float> out(n * out_ch);
  for (size_t i = 0; i < n; ++i) {
    const float* p = &image.pixels[i * ch];
    for (int c = 0; c < 3; ++c) out[i * out_ch + c] = p[grey ? 0 : c];
    if (translucent) out[i * out_ch + 3] = p[alpha];
  }
  return render::encode_png(out, image.width, image.height, out_ch);
}

float Material::emissive_strength() const {
  const auto it = gltf_extensions.find("KHR_materials_emissive_strength");
  if (it == gltf_extensions.end()) return 1;
  const nlohmann::json j = nlohmann::json::parse(it->second, nullptr, false);
  if (!j.is_object() || !j.contains("emissiveStrength") || !j["emissiveStrength"].is_number()) return 1;
  const double v = j["emissiveStrength"].get<double>();
  return std::isfinite(v) && v >= 0 ? static_cast<float>(v) : 1.0f;
}

void Material::set_glow(glm::vec3 colour) {
  colour = glm::max(colour, glm::vec3(0));
  const float brightest = std::max({colour.r, colour.g, colour.b});
  if (!(brightest > 1) || !std::isfinite(brightest)) {
    emissive_factor = std::isfinite(brightest) ? colour : glm::vec3(0);
    return;
  }
  emissive_factor = colour / brightest;
  gltf_extensions["KHR_materials_emissive_strength"] = nlohmann::json{{"emissiveStrength", brightest}}.dump();
}

void for_each_texture_reference(nlohmann::json& j, const std::function<void(nlohmann::json& info)>& each) {
  if (j.is_object() && j.contains("index") && j["index"].is_number_integer()) return each(j);
  if (j.is_object() || j.is_array())
    for (auto& item : j) for_each_texture_reference(item, each);
}

std::vector<const Texture*> Material::textures() const {
  const auto own = maps();
  std::vector<const Texture*> out(own.begin(), own.end());
  for (const Texture& t : extension_textures) out.push_back(&t);
  return out;
}
std::vector<Texture*> Material::textures() {
  const auto own = maps();
  std::vector<Texture*> out(own.begin(), own.end());
  for (Texture& t : extension_textures) out.push_back(&t);
  return out;
}

namespace {
void write_texture(graph::Writer& w, const Texture& t) {
  w.str(t.bytes), w.str(t.mime), w.vec(std::vector<float>{t.offset.x, t.offset.y, t.scale.x, t.scale.y, t.rotation, float(t.uv_set)});
  w.vec(std::vector<int32_t>{t.mag_filter, t.min_filter, t.wrap_s, t.wrap_t});
}
void read_texture(graph::Reader& r, Texture& t) {
  t.bytes = r.str(), t.mime = r.str();
  const auto placed = r.vec<float>();
  if (placed.size() != 6 || (placed[5] != 0 && placed[5] != 1)) throw std::runtime_error("a texture's transform is corrupt");
  t.offset = glm::vec2(placed[0], placed[1]), t.scale = glm::vec2(placed[2], placed[3]), t.rotation = placed[4];
  t.uv_set = static_cast<int>(placed[5]);
  const auto sampled = r.vec<int32_t>();
  if (sampled.size() != 4) throw std::runtime_error("a texture's sampling is corrupt");
  t.mag_filter = sampled[0], t.min_filter = sampled[1], t.wrap_s = sampled[2], t.wrap_t = sampled[3];
}
}  // namespace

void Mesh::serialize(graph::Writer& w) const {
  w.vec(positions);
  w.vec(normals);
  w.vec(uvs);
  w.vec(uvs1);
  w.vec(colors);
  w.vec(triangles);
  w.vec(components);
  w.strings(component_names);
  w.u64(component_extras.size());
  for (const auto& e : component_extras) w.str(e.node), w.str(e.mesh);
  w.str(source);
  w.vec(std::vector<double>{metres_per_unit});
  w.str(copyright);
  w.u32(skin ? 1 : 0);
  if (skin) {
    w.strings(skin->joint_names);
    w.vec(skin->parents);
    w.vec(skin->rest_world);
    w.vec(skin->joints);
    w.vec(skin->weights);
    w.vec(skin->more_joints);
    w.vec(skin->more_weights);
    w.strings(skin->joint_extras);
  }
  w.u32(static_cast<uint32_t>(materials.size()));
  for (const auto& m : materials) {
    w.str(m.name);
    w.vec(std::vector<glm::vec4>{m.base_color});
    w.vec(std::vector<float>{m.metallic, m.roughness, m.normal_scale, m.occlusion_strength, m.emissive_factor.r, m.emissive_factor.g,
                             m.emissive_factor.b, m.alpha_cutoff});
    for (const Texture* t : m.maps()) write_texture(w, *t);
    w.str(m.alpha_mode);
    w.u32(m.double_sided ? 1 : 0);
    w.u64(m.gltf_extensions.size());
    for (const auto& [name, json] : m.gltf_extensions) w.str(name), w.str(json);
    w.u64(m.extension_textures.size());
    for (const Texture& t : m.extension_textures) write_texture(w, t);
    w.str(m.gltf_extras);
  }
  w.vec(triangle_materials);
  w.u32(static_cast<uint32_t>(morphs.size()));
  for (const auto& t : morphs) {
    w.str(t.name);
    w.vec(t.positions);
    w.vec(t.normals);
    w.vec(std::vector<float>{t.weight});
  }
  w.u32(static_cast<uint32_t>(animations.size()));
  for (const auto& a : animations) {
    w.str(a.name);
    w.u32(static_cast<uint32_t>(a.tracks.size()));
    for (const auto& t : a.tracks) {
      w.u32(t.joint), w.u32(t.step ? 1 : 0);
      w.vec(t.translation_times), w.vec(t.translations);
      w.vec(t.rotation_times), w.vec(t.rotations);
      w.vec(t.scale_times), w.vec(t.scales);
    }
    w.u32(a.weights.step ? 1 : 0), w.vec(a.weights.times), w.vec(a.weights.values);
  }
}

std::shared_ptr<const Mesh> Mesh::deserialize(graph::Reader& r) {
  auto m = std::make_shared<Mesh>();
  m->positions = r.vec<glm::vec3>();
  m->normals = r.vec<glm::vec3>();
  m->uvs = r.vec<glm::vec2>();
  m->uvs1 = r.vec<glm::vec2>();
  m->colors = r.vec<glm::vec4>();
  m->triangles = r.vec<glm::uvec3>();
  m->components = r.vec<uint32_t>();
  m->component_names = r.strings();
  const uint64_t extras = r.u64();
  for (uint64_t k = 0; k < extras; ++k) {  // each read checks what is left
    std::string node = r.str();
    m->component_extras.push_back({std::move(node), r.str()});
  }
  m->source = r.str();
  const std::vector<double> unit = r.vec<double>();
  if (unit.size() != 1 || !(unit[0] > 0) || !std::isfinite(unit[0])) throw graph::CorruptData("Mesh: its unit is not a length");
  m->metres_per_unit = unit[0];
  m->copyright = r.str();
  if (r.u32()) {
    Skin s;
    s.joint_names = r.strings();
    s.parents = r.vec<int>();
    s.rest_world = r.vec<glm::mat4>();
    s.joints = r.vec<glm::u16vec4>();
    s.weights = r.vec<glm::vec4>();
    s.more_joints = r.vec<glm::u16vec4>();
    s.more_weights = r.vec<glm::vec4>();
    s.joint_extras = r.strings();
    m->skin = std::move(s);
  }
  const uint32_t materials = r.u32();
  for (uint32_t i = 0; i < materials; ++i) {
    Material mat;
    mat.name = r.str();
    const auto colour = r.vec<glm::vec4>();
    if (colour.size() != 1) throw std::runtime_error("a material's colour is corrupt");
    mat.base_color = colour[0];
    const auto f = r.vec<float>();
    if (f.size() != 8) throw std::runtime_error("a material's factors are corrupt");
    mat.metallic = f[0], mat.roughness = f[1], mat.normal_scale = f[2], mat.occlusion_strength = f[3];
    mat.emissive_factor = glm::vec3(f[4], f[5], f[6]), mat.alpha_cutoff = f[7];
    for (Texture* t : mat.maps()) read_texture(r, *t);
    mat.alpha_mode = r.str();
    mat.double_sided = r.u32() != 0;
    const uint64_t extensions = r.u64();
    for (uint64_t k = 0; k < extensions; ++k) {
      std::string name = r.str();
      mat.gltf_extensions[std::move(name)] = r.str();
    }
    const uint64_t textures = r.u64();
    for (uint64_t k = 0; k < textures; ++k) read_texture(r, mat.extension_textures.emplace_back());  // each read checks what is left
    mat.gltf_extras = r.str();
    m->materials.push_back(std::move(mat));
  }
  m->triangle_materials = r.vec<int32_t>();
  const uint32_t morphs = r.u32();
  for (uint32_t i = 0; i < morphs; ++i) {
    MorphTarget t;
    t.name = r.str();
    t.positions = r.vec<glm::vec3>();
    t.normals = r.vec<glm::vec3>();
    const auto weight = r.vec<float>();
    if (weight.size() != 1) throw std::runtime_error("a blend shape's weight is corrupt");
    t.weight = weight[0];
    m->morphs.push_back(std::move(t));
  }
  const uint32_t animations = r.u32();
  for (uint32_t i = 0; i < animations; ++i) {
    Animation a;
    a.name = r.str();
    const uint32_t tracks = r.u32();
    for (uint32_t k = 0; k < tracks; ++k) {
      JointTrack t;
      t.joint = r.u32(), t.step = r.u32() != 0;
      t.translation_times = r.vec<float>(), t.translations = r.vec<glm::vec3>();
      t.rotation_times = r.vec<float>(), t.rotations = r.vec<glm::vec4>();
      t.scale_times = r.vec<float>(), t.scales = r.vec<glm::vec3>();
      a.tracks.push_back(std::move(t));
    }
    a.weights.step = r.u32() != 0, a.weights.times = r.vec<float>(), a.weights.values = r.vec<float>();
    m->animations.push_back(std::move(a));
  }
  validate_mesh(*m);  // a payload that decodes but breaks the invariants is corrupt
  return m;
}

void write_props(graph::Writer& w, const std::vector<Parts::Prop>& props, const std::vector<uint16_t>& prop_of) {
  w.u64(props.size());
  for (const auto& p : props) w.str(p.name), w.pod(p.part), w.vec(p.grip);
  w.vec(prop_of);
}

void read_props(graph::Reader& r, size_t parts, size_t vertices, std::vector<Parts::Prop>& props, std::vector<uint16_t>& prop_of) {
  const uint64_t n = r.u64();
  if (n > vertices) throw graph::CorruptData("props: more than the vertices");
  props.clear();
  for (uint64_t k = 0; k < n; ++k) {
    Parts::Prop prop;
    prop.name = r.str(), prop.part = r.pod<uint16_t>(), prop.grip = r.vec<uint32_t>();
    if (prop.part >= parts) throw graph::CorruptData("props: one is held by a part there is not");
    for (uint32_t v : prop.grip)
      if (v >= vertices) throw graph::CorruptData("props: one is gripped at a vertex there is not");
    props.push_back(std::move(prop));
  }
  prop_of = r.vec<uint16_t>();
  if (!prop_of.empty() && prop_of.size() != vertices) throw graph::CorruptData("props: they do not fit the vertices");
  for (uint16_t k : prop_of)
    if (k > props.size()) throw graph::CorruptData("props: a vertex is on one there is not");
}

void Parts::serialize(graph::Writer& w) const {
  w.strings(names);
  w.vec(labels);
  w.vec(weights);
  w.vec(joint_positions);
  w.strings(joint_names);
  w.vec(bones);
  w.vec(bone_parts);
  w.u64(axes.size());
  for (const auto& a : axes) w.vec(a.from), w.vec(a.to);
  write_props(w, props, prop_of);
}

std::shared_ptr<const Parts> Parts::deserialize(graph::Reader& r) {
  auto p = std::make_shared<Parts>();
  p->names = r.strings();
  p->labels = r.vec<uint16_t>();
  p->weights = r.vec<float>();
  p->joint_positions = r.vec<glm::vec3>();
  p->joint_names = r.strings();
  p->bones = r.vec<glm::ivec2>();
  p->bone_parts = r.vec<int>();
  const uint64_t axes = r.u64();
  if (axes != 0 && axes != p->names.size()) throw graph::CorruptData("axes: not one for each part");
  p->axes.resize(axes);
  for (auto& a : p->axes) {
    a.from = r.vec<uint16_t>(), a.to = r.vec<uint16_t>();
    for (const auto* list : {&a.from, &a.to}) {
      if (list->empty()) throw graph::CorruptData("axes: one runs from or to no part");
      for (uint16_t q : *list)
        if (q >= p->names.size()) throw graph::CorruptData("axes: one names a part there is not");
    }
  }
  read_props(r, p->names.size(), p->labels.size(), p->props, p->prop_of);
  return p;
}

std::vector<glm::dvec3> part_centres(const Mesh& mesh, const Parts& parts, std::vector<size_t>* counts) {
  std::vector<glm::dvec3> centre(parts.names.size(), glm::dvec3(0));
  std::vector<size_t> n(parts.names.size(), 0);
  for (size_t v = 0; v < mesh.vertex_count() && v < parts.labels.size(); ++v)
    if (!parts.on_prop(v)) centre[parts.labels[v]] += glm::dvec3(mesh.positions[v]), ++n[parts.labels[v]];
  for (size_t p = 0; p < centre.size(); ++p)
    if (n[p]) centre[p] /= double(n[p]);
  if (counts) *counts = std::move(n);
  return centre;
}

double common_joint_scale(const Skin& skin) {
  double k = 0;
  for (const glm::mat4& m : skin.rest_world) {
    const double x = glm::length(glm::dvec3(m[0])), y = glm::length(glm::dvec3(m[1])), z = glm::length(glm::dvec3(m[2]));
    if (!(x > 0) || !std::isfinite(x) || std::abs(y - x) > 1e-4 * x || std::abs(z - x) > 1e-4 * x) return 1;
    if (k == 0) k = x;
    else if (std::abs(x - k) > 1e-4 * k) return 1;
  }
  return k > 0 && std::abs(k - 1) > 1e-6 ? k : 1;
}

std::vector<glm::mat4> rest_without_scale(const Skin& skin, float scale) {
  std::vector<glm::mat4> rest;
  rest.reserve(skin.rest_world.size());
  const glm::mat4 un = glm::mat4(glm::mat3(1 / scale));
  for (const auto& m : skin.rest_world) rest.push_back(un * m);
  return rest;
}

std::vector<MeshObject> mesh_objects(const Mesh& mesh, const std::string& unnamed) {
  const size_t n = mesh.vertex_count();
  if (mesh.component_names.empty() || mesh.components.size() != n) return {};
  std::vector<MeshObject> out;
  std::map<std::string, uint32_t> index;
  std::vector<uint32_t> object_of(n);
  for (size_t v = 0; v < n; ++v) {
    const uint32_t c = mesh.components[v];
    const std::string& name = c < mesh.component_names.size() && !mesh.component_names[c].empty() ? mesh.component_names[c] : unnamed;
    const auto [it, fresh] = index.try_emplace(name, static_cast<uint32_t>(out.size()));
    if (fresh) out.push_back({name, {}, {}, c});
    object_of[v] = it->second;
  }
  for (uint32_t i = 0; i < mesh.triangles.size(); ++i) out[object_of[mesh.triangles[i].x]].triangles.push_back(i);
  // An object of no triangles (loose points) is no surface to write.
  std::vector<uint32_t> renumber(out.size(), UINT32_MAX);
  size_t kept = 0;
  for (size_t k = 0; k < out.size(); ++k)
    if (!out[k].triangles.empty()) {
      if (kept != k) out[kept] = std::move(out[k]);
      renumber[k] = static_cast<uint32_t>(kept++);
    }
  out.resize(kept);
  if (out.size() < 2) return {};
  for (auto& o : object_of) o = renumber[o];
  // Each object's vertices: its own, in one pass over the mesh, and those of other objects its
  // triangles use, merged in (one pass over each object's triangles, not over the mesh per object).
  for (uint32_t v = 0; v < n; ++v)
    if (object_of[v] != UINT32_MAX) out[object_of[v]].vertices.push_back(v);
  for (uint32_t k = 0; k < out.size(); ++k) {
    std::vector<uint32_t> borrowed;
    for (uint32_t i : out[k].triangles)
      for (int c = 0; c < 3; ++c)
        if (object_of[mesh.triangles[i][c]] != k) borrowed.push_back(mesh.triangles[i][c]);
    if (borrowed.empty()) continue;
    std::vector<uint32_t>& vs = out[k].vertices;
    vs.insert(vs.end(), borrowed.begin(), borrowed.end());
    std::sort(vs.begin(), vs.end());
    vs.erase(std::unique(vs.begin(), vs.end()), vs.end());
  }
  return out;
}

void validate_mesh(const Mesh& m) {
  const size_t n = m.positions.size();
  auto fail = [&](const std::string& what) { throw std::runtime_error(m.source + ": " + what); };
  if (n == 0) fail("the file holds no vertices");
  if (m.triangles.empty()) fail("the file holds no triangles");
  if (!(m.metres_per_unit > 0) || !std::isfinite(m.metres_per_unit))
    fail("its unit of length (" + std::to_string(m.metres_per_unit) + " metres) is not a length");
  for (size_t i = 0; i < n; ++i)
    if (!std::isfinite(m.positions[i].x) || !std::isfinite(m.positions[i].y) || !std::isfinite(m.positions[i].z))
      fail("vertex " + std::to_string(i) + " has a non-finite coordinate (NaN or infinity)");
  for (size_t t = 0; t < m.triangles.size(); ++t)
    for (int k = 0; k < 3; ++k)
      if (m.triangles[t][k] >= n)
        fail("triangle " + std::to_string(t) + " refers to vertex " + std::to_string(m.triangles[t][k]) + ", but there are only " +
             std::to_string(n));
  if (!m.normals.empty() && m.normals.size() != n) fail("normals do not match the vertices");
  if (!m.uvs.empty() && m.uvs.size() != n) fail("UVs do not match the vertices");
  if (!m.uvs1.empty() && m.uvs1.size() != n) fail("the second UVs do not match the vertices");
  if (!m.colors.empty() && m.colors.size() != n) fail("vertex colours do not match the vertices");
  for (size_t i = 0; i < m.colors.size(); ++i)
    if (!(glm::all(glm::greaterThanEqual(m.colors[i], glm::vec4(0))) && glm::all(glm::lessThanEqual(m.colors[i], glm::vec4(1)))))
      fail("vertex " + std::to_string(i) + " has a colour outside 0 to 1");
  if (!m.components.empty() && m.components.size() != n) fail("component ids do not match the vertices");
  if (!m.component_names.empty())
    for (uint32_t c : m.components)
      if (c >= m.component_names.size()) fail("a component has no name");
  if (!m.component_extras.empty() && m.component_extras.size() != m.component_names.size())
    fail("the components' custom properties do not match the components");
  for (const auto& e : m.component_extras)
    for (const std::string* json : {&e.node, &e.mesh})
      if (!json->empty() && nlohmann::json::parse(*json, nullptr, false).is_discarded()) fail("a component's custom properties are not JSON");
  if (m.skin) {
    const Skin& s = *m.skin;
    const size_t j = s.joint_names.size();
    if (s.parents.size() != j || s.rest_world.size() != j) fail("skin joint arrays disagree");
    if (!s.joint_extras.empty() && s.joint_extras.size() != j) fail("the joints' custom properties do not match the joints");
    for (const std::string& json : s.joint_extras)
      if (!json.empty() && nlohmann::json::parse(json, nullptr, false).is_discarded()) fail("a joint's custom properties are not JSON");
    if (s.joints.size() != n || s.weights.size() != n) fail("skin weights do not match the vertices");
    if (s.more_joints.size() != s.more_weights.size() || (s.eight() && s.more_weights.size() != n))
      fail("skin weights beyond four do not match the vertices");
    for (size_t i = 0; i < j; ++i)
      if (s.parents[i] >= static_cast<int>(j) || s.parents[i] == static_cast<int>(i)) fail("skin joint " + s.joint_names[i] + " has a bad parent");
    for (size_t v = 0; v < n; ++v)
      for (int k = 0; k < 4; ++k)
        if ((s.weights[v][k] > 0 && s.joints[v][k] >= j) || (s.eight() && s.more_weights[v][k] > 0 && s.more_joints[v][k] >= j))
          fail("vertex " + std::to_string(v) + " is bound to a joint that does not exist");
    if (s.eight())
      for (size_t v = 0; v < n; ++v) {
        const float more = s.more_weights[v].x + s.more_weights[v].y + s.more_weights[v].z + s.more_weights[v].w;
        if (!(more >= 0 && more < 1) || glm::any(glm::lessThan(s.more_weights[v], glm::vec4(0))))
          fail("vertex " + std::to_string(v) + " has skin weights beyond four that are not shares of its whole");
      }

  }
  if (!m.triangle_materials.empty() && m.triangle_materials.size() != m.triangles.size()) fail("triangle materials do not match the triangles");
  for (int32_t mat : m.triangle_materials)
    if (mat < -1 || mat >= static_cast<int32_t>(m.materials.size())) fail("a triangle's material does not exist");
  auto finite = [](const auto& v) {
    for (int k = 0; k < v.length(); ++k)
      if (!std::isfinite(v[k])) return false;
    return true;
  };
  auto all_finite = [&](const auto& values) { return std::all_of(values.begin(), values.end(), finite); };
  const size_t joints = m.skin ? m.skin->joint_count() : 0;
  auto keys_ok = [](const std::vector<float>& times, size_t values) {
    if (times.size() != values) return false;
    for (size_t k = 0; k < times.size(); ++k)
      if (!std::isfinite(times[k]) || (k && times[k] < times[k - 1])) return false;
    return true;
  };
  for (const auto& a : m.animations) {
    for (const auto& t : a.tracks)
      if (t.joint >= joints || !keys_ok(t.translation_times, t.translations.size()) || !keys_ok(t.rotation_times, t.rotations.size()) ||
          !keys_ok(t.scale_times, t.scales.size()))
        fail("animation '" + a.name + "' has a track that is corrupt (a joint that does not exist, or keys out of order)");
    for (const auto& t : a.tracks)
      if (!all_finite(t.translations) || !all_finite(t.rotations) || !all_finite(t.scales))
        fail("animation '" + a.name + "' has a key that is not a finite number (joint " + std::to_string(t.joint) + ")");
    // A rotation key is a unit quaternion, which readers and writers normalise: one of length
    // near 0 is no turn, and normalising it in float gives NaN (found by fuzzing the glTF reader:
    // a key of length 1e-45 was read, and its .glb written with a NaN that did not read back).
    for (const auto& t : a.tracks)
      for (size_t k = 0; k < t.rotations.size(); ++k)
        if (const double length = glm::length(glm::dvec4(t.rotations[k])); !(length >= 1e-6 && length <= 1e6)) {
          std::ostringstream said;
          said << length;
          fail("animation '" + a.name + "' has a rotation key of length " + said.str() + ", which is no turn (joint " + std::to_string(t.joint) +
               ", key " + std::to_string(k) + "; a rotation key is a unit quaternion)");
        }
    if (!std::all_of(a.weights.values.begin(), a.weights.values.end(), [](float w) { return std::isfinite(w); }))
      fail("animation '" + a.name + "' has a blend shape weight that is not a finite number");
    if (!keys_ok(a.weights.times, a.weights.times.size()) || a.weights.values.size() != a.weights.times.size() * m.morphs.size())
      fail("animation '" + a.name + "' has blend shape weights that do not match the blend shapes");
  }

  for (const auto& t : m.morphs) {
    if (t.positions.size() != n || (!t.normals.empty() && t.normals.size() != n)) fail("blend shape '" + t.name + "' does not match the vertices");
    if (!all_finite(t.positions) || !all_finite(t.normals) || !std::isfinite(t.weight))
      fail("blend shape '" + t.name + "' has a non-finite offset or weight");
  }
  for (const auto& mat : m.materials) {
    for (const Texture* t : mat.textures()) {
      if (!t->bytes.empty() && t->mime != "image/png" && t->mime != "image/jpeg" && t->mime != "image/webp" && t->mime != "image/ktx2")
        fail("material '" + mat.name + "' has a texture that is neither PNG, JPEG, WebP nor KTX2");
      if (t->uv_set != 0 && t->uv_set != 1) fail("material '" + mat.name + "' has a texture on a set of texture coordinates it does not keep");
    }
    if (!mat.gltf_extras.empty() && nlohmann::json::parse(mat.gltf_extras, nullptr, false).is_discarded())
      fail("material '" + mat.name + "' has extras that are not JSON");
    for (const auto& extension : mat.gltf_extensions) {
      const std::string& name = extension.first;  // not a structured binding: clang 14 cannot capture one
      nlohmann::json j = nlohmann::json::parse(extension.second, nullptr, false);
      if (j.is_discarded()) fail("material '" + mat.name + "' has its extension " + name + " as text that is not JSON");
      for_each_texture_reference(j, [&](nlohmann::json& info) {
        const auto index = info["index"].get<int64_t>();
        if (index < 0 || static_cast<uint64_t>(index) >= mat.extension_textures.size())
          fail("material '" + mat.name + "' has its extension " + name + " name a texture it does not have");
      });
    }
    if (mat.alpha_mode != "OPAQUE" && mat.alpha_mode != "MASK" && mat.alpha_mode != "BLEND")
      fail("material '" + mat.name + "' has alpha mode '" + mat.alpha_mode + "'");
  }
}

void compute_normals(Mesh& m) {
  m.normals.assign(m.positions.size(), glm::vec3(0));
  for (const auto& t : m.triangles) {
    const glm::vec3 a = m.positions[t.x], b = m.positions[t.y], c = m.positions[t.z];
    const glm::vec3 n = glm::cross(b - a, c - a);  // length = twice the area: area weighting
    m.normals[t.x] += n;
    m.normals[t.y] += n;
    m.normals[t.z] += n;
  }
  for (auto& n : m.normals) {
    const float len = glm::length(n);
    n = len > 0 && std::isfinite(len) ? n / len : glm::vec3(0, 1, 0);
  }
}

Places places(const std::vector<glm::vec3>& positions) {
  // By the coordinates' bits, in a table of open addressing (a sort of 100K vertices took 9 ms, a
  // node-based hash map 6.7: as much as the rest of a sketch edit's normals).
  const size_t n = positions.size();
  auto bits = [](float f) {
    f += 0.0f;  // -0 as 0
    uint32_t b;
    std::memcpy(&b, &f, sizeof b);
    return b;
  };
  size_t size = 16;
  while (size < 2 * n) size *= 2;
  std::vector<uint32_t> slot(size, UINT32_MAX);  // a vertex at the slot's place, or none
  Places out;
  out.of.resize(n);
  for (uint32_t v = 0; v < n; ++v) {
    const uint32_t x = bits(positions[v].x), y = bits(positions[v].y), z = bits(positions[v].z);
    for (size_t h = ((size_t(x) * 0x9E3779B97F4A7C15ull) ^ (size_t(y) * 0xC2B2AE3D27D4EB4Full) ^ (size_t(z) * 0x165667B19E3779F9ull)) >> 20;; ++h) {
      uint32_t& u = slot[h & (size - 1)];
      if (u == UINT32_MAX) {
        u = v, out.of[v] = static_cast<uint32_t>(out.first.size()), out.first.push_back(v);
        break;
      }
      if (bits(positions[u].x) == x && bits(positions[u].y) == y && bits(positions[u].z) == z) {
        out.of[v] = out.of[u];
        break;
      }
    }
  }
  return out;
}

NormalClasses normal_classes(const Mesh& m) {
  const size_t n = m.positions.size();
  const Places at_place = places(m.positions);
  const std::vector<uint32_t>& place = at_place.of;
  std::vector<uint32_t> count(at_place.first.size(), 0);
  for (uint32_t p : place) ++count[p];
  std::vector<uint32_t> start(count.size() + 1, 0), at(n);
  for (size_t k = 0; k < count.size(); ++k) start[k + 1] = start[k] + count[k];
  std::vector<uint32_t> fill(start.begin(), start.end() - 1);
  for (uint32_t v = 0; v < n; ++v) at[fill[place[v]]++] = v;
  const bool normals = m.normals.size() == n;
  // Copies agree within a degree or so: a file's normals at a seam are the same vector written twice.
  constexpr float kAgree = 0.9998f;
  NormalClasses c;
  c.of.assign(n, UINT32_MAX);
  c.first.push_back(0);
  c.members.reserve(n);
  for (size_t k = 0; k < count.size(); ++k)
    for (uint32_t a = start[k]; a < start[k + 1]; ++a) {
      if (c.of[at[a]] != UINT32_MAX) continue;
      const uint32_t id = static_cast<uint32_t>(c.first.size() - 1);
      for (uint32_t b = a; b < start[k + 1]; ++b)
        if (c.of[at[b]] == UINT32_MAX && (!normals || glm::dot(m.normals[at[a]], m.normals[at[b]]) >= kAgree))
          c.of[at[b]] = id, c.members.push_back(at[b]);
      c.first.push_back(static_cast<uint32_t>(c.members.size()));
    }
  return c;
}

void compute_normals(Mesh& m, const NormalClasses& c) {
  if (c.of.size() != m.positions.size()) return compute_normals(m);
  std::vector<glm::vec3> sum(c.first.size() - 1, glm::vec3(0));
  for (const auto& t : m.triangles) {
    const glm::vec3 a = m.positions[t.x], b = m.positions[t.y], d = m.positions[t.z];
    const glm::vec3 n = glm::cross(b - a, d - a);  // length = twice the area: area weighting
    sum[c.of[t.x]] += n, sum[c.of[t.y]] += n, sum[c.of[t.z]] += n;
  }
  m.normals.resize(m.positions.size());
  for (size_t v = 0; v < m.positions.size(); ++v) {
    const glm::vec3 n = sum[c.of[v]];
    const float len = glm::length(n);
    m.normals[v] = len > 0 && std::isfinite(len) ? n / len : glm::vec3(0, 1, 0);
  }
}

int most_steps(size_t keys) {
  int most = 256;
  while (most > 1 && keys * static_cast<size_t>(most) > (size_t(1) << 20)) most /= 2;
  return most;
}

KeySpan key_span(const std::vector<float>& times, float time, bool step) {
  const auto after = std::upper_bound(times.begin(), times.end(), time);
  if (after == times.begin()) return {0, 0, 0};
  if (after == times.end()) return {times.size() - 1, times.size() - 1, 0};
  const size_t b = static_cast<size_t>(after - times.begin()), a = b - 1;
  const float span = times[b] - times[a];
  return {a, b, step || !(span > 0) ? 0.0f : (time - times[a]) / span};
}

MorphWeights merged_weights(const std::vector<WeightChannel>& channels, const std::vector<MorphTarget>& shapes) {
  MorphWeights w;
  if (channels.empty()) return w;
  for (const WeightChannel& k : channels) w.times.insert(w.times.end(), k.times.begin(), k.times.end());
  std::sort(w.times.begin(), w.times.end());
  w.times.erase(std::unique(w.times.begin(), w.times.end()), w.times.end());
  w.step = channels[0].step;
  const size_t n = shapes.size();
  w.values.resize(w.times.size() * n);
  for (size_t i = 0; i < w.times.size(); ++i)
    for (size_t q = 0; q < n; ++q) w.values[i * n + q] = shapes[q].weight;
  for (const WeightChannel& k : channels) {
    if (k.times.empty()) continue;
    const size_t width = k.shapes.size();
    for (size_t i = 0; i < w.times.size(); ++i) {
      const KeySpan at = key_span(k.times, w.times[i], k.step);
      for (size_t q = 0; q < width; ++q)
        if (k.shapes[q] >= 0 && static_cast<size_t>(k.shapes[q]) < n)
          w.values[i * n + k.shapes[q]] = (1 - at.f) * k.values[at.a * width + q] + at.f * k.values[at.b * width + q];
    }
  }
  return w;
}

void rebase_track(JointTrack& track, const glm::mat4& between) {
  // The parent node is the parent joint (its transform found as a product of two, so not exactly
  // the identity): the keys are left exactly as they are.
  bool identity = true;
  for (int c = 0; c < 4; ++c)
    for (int r = 0; r < 4; ++r) identity = identity && std::abs(between[c][r] - (c == r ? 1.0f : 0.0f)) < 1e-6f;
  if (identity) return;
  // `between` as a turn, a shift and a scale (taken as uniform: its columns' mean length), such as
  // a parent node's unit conversion (Blender's FBX armature is scaled 100, a .glb of a mesh in
  // centimetres scales its skeleton 0.01): the keys move, turn and scale with it.
  glm::mat3 turn(between);
  float scale = 0;
  for (int c = 0; c < 3; ++c) scale += glm::length(turn[c]) / 3, turn[c] = glm::normalize(turn[c]);
  const glm::quat q = glm::quat_cast(turn);
  const glm::vec3 shift(between[3]);
  for (auto& p : track.translations) p = scale * (turn * p) + shift;
  for (auto& r : track.rotations) {
    const glm::quat turned = glm::normalize(q * glm::quat(r.w, r.x, r.y, r.z));
    r = glm::vec4(turned.x, turned.y, turned.z, turned.w);
  }
  for (auto& s : track.scales) s *= scale;
}

glm::vec4 clamp_colour(glm::vec4 c) {
  for (int k = 0; k < 4; ++k) c[k] = std::isnan(c[k]) ? 1.0f : std::clamp(c[k], 0.0f, 1.0f);
  return c;
}
// The sRGB transfer function (IEC 61966-2-1), as glTF's specification gives it.
glm::vec4 srgb_to_linear(glm::vec4 c) {
  c = clamp_colour(c);
  for (int k = 0; k < 3; ++k) c[k] = c[k] <= 0.04045f ? c[k] / 12.92f : std::pow((c[k] + 0.055f) / 1.055f, 2.4f);
  return c;
}
glm::vec4 linear_to_srgb(glm::vec4 c) {
  c = clamp_colour(c);
  for (int k = 0; k < 3; ++k) c[k] = c[k] <= 0.0031308f ? c[k] * 12.92f : 1.055f * std::pow(c[k], 1 / 2.4f) - 0.055f;
  return clamp_colour(c);
}

}  // namespace scaffold
