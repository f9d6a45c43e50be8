// scaffold — mesh library. SPDX-License-Identifier: MIT
// glTF 2.0 in and out through tinygltf (its implementation is compiled into Debian's
// libtinygltf; this is the one translation unit that includes its header).
#include <tiny_gltf.h>

#include <draco/compression/decode.h>
#include <meshoptimizer.h>

#include <algorithm>
#include <array>
#include <cstring>
#include <functional>
#include <glm/gtc/matrix_transform.hpp>
#include <glm/gtc/quaternion.hpp>
#include <glm/gtc/type_ptr.hpp>
#include <glm/gtx/matrix_decompose.hpp>
#include <filesystem>
#include <fstream>
#include <map>
#include <nlohmann/json.hpp>
#include <numeric>
#include <optional>
#include <set>
#include <sstream>
#include <stdexcept>

#include "nodes/mesh/mesh_io.h"

namespace scaffold::detail {
namespace {

glm::mat4 node_local(const tinygltf::Node& n) {
  if (n.matrix.size() == 16) {
    glm::dmat4 m;
    std::memcpy(glm::value_ptr(m), n.matrix.data(), sizeof(double) * 16);
    return glm::mat4(m);
  }
  glm::mat4 t(1);
  if (n.translation.size() == 3) t = glm::translate(t, glm::vec3(n.translation[0], n.translation[1], n.translation[2]));
  if (n.rotation.size() == 4)
    t *= glm::mat4_cast(glm::quat(float(n.rotation[3]), float(n.rotation[0]), float(n.rotation[1]), float(n.rotation[2])));
  if (n.scale.size() == 3) t = glm::scale(t, glm::vec3(n.scale[0], n.scale[1], n.scale[2]));
  return t;
}

// Reads an accessor as floats (normalised integers scaled) or as unsigned integers. A sparse one
// (glTF's: the few elements that differ from its base, or from zeros; Blender and glTF-Transform
// write blend shapes so) is read whole into a dense copy when it is opened.
class AccessorReader {
 public:
  // `components`, if given: how many each element must have (3 for a VEC3), or the accessor is
  // refused (one with fewer would be read past its elements).
  AccessorReader(const tinygltf::Model& m, int index, const std::string& path, const char* what, int components = 0) : m_(m) {
    if (index < 0 || index >= static_cast<int>(m.accessors.size())) throw std::runtime_error(path + ": " + what + " accessor out of range");
    a_ = &m.accessors[index];
    comps_ = tinygltf::GetNumComponentsInType(a_->type);
    if (comps_ <= 0) throw std::runtime_error(path + ": " + what + " has an unknown element type");
    if (components && comps_ != components)
      throw std::runtime_error(path + ": " + what + " has " + std::to_string(comps_) + " components an element, not " + std::to_string(components));
    csize_ = tinygltf::GetComponentSizeInBytes(a_->componentType);
    if (csize_ <= 0) throw std::runtime_error(path + ": " + what + " has an unknown component type");
    if (a_->bufferView < 0) {
      zeros_ = true;  // all zeros, per the spec, unless sparse
    } else {
      const auto [buf, view_end] = view_bytes(a_->bufferView, path, what);
      const auto& view = m.bufferViews[a_->bufferView];
      stride_ = view.byteStride ? view.byteStride : comps_ * csize_;
      base_ = view.byteOffset + a_->byteOffset;
      const size_t need = a_->count == 0 ? 0 : base_ + stride_ * (a_->count - 1) + comps_ * csize_;
      if (need > view_end) throw std::runtime_error(path + ": " + what + " accessor reaches past its buffer");
      data_ = buf;
    }
    if (a_->sparse.isSparse) densify(path, what);
  }
  size_t count() const { return a_->count; }
  int components() const { return comps_; }
  double get(size_t i, int c) const {
    if (c >= comps_) return 0;
    if (!dense_.empty()) return dense_[i * comps_ + c];
    if (zeros_) return 0;
    return component(data_ + base_ + stride_ * i + c * csize_, a_->componentType);
  }

 private:
  // The bytes of buffer view `v`'s buffer, and where the view ends in it, checked.
  std::pair<const unsigned char*, size_t> view_bytes(int v, const std::string& path, const char* what) const {
    if (v < 0 || v >= static_cast<int>(m_.bufferViews.size())) throw std::runtime_error(path + ": " + what + " buffer view out of range");
    const auto& view = m_.bufferViews[v];
    if (view.buffer < 0 || view.buffer >= static_cast<int>(m_.buffers.size())) throw std::runtime_error(path + ": " + what + " buffer out of range");
    const auto& buf = m_.buffers[view.buffer].data;
    if (view.byteOffset + view.byteLength > buf.size()) throw std::runtime_error(path + ": " + what + " buffer view reaches past its buffer");
    return {buf.data(), view.byteOffset + view.byteLength};
  }
  double component(const unsigned char* p, int type) const {
    switch (type) {
      case TINYGLTF_COMPONENT_TYPE_FLOAT: { float f; std::memcpy(&f, p, 4); return f; }
      case TINYGLTF_COMPONENT_TYPE_UNSIGNED_BYTE: return a_->normalized ? *p / 255.0 : *p;
      case TINYGLTF_COMPONENT_TYPE_BYTE: { int8_t v; std::memcpy(&v, p, 1); return a_->normalized ? std::max(v / 127.0, -1.0) : v; }
      case TINYGLTF_COMPONENT_TYPE_UNSIGNED_SHORT: { uint16_t v; std::memcpy(&v, p, 2); return a_->normalized ? v / 65535.0 : v; }
      case TINYGLTF_COMPONENT_TYPE_SHORT: { int16_t v; std::memcpy(&v, p, 2); return a_->normalized ? std::max(v / 32767.0, -1.0) : v; }
      case TINYGLTF_COMPONENT_TYPE_UNSIGNED_INT: { uint32_t v; std::memcpy(&v, p, 4); return v; }
      default: return 0;
    }
  }
  // The base (its buffer view's elements, or zeros) with the sparse elements put in. Its count,
  // which no buffer bounds where it has no base, is held to what a character could have.
  void densify(const std::string& path, const char* what) {
    const auto& sp = a_->sparse;
    const size_t n = a_->count, k = sp.count < 0 ? 0 : static_cast<size_t>(sp.count);
    if (n > (size_t(1) << 26))
      throw std::runtime_error(path + ": " + what + " is a sparse accessor of " + std::to_string(n) + " elements, more than scaffold reads");
    std::vector<double> dense(n * comps_, 0.0);
    if (!zeros_)
      for (size_t i = 0; i < n; ++i)
        for (int c = 0; c < comps_; ++c) dense[i * comps_ + c] = get(i, c);
    const int isize = tinygltf::GetComponentSizeInBytes(sp.indices.componentType);
    if (sp.indices.componentType != TINYGLTF_COMPONENT_TYPE_UNSIGNED_BYTE && sp.indices.componentType != TINYGLTF_COMPONENT_TYPE_UNSIGNED_SHORT &&
        sp.indices.componentType != TINYGLTF_COMPONENT_TYPE_UNSIGNED_INT)
      throw std::runtime_error(path + ": " + what + " is sparse with indices that are not unsigned integers");
    const auto [ibuf, iend] = view_bytes(sp.indices.bufferView, path, what);
    const auto [vbuf, vend] = view_bytes(sp.values.bufferView, path, what);
    const size_t ifrom = m_.bufferViews[sp.indices.bufferView].byteOffset + std::max(0, sp.indices.byteOffset);
    const size_t vfrom = m_.bufferViews[sp.values.bufferView].byteOffset + std::max(0, sp.values.byteOffset);
    if (ifrom + k * isize > iend || vfrom + k * comps_ * csize_ > vend)
      throw std::runtime_error(path + ": " + what + " is sparse and reaches past its buffer");
    for (size_t j = 0; j < k; ++j) {
      const unsigned char* q = ibuf + ifrom + j * isize;  // an index, never normalised
      uint32_t at32 = 0;
      if (isize == 1) at32 = *q;
      else if (isize == 2) { uint16_t v; std::memcpy(&v, q, 2); at32 = v; }
      else std::memcpy(&at32, q, 4);
      const size_t at = at32;
      if (at >= n) throw std::runtime_error(path + ": " + what + " is sparse with an index past its " + std::to_string(n) + " elements");
      for (int c = 0; c < comps_; ++c) dense[at * comps_ + c] = component(vbuf + vfrom + (j * comps_ + c) * csize_, a_->componentType);
    }
    dense_ = std::move(dense);
    if (dense_.empty()) zeros_ = true;
  }

  const tinygltf::Model& m_;
  const tinygltf::Accessor* a_ = nullptr;
  const unsigned char* data_ = nullptr;
  size_t stride_ = 0, base_ = 0;
  int comps_ = 0, csize_ = 0;
  bool zeros_ = false;
  std::vector<double> dense_;  // a sparse accessor's elements
};

// What tinygltf's image callback keeps into, and the model being read.
struct KeptImages {
  std::map<int, std::string> bytes;  // per image
  const tinygltf::Model* model = nullptr;
};

// tinygltf's image callback: keeps each image's bytes as they are in the file (PNG or JPEG),
// undecoded, for the materials (they are written back as they came). tinygltf 2.5 checks an
// image's buffer view and buffer indices but not that the view lies within its buffer, and hands
// over the bytes from its offset for its length: checked here, against the buffers already read
// (found by fuzzing: a view past its buffer was read beyond it).
bool keep_image_bytes(tinygltf::Image* image, const int index, std::string* err, std::string*, int, int, const unsigned char* bytes, int size,
                      void* user) {
  auto& kept = *static_cast<KeptImages*>(user);
  if (image && image->bufferView >= 0 && kept.model) {
    const tinygltf::Model& m = *kept.model;
    const auto& view = m.bufferViews.at(static_cast<size_t>(image->bufferView));
    const size_t buffer = m.buffers.at(static_cast<size_t>(view.buffer)).data.size();
    if (view.byteOffset > buffer || view.byteLength > buffer - view.byteOffset) {
      if (err)
        *err += "image " + std::to_string(index) + "'s buffer view " + std::to_string(image->bufferView) + " reaches past its buffer (" +
                std::to_string(view.byteOffset) + " + " + std::to_string(view.byteLength) + " bytes of " + std::to_string(buffer) + ")";
      return false;
    }
  }
  if (index >= 0 && bytes && size > 0) kept.bytes[index].assign(reinterpret_cast<const char*>(bytes), size);
  return true;
}

// The glTF extension through which a texture of `mime` (image_mime's) names its image, or null for
// one glTF itself holds (PNG, JPEG).
const char* texture_extension(const std::string& mime) {
  return mime == "image/webp" ? "EXT_texture_webp" : mime == "image/ktx2" ? "KHR_texture_basisu" : nullptr;
}

// A texture a glTF material names, as its image's bytes, on the first or second set of texture
// coordinates. None for an image in another format (through an extension), nor for a texture on a
// third set: scaffold keeps two.
Texture texture_of(const tinygltf::Model& model, const std::map<int, std::string>& images, int index, int tex_coord,
                   const tinygltf::ExtensionMap& extensions) {
  Texture out;
  // KHR_texture_transform: where the UVs are placed on the image, and perhaps another UV set.
  if (auto it = extensions.find("KHR_texture_transform"); it != extensions.end() && it->second.IsObject()) {
    const tinygltf::Value& t = it->second;
    auto pair = [&](const char* key, glm::vec2& to) {
      const tinygltf::Value& v = t.Get(key);
      if (v.IsArray() && v.ArrayLen() == 2 && v.Get(0).IsNumber() && v.Get(1).IsNumber())
        to = glm::vec2(v.Get(0).GetNumberAsDouble(), v.Get(1).GetNumberAsDouble());
    };
    pair("offset", out.offset);
    pair("scale", out.scale);
    if (t.Get("rotation").IsNumber()) out.rotation = static_cast<float>(t.Get("rotation").GetNumberAsDouble());
    if (t.Get("texCoord").IsInt()) tex_coord = t.Get("texCoord").GetNumberAsInt();
  }
  if (index < 0 || index >= static_cast<int>(model.textures.size()) || tex_coord < 0 || tex_coord > 1) return Texture{};
  out.uv_set = tex_coord;
  // Its sampler's filters and wrapping, REPEAT (the default) as none said.
  if (const int s = model.textures[index].sampler; s >= 0 && s < static_cast<int>(model.samplers.size())) {
    const tinygltf::Sampler& sampler = model.samplers[s];
    auto known = [](int v, std::initializer_list<int> of) { return std::find(of.begin(), of.end(), v) != of.end() ? v : 0; };
    out.mag_filter = known(sampler.magFilter, {9728, 9729});
    out.min_filter = known(sampler.minFilter, {9728, 9729, 9984, 9985, 9986, 9987});
    out.wrap_s = known(sampler.wrapS, {33071, 33648});
    out.wrap_t = known(sampler.wrapT, {33071, 33648});
  }
  // The texture's own image (PNG or JPEG), else its EXT_texture_webp image, else its
  // KHR_texture_basisu one (KTX2): a file with a fallback keeps it, which every reader reads.
  auto image = [&](int source) -> const std::string* {
    auto it = images.find(source);
    return source < 0 || source >= static_cast<int>(model.images.size()) || it == images.end() || image_mime(it->second).empty() ? nullptr
                                                                                                                                : &it->second;
  };
  const std::string* bytes = image(model.textures[index].source);
  for (const char* extension : {"EXT_texture_webp", "KHR_texture_basisu"})
    if (auto it = model.textures[index].extensions.find(extension);
        !bytes && it != model.textures[index].extensions.end() && it->second.IsObject() && it->second.Get("source").IsInt())
      bytes = image(it->second.Get("source").GetNumberAsInt());
  if (!bytes) return out;
  out.mime = image_mime(*bytes);
  out.bytes = *bytes;
  return out;
}

// A glTF extension's value as JSON, and back, to keep one scaffold does not read (tinygltf holds
// it as its own tree; nlohmann's text is what a Mesh keeps).
nlohmann::json to_json(const tinygltf::Value& v) {
  if (v.IsBool()) return v.Get<bool>();
  if (v.IsInt()) return v.GetNumberAsInt();
  if (v.IsNumber()) return v.GetNumberAsDouble();
  if (v.IsString()) return v.Get<std::string>();
  if (v.IsArray()) {
    nlohmann::json a = nlohmann::json::array();
    for (size_t i = 0; i < v.ArrayLen(); ++i) a.push_back(to_json(v.Get(static_cast<int>(i))));
    return a;
  }
  if (v.IsObject()) {
    nlohmann::json o = nlohmann::json::object();
    for (const std::string& key : v.Keys()) o[key] = to_json(v.Get(key));
    return o;
  }
  return nullptr;
}
tinygltf::Value to_value(const nlohmann::json& j) {
  if (j.is_boolean()) return tinygltf::Value(j.get<bool>());
  if (j.is_number_integer() && j.get<int64_t>() == static_cast<int>(j.get<int64_t>())) return tinygltf::Value(j.get<int>());
  if (j.is_number()) return tinygltf::Value(j.get<double>());
  if (j.is_string()) return tinygltf::Value(j.get<std::string>());
  if (j.is_array()) {
    tinygltf::Value::Array a;
    for (const auto& item : j) a.push_back(to_value(item));
    return tinygltf::Value(std::move(a));
  }
  if (j.is_object()) {
    tinygltf::Value::Object o;
    for (const auto& [key, item] : j.items()) o[key] = to_value(item);
    return tinygltf::Value(std::move(o));
  }
  return tinygltf::Value();
}
// The glTF's materials as scaffold keeps them: the metallic-roughness model's factors and
// textures, the normal, occlusion and emissive textures, alpha mode and sidedness, and their other
// extensions as they are, with the textures those name (a clear coat's, sheen's). An extension
// naming a texture that is not kept (texture_of's) is not kept: `dropped` counts the materials it
// was dropped from. `coat_normals`: the materials whose clear coat's normal map is not kept (below).
std::vector<Material> materials_of(const tinygltf::Model& model, const std::map<int, std::string>& images, std::map<std::string, int>& dropped,
                                   std::vector<std::string>& coat_normals) {
  std::vector<Material> out;
  for (const auto& g : model.materials) {
    Material m;
    m.name = g.name;
    const auto& pbr = g.pbrMetallicRoughness;
    if (const auto& f = pbr.baseColorFactor; f.size() == 4) m.base_color = glm::vec4(f[0], f[1], f[2], f[3]);
    m.base_texture = texture_of(model, images, pbr.baseColorTexture.index, pbr.baseColorTexture.texCoord, pbr.baseColorTexture.extensions);
    m.metallic = static_cast<float>(pbr.metallicFactor), m.roughness = static_cast<float>(pbr.roughnessFactor);
    m.metallic_roughness = texture_of(model, images, pbr.metallicRoughnessTexture.index, pbr.metallicRoughnessTexture.texCoord, pbr.metallicRoughnessTexture.extensions);
    m.normal = texture_of(model, images, g.normalTexture.index, g.normalTexture.texCoord, g.normalTexture.extensions);
    m.normal_scale = static_cast<float>(g.normalTexture.scale);
    m.occlusion = texture_of(model, images, g.occlusionTexture.index, g.occlusionTexture.texCoord, g.occlusionTexture.extensions);
    m.occlusion_strength = static_cast<float>(g.occlusionTexture.strength);
    m.emissive = texture_of(model, images, g.emissiveTexture.index, g.emissiveTexture.texCoord, g.emissiveTexture.extensions);
    if (g.emissiveFactor.size() == 3) m.emissive_factor = glm::vec3(g.emissiveFactor[0], g.emissiveFactor[1], g.emissiveFactor[2]);
    m.alpha_mode = g.alphaMode == "MASK" || g.alphaMode == "BLEND" ? g.alphaMode : "OPAQUE";
    m.alpha_cutoff = static_cast<float>(g.alphaCutoff);
    m.double_sided = g.doubleSided;
    for (const auto& [name, value] : g.extensions) {
      nlohmann::json j = to_json(value);
      // A clear coat's normal map on a material with no normal map of its own needs the file's
      // tangents, which scaffold does not keep (a reader generates them, but only for a normal-mapped
      // material): written without them, the file would be invalid. It is left out, and said.
      if (name == "KHR_materials_clearcoat" && g.normalTexture.index < 0 && j.is_object() && j.contains("clearcoatNormalTexture")) {
        j.erase("clearcoatNormalTexture");
        coat_normals.push_back(g.name);
      }
      std::vector<Texture> textures;
      bool whole = true;
      for_each_texture_reference(j, [&](nlohmann::json& info) {
        tinygltf::ExtensionMap placed;  // the reference's own KHR_texture_transform, which texture_of reads
        if (info.contains("extensions") && info["extensions"].is_object())
          for (const auto& [key, item] : info["extensions"].items()) placed[key] = to_value(item);
        const int tex_coord = info.contains("texCoord") && info["texCoord"].is_number_integer() ? info["texCoord"].get<int>() : 0;
        Texture t = texture_of(model, images, info["index"].get<int>(), tex_coord, placed);
        whole &= !t.bytes.empty();
        info["index"] = m.extension_textures.size() + textures.size();
        textures.push_back(std::move(t));
      });
      if (!whole) {
        ++dropped[name];
        continue;
      }
      m.gltf_extensions[name] = j.dump();
      for (Texture& t : textures) m.extension_textures.push_back(std::move(t));
    }
    if (g.extras.Type() != tinygltf::NULL_TYPE) m.gltf_extras = to_json(g.extras).dump();
    out.push_back(std::move(m));
  }
  return out;
}

// The textures a material names that the file does not hold: a texture index past the file's
// textures, or a texture with no image, or an image index past its images (a broken exporter's, a
// hand edit's), which every reader reads as untextured. A missing image file is said where the
// images are read.
std::vector<std::string> broken_texture_references(const tinygltf::Model& model) {
  std::vector<std::string> out;
  const int textures = static_cast<int>(model.textures.size()), images = static_cast<int>(model.images.size());
  auto count = [](int n, const char* what) { return std::to_string(n) + " " + what + (n == 1 ? "" : "s"); };
  for (const auto& g : model.materials) {
    const auto& pbr = g.pbrMetallicRoughness;
    const std::pair<const char*, int> slots[] = {{"base colour", pbr.baseColorTexture.index},
                                                 {"metallic-roughness", pbr.metallicRoughnessTexture.index},
                                                 {"normal", g.normalTexture.index},
                                                 {"occlusion", g.occlusionTexture.index},
                                                 {"emissive", g.emissiveTexture.index}};
    for (const auto& [slot, index] : slots) {
      if (index < 0) continue;
      const std::string which = std::string("the ") + slot + " texture of material '" + g.name + "'";
      if (index >= textures) {
        out.push_back(which + ": it names texture " + std::to_string(index) + ", and the file holds " + count(textures, "texture"));
        continue;
      }
      const tinygltf::Texture& t = model.textures[index];
      std::vector<int> sources;
      if (t.source >= 0) sources.push_back(t.source);
      for (const char* extension : {"EXT_texture_webp", "KHR_texture_basisu"})
        if (auto it = t.extensions.find(extension); it != t.extensions.end() && it->second.IsObject() && it->second.Get("source").IsInt())
          sources.push_back(it->second.Get("source").GetNumberAsInt());
      if (sources.empty())
        out.push_back(which + ": its texture " + std::to_string(index) + " names no image");
      else if (std::none_of(sources.begin(), sources.end(), [&](int i) { return i >= 0 && i < images; }))
        out.push_back(which + ": its texture " + std::to_string(index) + " names image " + std::to_string(sources.front()) +
                      ", and the file holds " + count(images, "image"));
    }
  }
  return out;
}

// tinygltf's own file access, noting every file a .gltf's buffers and images name (besides the
// file itself), found or not; a file not there as named is looked for ignoring case, as for the
// other formats (file_beside).
struct Noting {
  std::string main;
  std::vector<std::string>* side_files;
  std::map<std::string, std::string> found;  // a file as named -> as the disk spells it
  void note(const std::string& file) const {
    if (side_files) note_side_file(*side_files, file, main);
  }
  // `file` as the disk spells it, "" if it is not there.
  std::string on_disk(const std::string& file) {
    if (tinygltf::FileExists(file, nullptr)) return file;
    if (auto it = found.find(file); it != found.end()) return it->second;
    const std::filesystem::path folder = std::filesystem::path(main).parent_path();
    const std::string prefix = folder.string() + "/";
    std::string spelled;
    if (!folder.empty() && file.rfind(prefix, 0) == 0)
      if (const auto at = on_disk_ignoring_case(folder, file.substr(prefix.size())); !at.empty()) spelled = at.string();
    if (!spelled.empty()) note(spelled);
    return found[file] = spelled;
  }
};
bool noting_exists(const std::string& file, void* user) {
  auto* noting = static_cast<Noting*>(user);
  noting->note(file);
  return !noting->on_disk(file).empty();
}
bool noting_read(std::vector<unsigned char>* out, std::string* err, const std::string& file, void* user) {
  auto* noting = static_cast<Noting*>(user);
  noting->note(file);
  const std::string spelled = noting->on_disk(file);
  return tinygltf::ReadWholeFile(out, err, spelled.empty() ? file : spelled, nullptr);
}

// A primitive's morph targets, into the mesh's blend shapes by name (a glTF mesh names its targets
// in `extras.targetNames`, as Blender writes them; one it does not name is "target_<k>"): the
// offsets of its `count` vertices, from `base`, turned by each vertex's matrix `placed`. A blend
// shape another primitive also has gets these vertices' offsets; a new one starts at zero for the
// vertices before them. Returns, per target, its blend shape.
std::vector<int> read_targets(const tinygltf::Model& model, int mesh_index, const tinygltf::Primitive& prim, const std::string& path,
                              const std::vector<glm::mat4>& placed, size_t base, std::vector<MorphTarget>& morphs) {
  const tinygltf::Mesh& mesh = model.meshes[mesh_index];
  std::vector<int> shape_of;
  const tinygltf::Value names = mesh.extras.Get("targetNames");
  for (size_t k = 0; k < prim.targets.size(); ++k) {
    std::string name = "target_" + std::to_string(k);
    if (names.IsArray() && k < names.ArrayLen() && names.Get(static_cast<int>(k)).IsString()) name = names.Get(static_cast<int>(k)).Get<std::string>();
    auto it = std::find_if(morphs.begin(), morphs.end(), [&](const MorphTarget& t) { return t.name == name; });
    if (it == morphs.end()) {
      MorphTarget fresh;
      fresh.name = name;
      if (k < mesh.weights.size()) fresh.weight = static_cast<float>(mesh.weights[k]);
      morphs.push_back(std::move(fresh));
      it = morphs.end() - 1;
    }
    shape_of.push_back(static_cast<int>(it - morphs.begin()));
    const auto& target = prim.targets[k];
    const size_t count = placed.size();
    it->positions.resize(base + count, glm::vec3(0));
    if (auto at = target.find("POSITION"); at != target.end()) {
      AccessorReader d(model, at->second, path, "a morph target's POSITION", 3);
      if (d.count() != count) throw std::runtime_error(path + ": morph target '" + name + "' does not match its primitive's vertices");
      for (size_t i = 0; i < count; ++i) it->positions[base + i] = glm::mat3(placed[i]) * glm::vec3(d.get(i, 0), d.get(i, 1), d.get(i, 2));
    }
    if (auto at = target.find("NORMAL"); at != target.end()) {
      AccessorReader d(model, at->second, path, "a morph target's NORMAL", 3);
      if (d.count() != count) throw std::runtime_error(path + ": morph target '" + name + "' does not match its primitive's vertices");
      it->normals.resize(base + count, glm::vec3(0));
      for (size_t i = 0; i < count; ++i)
        it->normals[base + i] = glm::mat3(glm::transpose(glm::inverse(placed[i]))) * glm::vec3(d.get(i, 0), d.get(i, 1), d.get(i, 2));
    }
  }
  return shape_of;
}

// A glTF cubic spline (CUBICSPLINE: per key an in-tangent, the value and an out-tangent, `width`
// floats each, in `triples`) as keys that follow it when interpolated linearly, as scaffold plays
// and writes every animation. Each span between keys is cut into as many even steps (1, 2, 4, ...
// up to 256; a million keys a channel at most) as keep the line within a hundred-thousandth of the
// values' size of the curve at a quarter, half and three quarters of each step (the midpoint alone
// would pass an ease in and out, which meets its line there): a slow ease gets a few keys, a sharp
// overshoot many. `unit`: the values are quaternions, each normalised as the glTF specification
// says a reader must. Written by hand: tinygltf reads the keys and leaves their evaluation to the
// application.
void linear_from_cubic(const std::vector<float>& times, const std::vector<float>& triples, size_t width, bool unit, std::vector<float>& out_times,
                       std::vector<float>& out_values) {
  const size_t keys = times.size();
  double size = 1;
  for (size_t k = 0; k < keys; ++k)
    for (size_t c = 0; c < width; ++c) size = std::max(size, std::abs(double(triples[(3 * k + 1) * width + c])));
  const double tolerance = 1e-5 * size;
  // The curve over span k at s (0 to 1), into `at` (its value at s = 1 is the next key's).
  auto curve = [&](size_t k, double s, std::vector<double>& at) {
    at.resize(width);
    const double dt = double(times[k + 1]) - double(times[k]), s2 = s * s, s3 = s2 * s;
    const double h00 = 2 * s3 - 3 * s2 + 1, h10 = s3 - 2 * s2 + s, h01 = -2 * s3 + 3 * s2, h11 = s3 - s2;
    double norm = 0;
    for (size_t c = 0; c < width; ++c) {
      const double v0 = triples[(3 * k + 1) * width + c], out0 = triples[(3 * k + 2) * width + c];
      const double v1 = triples[(3 * k + 4) * width + c], in1 = triples[(3 * k + 3) * width + c];
      at[c] = h00 * v0 + h10 * dt * out0 + h01 * v1 + h11 * dt * in1;
      norm += at[c] * at[c];
    }
    if (unit && norm > 0)
      for (double& x : at) x /= std::sqrt(norm);
  };
  std::vector<double> a;
  auto put = [&](double time, const std::vector<double>& v) {
    out_times.push_back(static_cast<float>(time));
    for (double y : v) out_values.push_back(static_cast<float>(y));
  };
  if (keys == 1) {
    a.assign(triples.begin() + static_cast<std::ptrdiff_t>(width), triples.begin() + static_cast<std::ptrdiff_t>(2 * width));
    double norm = 0;
    for (double y : a) norm += y * y;
    if (unit && norm > 0)
      for (double& y : a) y /= std::sqrt(norm);
    put(times[0], a);
    return;
  }
  const int most = most_steps(keys);
  for (size_t k = 0; k + 1 < keys; ++k) {
    const double t0 = times[k], t1 = times[k + 1];
    const int steps = steps_to_follow([&](double s, std::vector<double>& v) { curve(k, s, v); }, tolerance, t1 > t0 ? most : 1);
    for (int i = 0; i < steps; ++i) curve(k, double(i) / steps, a), put(t0 + (t1 - t0) * i / steps, a);
  }
  if (keys > 1) curve(keys - 2, 1.0, a), put(times[keys - 1], a);
}

// Whether an animation channel holds its node still: every key one value (to a millionth of its
// size), a cubic spline's tangents all zero; a channel that cannot be read moves (read_animations
// says why).
bool holds_still(const tinygltf::Model& model, const tinygltf::Animation& ga, const tinygltf::AnimationChannel& ch) {
  if (ch.sampler < 0 || ch.sampler >= static_cast<int>(ga.samplers.size())) return true;  // passed over, nothing lost
  try {
    const tinygltf::AnimationSampler& sampler = ga.samplers[ch.sampler];
    const AccessorReader values(model, sampler.output, "", "");
    const bool cubic = sampler.interpolation == "CUBICSPLINE";
    const int n = values.components();
    const size_t count = values.count();
    const size_t first = cubic ? 1 : 0, per = cubic ? 3 : 1;
    if (count <= first) return true;
    double size = 0;
    for (int c = 0; c < n; ++c) size = std::max(size, std::abs(values.get(first, c)));
    const double within = 1e-6 * std::max(1.0, size);
    for (size_t e = 0; e < count; ++e)
      for (int c = 0; c < n; ++c) {
        const bool tangent = cubic && e % per != 1;
        if (std::abs(values.get(e, c) - (tangent ? 0.0 : values.get(first, c))) > within) return false;
      }
    return true;
  } catch (const std::exception&) {
    return false;
  }
}

// The glTF's animations: each channel of a skin's joint the keys of one property of its track
// (relative to its parent joint, rebase_track), and each `weights` channel of a node whose mesh
// has morph targets the weights of its blend shapes (`shapes_of_node`: per target, its blend
// shape), sampled at the times of every weights channel of the animation, the shapes none of them
// keys at their weights at rest. Channels of other nodes are not kept (each animation with any is
// told in `dropped`); a cubic spline is read as keys that follow it linearly (linear_from_cubic).
std::vector<Animation> read_animations(const tinygltf::Model& model, const std::map<int, int>& joint_of_node, const std::vector<int>& parent,
                                       const std::vector<glm::mat4>& world, const std::string& path, const Skin& skin,
                                       const std::map<int, std::vector<int>>& shapes_of_node, const std::vector<MorphTarget>& shapes,
                                       std::vector<std::string>& dropped) {
  std::vector<int> node_of_joint(skin.joint_count(), -1);
  for (auto [node, joint] : joint_of_node) node_of_joint[joint] = node;
  std::vector<Animation> out;
  for (size_t a = 0; a < model.animations.size(); ++a) {
    const tinygltf::Animation& ga = model.animations[a];
    Animation anim;
    anim.name = ga.name.empty() ? "animation_" + std::to_string(a) : ga.name;
    std::map<int, JointTrack> tracks;  // in the joints' order
    std::vector<WeightChannel> keyed;
    size_t passed_over = 0;
    for (const auto& ch : ga.channels) {
      if (ch.sampler < 0 || ch.sampler >= static_cast<int>(ga.samplers.size())) continue;
      const auto joint = joint_of_node.find(ch.target_node);
      const auto shaped = shapes_of_node.find(ch.target_node);
      const bool moves = joint != joint_of_node.end() && (ch.target_path == "translation" || ch.target_path == "rotation" || ch.target_path == "scale");
      const bool weighs = shaped != shapes_of_node.end() && ch.target_path == "weights";
      if (!moves && !weighs) {
        passed_over += !holds_still(model, ga, ch);
        continue;
      }
      const tinygltf::AnimationSampler& sampler = ga.samplers[ch.sampler];
      const AccessorReader in(model, sampler.input, path, "an animation's times"), values(model, sampler.output, path, "an animation's keys");
      const bool cubic = sampler.interpolation == "CUBICSPLINE";
      const size_t keys = in.count(), per = cubic ? 3 : 1;  // a cubic spline: in-tangent, value, out-tangent
      const size_t width = weighs ? shaped->second.size() : 1;  // a weights key is one value per target
      if (values.count() != keys * per * width)
        throw std::runtime_error(path + ": animation '" + anim.name + "' has a sampler whose keys do not match its times");
      const int components = weighs ? 1 : ch.target_path == "rotation" ? 4 : 3;
      if (in.components() != 1 || values.components() != components)
        throw std::runtime_error(path + ": animation '" + anim.name + "' has a " + ch.target_path + " channel whose keys are not " +
                                 (components == 1 ? "scalars" : components == 3 ? "VEC3s" : "VEC4s") + ", or whose times are not scalars");
      // The keys' times and values (`stride` floats a key), a cubic spline's as linear keys.
      const size_t stride = width * static_cast<size_t>(components);
      std::vector<float> times, flat;
      for (size_t k = 0; k < keys; ++k) times.push_back(static_cast<float>(in.get(k, 0)));
      for (size_t e = 0; e < keys * per * width; ++e)
        for (int c = 0; c < components; ++c) flat.push_back(static_cast<float>(values.get(e, c)));
      if (cubic) {
        std::vector<float> dense_times, dense;
        linear_from_cubic(times, flat, stride, ch.target_path == "rotation", dense_times, dense);
        times.swap(dense_times), flat.swap(dense);
      }
      if (weighs) {
        if (!times.empty()) keyed.push_back(WeightChannel{std::move(times), std::move(flat), shaped->second, sampler.interpolation == "STEP"});
        continue;
      }
      JointTrack& t = tracks[joint->second];
      t.joint = static_cast<uint32_t>(joint->second);
      t.step = sampler.interpolation == "STEP";
      for (size_t k = 0; k < times.size(); ++k) {
        const float* v = flat.data() + k * stride;
        if (ch.target_path == "rotation") {
          t.rotation_times.push_back(times[k]);
          t.rotations.push_back(glm::vec4(v[0], v[1], v[2], v[3]));
        } else {
          (ch.target_path == "translation" ? t.translation_times : t.scale_times).push_back(times[k]);
          (ch.target_path == "translation" ? t.translations : t.scales).push_back(glm::vec3(v[0], v[1], v[2]));
        }
      }
    }
    for (auto& [joint, t] : tracks) {
      const int node_parent = parent[node_of_joint[joint]], joint_parent = skin.parents[joint];
      const glm::mat4 up = node_parent >= 0 ? world[node_parent] : glm::mat4(1);
      rebase_track(t, joint_parent >= 0 ? glm::inverse(skin.rest_world[joint_parent]) * up : up);
      anim.tracks.push_back(std::move(t));
    }
    anim.weights = merged_weights(keyed, shapes);
    if (passed_over)
      dropped.push_back("animation '" + anim.name + "': " + std::to_string(passed_over) + " channel" + (passed_over == 1 ? "" : "s") +
                        " of nodes that are neither the skin's joints nor meshes with morph targets");
    if (!anim.tracks.empty() || !anim.weights.times.empty()) out.push_back(std::move(anim));
  }
  return out;
}

}  // namespace

namespace {
// A Draco attribute's values for every point, as `T`, into `out` (`comps` a point).
template <class T>
bool draco_values(const draco::Mesh& mesh, const draco::PointAttribute& a, int comps, std::vector<unsigned char>& out) {
  out.resize(static_cast<size_t>(mesh.num_points()) * comps * sizeof(T));
  T values[16] = {};
  for (draco::PointIndex i(0); i < mesh.num_points(); ++i) {
    if (!a.ConvertValue<T>(a.mapped_index(i), static_cast<int8_t>(comps), values)) return false;
    std::memcpy(out.data() + static_cast<size_t>(i.value()) * comps * sizeof(T), values, comps * sizeof(T));
  }
  return true;
}

// Geometry compressed with Draco (KHR_draco_mesh_compression), decoded into buffers of its own:
// each such primitive's indices and the attributes the extension names get plain buffer views,
// of the component types their accessors declare, which are then read as any other. Written
// here rather than through tinygltf's TINYGLTF_ENABLE_DRACO, whose decoder indexes the file's
// buffer views and attributes unchecked (a damaged file would be read out of bounds). A primitive
// whose accessors still have their data (the extension used, not required) is read as it is.
void decode_draco(tinygltf::Model& model, const std::string& path) {
  const bool required = std::count(model.extensionsRequired.begin(), model.extensionsRequired.end(), "KHR_draco_mesh_compression") > 0;
  std::map<int, std::shared_ptr<draco::Mesh>> decoded;  // per compressed buffer view
  auto add_view = [&](std::vector<unsigned char> bytes) {
    tinygltf::Buffer b;
    b.data = std::move(bytes);
    model.buffers.push_back(std::move(b));
    tinygltf::BufferView v;
    v.buffer = static_cast<int>(model.buffers.size()) - 1;
    v.byteLength = model.buffers.back().data.size();
    model.bufferViews.push_back(v);
    return static_cast<int>(model.bufferViews.size()) - 1;
  };
  for (auto& gmesh : model.meshes)
    for (auto& prim : gmesh.primitives) {
      const auto ext = prim.extensions.find("KHR_draco_mesh_compression");
      if (ext == prim.extensions.end()) continue;
      const auto position = prim.attributes.find("POSITION");
      const bool has_data = position != prim.attributes.end() && position->second >= 0 &&
                            position->second < static_cast<int>(model.accessors.size()) && model.accessors[position->second].bufferView >= 0;
      if (!required && has_data) continue;
      const std::string where = path + ": mesh '" + gmesh.name + "': its Draco-compressed geometry ";
      const tinygltf::Value& e = ext->second;
      if (!e.IsObject() || !e.Get("bufferView").IsInt() || !e.Get("attributes").IsObject()) throw std::runtime_error(where + "names no buffer view or attributes");
      const int view = e.Get("bufferView").GetNumberAsInt();
      if (view < 0 || view >= static_cast<int>(model.bufferViews.size())) throw std::runtime_error(where + "names a buffer view out of range");
      auto [it, fresh] = decoded.try_emplace(view);
      if (fresh) {
        const tinygltf::BufferView& bv = model.bufferViews[view];
        if (bv.buffer < 0 || bv.buffer >= static_cast<int>(model.buffers.size()) || bv.byteOffset + bv.byteLength > model.buffers[bv.buffer].data.size())
          throw std::runtime_error(where + "lies outside its buffer");
        draco::DecoderBuffer in;
        in.Init(reinterpret_cast<const char*>(model.buffers[bv.buffer].data.data() + bv.byteOffset), bv.byteLength);
        draco::Decoder decoder;
        auto result = decoder.DecodeMeshFromBuffer(&in);
        if (!result.ok() || !result.value()) throw std::runtime_error(where + "does not decode: " + result.status().error_msg_string());
        it->second = std::shared_ptr<draco::Mesh>(std::move(result).value());
      }
      const draco::Mesh& dm = *it->second;
      if (prim.indices >= 0) {
        if (prim.indices >= static_cast<int>(model.accessors.size())) throw std::runtime_error(path + ": indices accessor out of range");
        std::vector<unsigned char> bytes(static_cast<size_t>(dm.num_faces()) * 3 * 4);
        for (draco::FaceIndex f(0); f < dm.num_faces(); ++f)
          for (int k = 0; k < 3; ++k) {
            const uint32_t v = dm.face(f)[k].value();
            std::memcpy(bytes.data() + (static_cast<size_t>(f.value()) * 3 + k) * 4, &v, 4);
          }
        tinygltf::Accessor& a = model.accessors[prim.indices];
        a.bufferView = add_view(std::move(bytes)), a.byteOffset = 0, a.componentType = TINYGLTF_COMPONENT_TYPE_UNSIGNED_INT;
        a.count = static_cast<size_t>(dm.num_faces()) * 3, a.sparse.isSparse = false;
      }
      for (const auto& name : e.Get("attributes").Keys()) {
        const tinygltf::Value& id = e.Get("attributes").Get(name);
        const auto at = prim.attributes.find(name);
        if (!id.IsInt() || at == prim.attributes.end() || at->second < 0 || at->second >= static_cast<int>(model.accessors.size()))
          throw std::runtime_error(where + "names attribute " + name + ", which the primitive has no accessor for");
        const draco::PointAttribute* pa = dm.GetAttributeByUniqueId(static_cast<uint32_t>(id.GetNumberAsInt()));
        if (!pa) throw std::runtime_error(where + "has no attribute " + std::to_string(id.GetNumberAsInt()) + " for " + name);
        tinygltf::Accessor& a = model.accessors[at->second];
        const int comps = tinygltf::GetNumComponentsInType(a.type);
        if (comps <= 0 || comps > 16) throw std::runtime_error(where + "gives " + name + " an unknown element type");
        std::vector<unsigned char> bytes;
        bool ok = false;
        switch (a.componentType) {
          case TINYGLTF_COMPONENT_TYPE_FLOAT: ok = draco_values<float>(dm, *pa, comps, bytes); break;
          case TINYGLTF_COMPONENT_TYPE_UNSIGNED_BYTE: ok = draco_values<uint8_t>(dm, *pa, comps, bytes); break;
          case TINYGLTF_COMPONENT_TYPE_BYTE: ok = draco_values<int8_t>(dm, *pa, comps, bytes); break;
          case TINYGLTF_COMPONENT_TYPE_UNSIGNED_SHORT: ok = draco_values<uint16_t>(dm, *pa, comps, bytes); break;
          case TINYGLTF_COMPONENT_TYPE_SHORT: ok = draco_values<int16_t>(dm, *pa, comps, bytes); break;
          case TINYGLTF_COMPONENT_TYPE_UNSIGNED_INT: ok = draco_values<uint32_t>(dm, *pa, comps, bytes); break;
          default: break;
        }
        if (!ok) throw std::runtime_error(where + "cannot give " + name + " as its accessor's component type");
        a.bufferView = add_view(std::move(bytes)), a.byteOffset = 0, a.count = dm.num_points(), a.sparse.isSparse = false;
      }
    }
}
}  // namespace

namespace {
// What tinygltf 2.7 refuses in a compressed file, patched before it parses the file:
// - a primitive whose indices accessor has no buffer view, as a Draco-compressed one's has none
//   (its data is in the compressed view): the accessor is pointed at its primitive's compressed
//   view, and decode_draco gives it its decoded data after;
// - a meshopt fallback buffer with no data (EXT_meshopt_compression's `fallback`, as gltfpack
//   writes it): tinygltf takes a .glb's buffer without a uri for the binary chunk, and refuses it
//   when it is the longer, and a .gltf's for a file it cannot find. It is given a byte of its own;
//   decode_meshopt points every view of it at its decoded data after.
// Returns the file so patched (a .glb rebuilt around its new JSON), or "" if it needs no patch.
std::string patched_for_tinygltf(const std::string& path, bool binary) {
  // A .glb's JSON chunk only (its binary chunk is read only to rebuild it), a .gltf whole.
  std::ifstream in(path, std::ios::binary);
  std::string text;
  uint32_t json_length = 0;
  std::string head(20, '\0');
  if (binary) {
    if (!in.read(head.data(), 20)) return "";
    std::memcpy(&json_length, head.data() + 12, 4);
    std::error_code ec;
    if (json_length > std::filesystem::file_size(path, ec) || ec) return "";  // tinygltf says what is wrong with it
    text.resize(json_length);
    if (!in.read(text.data(), json_length)) return "";
  } else {
    text.assign(std::istreambuf_iterator<char>(in), std::istreambuf_iterator<char>());
  }
  if (text.find("KHR_draco_mesh_compression") == std::string::npos && text.find("meshopt_compression") == std::string::npos) return "";
  nlohmann::json j = nlohmann::json::parse(text, nullptr, false);
  if (!j.is_object() || !j["meshes"].is_array() || !j["accessors"].is_array()) return "";
  bool changed = false;
  if (j.contains("buffers") && j["buffers"].is_array())
    for (auto& b : j["buffers"]) {
      if (!b.is_object() || b.contains("uri") || !b.contains("extensions") || !b["extensions"].is_object()) continue;
      for (const char* name : {"EXT_meshopt_compression", "KHR_meshopt_compression"})
        if (b["extensions"].contains(name) && b["extensions"][name].is_object() && b["extensions"][name].value("fallback", false)) {
          b["uri"] = "data:application/octet-stream;base64,AA==", b["byteLength"] = 1;
          changed = true;
          break;
        }
    }
  for (auto& m : j["meshes"]) {
    if (!m.is_object() || !m["primitives"].is_array()) continue;
    for (auto& p : m["primitives"]) {
      if (!p.is_object() || !p["indices"].is_number_unsigned()) continue;
      const auto ext = p.value("extensions", nlohmann::json::object());
      if (!ext.is_object() || !ext.contains("KHR_draco_mesh_compression")) continue;
      const auto& d = ext["KHR_draco_mesh_compression"];
      const size_t i = p["indices"];
      if (!d.is_object() || !d.contains("bufferView") || i >= j["accessors"].size() || !j["accessors"][i].is_object()) continue;
      if (j["accessors"][i].contains("bufferView")) continue;
      if (!d["bufferView"].is_number_unsigned() || !j["bufferViews"].is_array() || d["bufferView"].get<size_t>() >= j["bufferViews"].size())
        throw std::runtime_error(path + ": mesh '" + (m.contains("name") && m["name"].is_string() ? m["name"].get<std::string>() : std::string()) + "': its Draco-compressed geometry names a buffer view out of range");
      j["accessors"][i]["bufferView"] = d["bufferView"];
      changed = true;
    }
  }
  if (!changed) return "";
  std::string patched = j.dump();
  if (!binary) return patched;
  patched.append((4 - patched.size() % 4) % 4, ' ');
  const std::string rest((std::istreambuf_iterator<char>(in)), std::istreambuf_iterator<char>());  // the binary chunk, as it was
  auto u32 = [](uint32_t v) { return std::string(reinterpret_cast<const char*>(&v), 4); };
  return head.substr(0, 8) + u32(static_cast<uint32_t>(20 + patched.size() + rest.size())) + u32(static_cast<uint32_t>(patched.size())) + "JSON" +
         patched + rest;
}

// Geometry compressed with meshoptimizer's codecs (EXT_meshopt_compression, as gltfpack -c writes
// it, and KHR_meshopt_compression): each compressed buffer view decoded, by meshoptimizer's own
// decoders, which check their input's bounds, into a buffer of its own that the view then points
// at, so that its accessors are read as any other. The view's own buffer is a fallback, empty
// unless the writer filled it for readers without the extension; the compressed data is read
// whether or not it is, so that the two cannot disagree.
void decode_meshopt(tinygltf::Model& model, const std::string& path) {
  for (size_t i = 0; i < model.bufferViews.size(); ++i) {
    tinygltf::BufferView& view = model.bufferViews[i];
    auto ext = view.extensions.find("EXT_meshopt_compression");
    if (ext == view.extensions.end()) ext = view.extensions.find("KHR_meshopt_compression");
    if (ext == view.extensions.end()) continue;
    const std::string where = path + ": buffer view " + std::to_string(i) + ": its compressed data (" + ext->first + ") ";
    const tinygltf::Value& e = ext->second;
    auto number = [&](const char* key, bool needed) -> size_t {
      const tinygltf::Value& v = e.Get(key);
      if (!v.IsNumber() && !v.IsInt()) {
        if (needed) throw std::runtime_error(where + "has no " + key);
        return 0;
      }
      const double d = v.GetNumberAsDouble();
      if (!(d >= 0) || d > double(1ull << 40) || d != std::floor(d)) {
        std::ostringstream said;
        said << d;
        throw std::runtime_error(where + "has " + key + " " + said.str() + ", not a whole number of at least 0");
      }
      return static_cast<size_t>(d);
    };
    if (!e.IsObject()) throw std::runtime_error(where + "is not described");
    const size_t buffer = number("buffer", true), offset = number("byteOffset", false), length = number("byteLength", true);
    const size_t stride = number("byteStride", true), count = number("count", true);
    const std::string mode = e.Get("mode").IsString() ? e.Get("mode").Get<std::string>() : "";
    const std::string filter = e.Get("filter").IsString() ? e.Get("filter").Get<std::string>() : "NONE";
    if (buffer >= model.buffers.size() || offset + length > model.buffers[buffer].data.size())
      throw std::runtime_error(where + "lies outside buffer " + std::to_string(buffer));
    const bool indices = mode == "TRIANGLES" || mode == "INDICES";
    if (mode != "ATTRIBUTES" && !indices) throw std::runtime_error(where + "has mode '" + mode + "', not ATTRIBUTES, TRIANGLES or INDICES");
    if (mode == "ATTRIBUTES" ? stride == 0 || stride % 4 != 0 || stride > 256 : stride != 2 && stride != 4)
      throw std::runtime_error(where + "has a byte stride of " + std::to_string(stride) + ", which its mode " + mode + " does not allow");
    if (mode == "TRIANGLES" && count % 3 != 0) throw std::runtime_error(where + "has " + std::to_string(count) + " indices, not whole triangles");
    // The codecs' best ratio is some 64 to 1 (a vertex byte that never changes costs two bits in
    // sixteen); a view claiming far more than that of its data is refused before it is allocated.
    if (count * stride > view.byteLength || count * stride > 1024 * (length + 64))
      throw std::runtime_error(where + "claims " + std::to_string(count) + " elements of " + std::to_string(stride) + " bytes, more than " +
                               (count * stride > view.byteLength ? "the view holds" : "its compressed bytes can hold"));
    std::vector<unsigned char> out(count * stride);  // not the view's length, which nothing bounds
    const unsigned char* in = model.buffers[buffer].data.data() + offset;
    const int rc = mode == "ATTRIBUTES" ? meshopt_decodeVertexBuffer(out.data(), count, stride, in, length)
                   : mode == "TRIANGLES" ? meshopt_decodeIndexBuffer(out.data(), count, stride, in, length)
                                         : meshopt_decodeIndexSequence(out.data(), count, stride, in, length);
    if (rc != 0)
      throw std::runtime_error(where + "does not decode (meshoptimizer " + std::to_string(MESHOPTIMIZER_VERSION / 1000) + "." +
                               std::to_string(MESHOPTIMIZER_VERSION % 1000 / 10) + ", error " + std::to_string(rc) +
                               "): it is damaged, or written by a newer codec version than this one reads");
    if (filter == "OCTAHEDRAL" && mode == "ATTRIBUTES" && (stride == 4 || stride == 8)) meshopt_decodeFilterOct(out.data(), count, stride);
    else if (filter == "QUATERNION" && mode == "ATTRIBUTES" && stride == 8) meshopt_decodeFilterQuat(out.data(), count, stride);
    else if (filter == "EXPONENTIAL" && mode == "ATTRIBUTES") meshopt_decodeFilterExp(out.data(), count, stride);
    else if (filter != "NONE") throw std::runtime_error(where + "has filter '" + filter + "', which scaffold does not read for mode " + mode + " and a stride of " + std::to_string(stride));
    tinygltf::Buffer decoded;
    decoded.data = std::move(out);
    model.buffers.push_back(std::move(decoded));
    view.buffer = static_cast<int>(model.buffers.size()) - 1;
    view.byteOffset = 0, view.byteLength = model.buffers.back().data.size();
  }
}
}  // namespace

namespace {
// The names of a glTF's cameras or lights, for counted_names.
template <class Named>
std::vector<std::string> names_of(const std::vector<Named>& objects) {
  std::vector<std::string> out;
  for (const auto& o : objects) out.push_back(o.name);
  return out;
}
}  // namespace

Mesh load_gltf(const std::string& path, std::vector<std::string>* side_files, std::vector<std::string>* not_kept) {
  tinygltf::TinyGLTF loader;
  tinygltf::Model model;
  std::string err, warn;
  KeptImages kept;
  kept.model = &model;
  std::map<int, std::string>& images = kept.bytes;
  loader.SetImageLoader(keep_image_bytes, &kept);
  Noting noting{path, side_files, {}};
  loader.SetFsCallbacks({noting_exists, tinygltf::ExpandFilePath, noting_read, tinygltf::WriteWholeFile, &noting});
  const bool binary = path.size() >= 4 && (path.substr(path.size() - 4) == ".glb" || path.substr(path.size() - 4) == ".GLB");
  // glTF 1.0 (a .glb of container version 1, a .gltf whose asset says "1.x"), which tinygltf does
  // not read (it finds nothing in such a .gltf, and refuses such a .glb), is Assimp's to read.
  if (binary) {
    std::ifstream head(path, std::ios::binary);
    char magic[8] = {};
    uint32_t container = 0;
    if (head.read(magic, 8) && std::memcmp(magic, "glTF", 4) == 0 && (std::memcpy(&container, magic + 4, 4), container == 1)) {
      try {
        return load_assimp(path, side_files, not_kept);
      } catch (const std::runtime_error&) {
        throw std::runtime_error(path + ": a binary glTF 1.0, which neither tinygltf nor Debian's Assimp reads: convert it to glTF 2.0 "
                                 "(Khronos's glTF-Pipeline, or Blender)");
      }
    }
  }
  bool ok = false;
  if (std::string patched = patched_for_tinygltf(path, binary); !patched.empty()) {
    const std::string dir = std::filesystem::path(path).parent_path().string();
    ok = binary ? loader.LoadBinaryFromMemory(&model, &err, &warn, reinterpret_cast<const unsigned char*>(patched.data()),
                                              static_cast<unsigned>(patched.size()), dir)
                : loader.LoadASCIIFromString(&model, &err, &warn, patched.data(), static_cast<unsigned>(patched.size()), dir);
  } else {
    ok = binary ? loader.LoadBinaryFromFile(&model, &err, &warn, path) : loader.LoadASCIIFromFile(&model, &err, &warn, path);
  }
  if (!ok && !binary) {
    // A glTF 1.0 file tinygltf cannot parse (one without an asset, as 1.0 allowed): Assimp's.
    std::ifstream text(path, std::ios::binary);
    const nlohmann::json j = nlohmann::json::parse(text, nullptr, false);
    auto version_one = [](const nlohmann::json& v) {
      return v.is_number() ? v.get<double>() < 2 : v.is_string() && v.get<std::string>().rfind("1.", 0) == 0;
    };
    const bool one = j.is_object() && (!j.contains("asset") || !j["asset"].is_object() || !j["asset"].contains("version") ||
                                       version_one(j["asset"]["version"]));
    if (one && j.contains("meshes") && j["meshes"].is_object()) return load_assimp(path, side_files, not_kept);  // 1.0's are a map
  }
  if (!ok) throw std::runtime_error(path + ": not a readable glTF file: " + (err.empty() ? "unknown error" : err));
  if (!binary && model.asset.version.rfind("1.", 0) == 0) return load_assimp(path, side_files, not_kept);
  // Compressed geometry is decoded, meshopt's before Draco's (which reads a buffer view of its own).
  // KHR_mesh_quantization needs nothing more: the accessors say their component types, which are
  // read as such.
  decode_meshopt(model, path);
  decode_draco(model, path);

  std::vector<std::string> dropped;
  std::map<std::string, int> dropped_from_materials;
  Mesh out;
  std::vector<std::string> coat_normals;
  out.materials = materials_of(model, images, dropped_from_materials, coat_normals);
  dropped = broken_texture_references(model);
  for (const std::string& name : coat_normals)
    dropped.push_back("the clear coat's normal map of material '" + name +
                      "', which has no normal map of its own (its coat's needs the file's tangents, which are not kept)");
  // Custom properties (extras) of nodes that are neither objects of the mesh nor joints of its
  // skin (empties), which a Mesh has no place for; an object's are kept with it (below), a
  // joint's with the skin, a material's with it. (Told once the joints are known, below.)
  std::vector<int> extras_of_others;
  for (size_t k = 0; k < model.nodes.size(); ++k)
    if (model.nodes[k].extras.Type() != tinygltf::NULL_TYPE && model.nodes[k].mesh < 0) extras_of_others.push_back(static_cast<int>(k));
  // An image file a .gltf names that is not there: tinygltf reads past it with a warning.
  for (size_t i = 0; i < model.images.size(); ++i)
    if (const std::string& uri = model.images[i].uri; !uri.empty() && uri.rfind("data:", 0) != 0 && !images.count(static_cast<int>(i)))
      dropped.push_back("the image '" + uri + "', which is not beside the mesh");
  // Told as not kept: every extension used but those scaffold reads and those the materials that
  // have them all keep.
  std::set<std::string> kept_on_materials;
  for (const auto& m : out.materials) {
    for (const auto& [name, json] : m.gltf_extensions) kept_on_materials.insert(name);
    for (const Texture* t : m.textures())
      if (const char* extension = texture_extension(t->mime)) kept_on_materials.insert(extension);
  }
  for (const std::string& e : model.extensionsUsed)
    if (e != "KHR_mesh_quantization" && e != "KHR_texture_transform" && e != "KHR_draco_mesh_compression" &&
        e != "EXT_meshopt_compression" && e != "KHR_meshopt_compression" && (!kept_on_materials.count(e) || dropped_from_materials.count(e)))
      dropped.push_back(e == "KHR_lights_punctual" && !model.lights.empty() ? counted_names(model.lights.size(), "light", names_of(model.lights)) + " (extension " + e + ")" : "extension " + e +
                        (dropped_from_materials.count(e)
                             ? " on " + std::to_string(dropped_from_materials[e]) + " material" + (dropped_from_materials[e] == 1 ? "" : "s") +
                                   ", where it names a texture not kept (in a format glTF does not hold, or on a third set of texture coordinates)"
                             : ""));
  // World transforms of every node, from each scene root (all scenes' roots if none is default).
  std::vector<glm::mat4> world(model.nodes.size(), glm::mat4(1));
  std::vector<int> parent(model.nodes.size(), -1);
  for (size_t i = 0; i < model.nodes.size(); ++i)
    for (int c : model.nodes[i].children)
      if (c >= 0 && c < static_cast<int>(model.nodes.size())) parent[c] = static_cast<int>(i);
  std::vector<int> order;  // parents before children
  std::vector<bool> placed(model.nodes.size(), false);
  std::function<void(int, const glm::mat4&, int)> walk = [&](int n, const glm::mat4& up, int depth) {
    if (depth > 256 || placed[n]) throw std::runtime_error(path + ": node hierarchy has a cycle");
    placed[n] = true;
    world[n] = up * node_local(model.nodes[n]);
    order.push_back(n);
    for (int c : model.nodes[n].children) {
      if (c < 0 || c >= static_cast<int>(model.nodes.size()))
        throw std::runtime_error(path + ": node " + std::to_string(n) + " has child " + std::to_string(c) + ", which is not a node (the file has " +
                                 std::to_string(model.nodes.size()) + ")");
      walk(c, world[n], depth + 1);
    }
  };
  for (size_t i = 0; i < model.nodes.size(); ++i)
    if (parent[i] < 0) walk(static_cast<int>(i), glm::mat4(1), 0);
  // A node no root reaches is in a cycle, or below one (each node has one parent).
  if (std::find(placed.begin(), placed.end(), false) != placed.end()) throw std::runtime_error(path + ": node hierarchy has a cycle");

  out.source = path;
  out.copyright = model.asset.copyright;
  std::map<int, int> joint_of_node;  // glTF node -> our joint
  Skin skin;
  bool any_skin = false, any_colour = false, any_uv1 = false;
  std::map<int, std::vector<int>> shapes_of_node;  // a node whose mesh has morph targets -> each one's blend shape
  uint32_t component = 0;
  std::map<std::pair<int, std::map<std::string, int>>, size_t> vertex_ranges;  // (node, attributes) -> first vertex
  std::vector<uint8_t> mirrored;  // per vertex, whether the matrix that placed it mirrors (mirrored_winding)
  // An object's name: its node's, or its mesh's, or where both are unnamed, the nearest named node
  // above it that is no joint (gltfpack -kn keeps a DCC's named objects as nodes, each over an
  // unnamed node of its mesh).
  std::set<int> joint_nodes;
  for (const auto& s : model.skins) joint_nodes.insert(s.joints.begin(), s.joints.end());
  auto object_name = [&](int n) {
    if (!model.nodes[n].name.empty() || !model.meshes[model.nodes[n].mesh].name.empty())
      return model.nodes[n].name.empty() ? model.meshes[model.nodes[n].mesh].name : model.nodes[n].name;
    for (int p = parent[n]; p >= 0; p = parent[p])
      if (!model.nodes[p].name.empty() && !joint_nodes.count(p)) return model.nodes[p].name;
    return std::string();
  };

  // An object's custom properties as JSON, scaffold's own keys aside (a mesh's blend shape names,
  // read as such, and its part list, Segment's to make again); "" for none.
  auto object_extras = [](const tinygltf::Value& extras) {
    if (extras.Type() == tinygltf::NULL_TYPE) return std::string();
    nlohmann::json j = to_json(extras);
    if (j.is_object()) j.erase("targetNames"), j.erase("parts");
    return j.is_object() && j.empty() ? std::string() : j.dump();
  };
  // The objects of the file's scene (its default, else its first), which is what viewers show:
  // Blender 3.4's exporter writes every scene of a .blend. A scene that reaches no mesh (an
  // exporter's empty one) shows nothing, and then every object is read, as before scenes were.
  std::vector<uint8_t> shown(model.nodes.size(), 1);
  if (!model.scenes.empty()) {
    const int chosen = model.defaultScene >= 0 && model.defaultScene < static_cast<int>(model.scenes.size()) ? model.defaultScene : 0;
    std::vector<uint8_t> reached(model.nodes.size(), 0);
    std::function<void(int)> reach = [&](int n) {
      if (n < 0 || n >= static_cast<int>(model.nodes.size()) || reached[n]) return;
      reached[n] = 1;
      for (int c : model.nodes[n].children) reach(c);
    };
    for (int root : model.scenes[chosen].nodes) reach(root);
    std::vector<std::string> elsewhere;
    bool any_shown = false;
    for (size_t n = 0; n < model.nodes.size(); ++n) {
      if (model.nodes[n].mesh < 0) continue;
      if (reached[n]) any_shown = true;
      else elsewhere.push_back(model.nodes[n].name);
    }
    if (any_shown && !elsewhere.empty()) {
      shown = reached;
      const std::string scene = model.scenes[chosen].name.empty() ? std::to_string(chosen) : "'" + model.scenes[chosen].name + "'";
      dropped.push_back(counted_names(elsewhere.size(), "object", elsewhere, 4) + " outside the file's scene " + scene +
                        " (in another scene, or in none), which viewers do not show");
    }
  }
  bool any_more = false;      // a vertex had more than four skin weights
  bool beyond_eight = false;  // one had more than eight, of which it keeps eight
  for (int n : order) {
    const auto& node = model.nodes[n];
    if (node.mesh < 0 || !shown[n]) continue;
    if (node.mesh >= static_cast<int>(model.meshes.size())) throw std::runtime_error(path + ": node refers to a missing mesh");
    const tinygltf::Skin* gskin = node.skin >= 0 && node.skin < static_cast<int>(model.skins.size()) ? &model.skins[node.skin] : nullptr;
    std::vector<glm::mat4> skin_mats;  // joint world * inverse bind
    std::vector<int> local_to_joint;
    if (gskin) {
      any_skin = true;
      std::vector<glm::mat4> ibm(gskin->joints.size(), glm::mat4(1));
      if (gskin->inverseBindMatrices >= 0) {
        AccessorReader r(model, gskin->inverseBindMatrices, path, "inverseBindMatrices", 16);
        for (size_t j = 0; j < ibm.size() && j < r.count(); ++j)
          for (int k = 0; k < 16; ++k) ibm[j][k / 4][k % 4] = static_cast<float>(r.get(j, k));
      }
      for (size_t j = 0; j < gskin->joints.size(); ++j) {
        const int jn = gskin->joints[j];
        if (jn < 0 || jn >= static_cast<int>(model.nodes.size())) throw std::runtime_error(path + ": skin joint out of range");
        skin_mats.push_back(world[jn] * ibm[j]);
        auto [it, fresh] = joint_of_node.emplace(jn, static_cast<int>(skin.joint_names.size()));
        if (fresh) {
          skin.joint_names.push_back(model.nodes[jn].name.empty() ? "joint_" + std::to_string(jn) : model.nodes[jn].name);
          skin.rest_world.push_back(world[jn]);
          skin.parents.push_back(-1);
        }
        local_to_joint.push_back(it->second);
      }
    }
    for (const auto& prim : model.meshes[node.mesh].primitives) {
      const bool strip = prim.mode == TINYGLTF_MODE_TRIANGLE_STRIP, fan = prim.mode == TINYGLTF_MODE_TRIANGLE_FAN;
      if (prim.mode != TINYGLTF_MODE_TRIANGLES && prim.mode != -1 && !strip && !fan) {  // points and lines carry no surface
        dropped.push_back("primitives of points or lines");
        continue;
      }
      // TANGENTs are made again by readers for the reshaped surface (mesh-io.md); `_PART` is
      // Segment's to make.
      for (const auto& [attribute, accessor] : prim.attributes)
        if (attribute != "POSITION" && attribute != "NORMAL" && attribute != "TEXCOORD_0" && attribute != "TEXCOORD_1" && attribute != "COLOR_0" &&
            attribute.rfind("JOINTS_", 0) != 0 && attribute.rfind("WEIGHTS_", 0) != 0 && attribute != "TANGENT" && attribute != "_PART")
          dropped.push_back(attribute == "TEXCOORD_2" ? "a third set of texture coordinates (TEXCOORD_2)"
                            : attribute == "COLOR_1"  ? "a second set of vertex colours (COLOR_1)"
                                                      : "vertex attribute " + attribute);
      auto pos_it = prim.attributes.find("POSITION");
      if (pos_it == prim.attributes.end()) throw std::runtime_error(path + ": a primitive has no POSITION");
      AccessorReader pos(model, pos_it->second, path, "POSITION", 3);
      // Primitives of one node that share their vertex attributes and morph targets (one per
      // material, as scaffold writes them) share their vertices.
      std::map<std::string, int> shared = prim.attributes;
      for (size_t k = 0; k < prim.targets.size(); ++k)
        for (const auto& [what, accessor] : prim.targets[k]) shared["target " + std::to_string(k) + " " + what] = accessor;
      auto [range, fresh_range] = vertex_ranges.emplace(std::make_pair(n, shared), out.positions.size());
      const size_t base = range->second, count = pos.count();
      std::unique_ptr<AccessorReader> nrm, uv, uv1, col;
      std::vector<std::unique_ptr<AccessorReader>> jts, wts;  // JOINTS_0, JOINTS_1, ... and their WEIGHTS_
      if (auto it = prim.attributes.find("NORMAL"); it != prim.attributes.end()) nrm = std::make_unique<AccessorReader>(model, it->second, path, "NORMAL", 3);
      if (auto it = prim.attributes.find("TEXCOORD_0"); it != prim.attributes.end()) uv = std::make_unique<AccessorReader>(model, it->second, path, "TEXCOORD_0", 2);
      if (auto it = prim.attributes.find("TEXCOORD_1"); it != prim.attributes.end()) {
        uv1 = std::make_unique<AccessorReader>(model, it->second, path, "TEXCOORD_1", 2);
        any_uv1 = true;
      }
      if (auto it = prim.attributes.find("COLOR_0"); it != prim.attributes.end()) {
        col = std::make_unique<AccessorReader>(model, it->second, path, "COLOR_0");
        if (col->components() != 3 && col->components() != 4) throw std::runtime_error(path + ": COLOR_0 is neither VEC3 nor VEC4");
        any_colour = true;
      }
      // Every set of skin weights (a rig of eight influences a vertex has two, JOINTS_1 and
      // WEIGHTS_1 beside the first), of which each vertex keeps its eight strongest.
      for (int set = 0; gskin; ++set) {
        const std::string joints = "JOINTS_" + std::to_string(set), weights = "WEIGHTS_" + std::to_string(set);
        auto j = prim.attributes.find(joints), w = prim.attributes.find(weights);
        if (j == prim.attributes.end() || w == prim.attributes.end()) break;
        jts.push_back(std::make_unique<AccessorReader>(model, j->second, path, joints.c_str(), 4));
        wts.push_back(std::make_unique<AccessorReader>(model, w->second, path, weights.c_str(), 4));
      }
      for (auto* r : {nrm.get(), uv.get(), uv1.get(), col.get()})
        if (r && r->count() != count) throw std::runtime_error(path + ": vertex attributes disagree in length");
      for (size_t set = 0; set < jts.size(); ++set)
        if (jts[set]->count() != count || wts[set]->count() != count) throw std::runtime_error(path + ": vertex attributes disagree in length");
      std::vector<std::pair<float, size_t>> influences;  // a vertex's (weight, joint of the glTF skin)
      std::vector<glm::mat4> placed;  // per vertex, its matrix, for its blend shapes' offsets
      for (size_t i = 0; fresh_range && i < count; ++i) {
        glm::vec4 p(pos.get(i, 0), pos.get(i, 1), pos.get(i, 2), 1);
        glm::vec4 nv = nrm ? glm::vec4(nrm->get(i, 0), nrm->get(i, 1), nrm->get(i, 2), 0) : glm::vec4(0);
        glm::mat4 m = world[n];
        glm::u16vec4 jv(0), mj(0);
        glm::vec4 wv(0), mw(0);
        if (!jts.empty()) {
          influences.clear();
          for (size_t set = 0; set < jts.size(); ++set)
            for (int k = 0; k < 4; ++k) {
              const float w = static_cast<float>(wts[set]->get(i, k));
              const double joint = jts[set]->get(i, k);  // checked before it is cast: a negative one would be undefined
              if (!(w > 0)) continue;
              if (!(joint >= 0 && joint < static_cast<double>(skin_mats.size())))
                throw std::runtime_error(path + ": vertex " + std::to_string(i) + " is bound to a joint that does not exist");
              influences.emplace_back(w, static_cast<size_t>(joint));
            }
          // The eight strongest, the four strongest first, in the order the file gives them where
          // it gives four or fewer.
          if (influences.size() > 4) {
            std::stable_sort(influences.begin(), influences.end(), [](const auto& a, const auto& b) { return a.first > b.first; });
            if (influences.size() > 8) influences.resize(8), beyond_eight = true;
            any_more = true;
          }
          m = glm::mat4(0);
          float total = 0, four = 0;
          for (size_t k = 0; k < influences.size(); ++k) {
            const auto [w, lj] = influences[k];
            m += w * skin_mats[lj];
            total += w;
            (k < 4 ? jv[k] : mj[k - 4]) = static_cast<uint16_t>(local_to_joint[lj]);
            (k < 4 ? wv[k] : mw[k - 4]) = w;
            if (k < 4) four += w;
          }
          if (total <= 0) m = world[n], wv = glm::vec4(0), mw = glm::vec4(0);
          else m /= total, wv /= four, mw /= total;
        }
        out.positions.push_back(glm::vec3(m * p));
        mirrored.push_back(glm::determinant(glm::mat3(m)) < 0);
        if (!prim.targets.empty()) placed.push_back(m);
        out.normals.push_back(glm::vec3(glm::transpose(glm::inverse(m)) * nv));
        out.uvs.push_back(uv ? glm::vec2(uv->get(i, 0), uv->get(i, 1)) : glm::vec2(0));
        out.uvs1.push_back(uv1 ? glm::vec2(uv1->get(i, 0), uv1->get(i, 1)) : glm::vec2(0));
        // A primitive without colours beside one with them: white, which leaves its material's.
        out.colors.push_back(col ? glm::vec4(col->get(i, 0), col->get(i, 1), col->get(i, 2), col->components() == 4 ? col->get(i, 3) : 1)
                                 : glm::vec4(1));
        out.components.push_back(component);
        skin.joints.push_back(jv);
        skin.weights.push_back(wv);
        skin.more_joints.push_back(mj);
        skin.more_weights.push_back(mw);
      }
      {
        std::optional<AccessorReader> idx;
        if (prim.indices >= 0) {
          idx.emplace(model, prim.indices, path, "indices", 1);
          // As the specification has them: unsigned integers (a signed byte's -128, cast to an
          // index, was undefined; found by fuzzing).
          const int type = model.accessors[prim.indices].componentType;
          if (type != TINYGLTF_COMPONENT_TYPE_UNSIGNED_BYTE && type != TINYGLTF_COMPONENT_TYPE_UNSIGNED_SHORT &&
              type != TINYGLTF_COMPONENT_TYPE_UNSIGNED_INT)
            throw std::runtime_error(path + ": mesh '" + model.meshes[node.mesh].name + "' has indices that are not unsigned integers");
        }
        const size_t corners = idx ? idx->count() : count;
        auto corner = [&](size_t i) -> uint32_t {
          const uint32_t v = idx ? static_cast<uint32_t>(idx->get(i, 0)) : static_cast<uint32_t>(i);
          if (v >= count) throw std::runtime_error(path + ": index out of range in mesh '" + model.meshes[node.mesh].name + "'");
          return v;
        };
        // A strip's or a fan's triangles as glTF winds them; a strip's joins (a corner repeated)
        // make none.
        if (strip || fan) {
          for (size_t i = 0; i + 2 < corners; ++i) {
            const glm::uvec3 t = fan ? glm::uvec3(corner(i + 1), corner(i + 2), corner(0))
                                     : glm::uvec3(corner(i), corner(i + 1 + i % 2), corner(i + 2 - i % 2));
            if (t.x != t.y && t.y != t.z && t.x != t.z) out.triangles.push_back(mirrored_winding(t, mirrored[base + t.x]) + glm::uvec3(base));
          }
        } else {
          for (size_t i = 0; i + 2 < corners; i += 3) {
            const glm::uvec3 t(corner(i), corner(i + 1), corner(i + 2));
            out.triangles.push_back(mirrored_winding(t, mirrored[base + t.x]) + glm::uvec3(base));
          }
        }
      }
      out.triangle_materials.resize(out.triangles.size(), prim.material >= 0 && prim.material < static_cast<int>(out.materials.size()) ? prim.material : -1);
      if (fresh_range && !prim.targets.empty()) shapes_of_node[n] = read_targets(model, node.mesh, prim, path, placed, base, out.morphs);
      if (fresh_range) {
        out.component_names.push_back(object_name(n));
        out.component_extras.push_back({object_extras(node.extras), object_extras(model.meshes[node.mesh].extras)});
        ++component;
      }
    }
  }
  if (std::all_of(out.component_extras.begin(), out.component_extras.end(), [](const auto& e) { return e.node.empty() && e.mesh.empty(); }))
    out.component_extras.clear();
  if (beyond_eight)
    dropped.push_back("skin weights beyond eight a vertex (JOINTS_2, WEIGHTS_2 and on): each vertex keeps its eight strongest, their sum made one again");
  if (!any_more) skin.more_joints.clear(), skin.more_weights.clear();
  if (any_skin) {
    // A node above a joint, or between two, that an animation moves is a joint too, and so is
    // every node between it and the joint: it moves the joints below it (a game rig's root, above
    // the skin's joints, carrying the character's travel; an armature's object keyed by Blender).
    std::set<int> animated;
    for (const auto& ga : model.animations)
      for (const auto& ch : ga.channels)
        if (ch.target_path != "weights" && ch.target_node >= 0 && ch.target_node < static_cast<int>(model.nodes.size()) &&
            !holds_still(model, ga, ch))
          animated.insert(ch.target_node);
    std::vector<int> above;
    for (const auto& [node, joint] : std::map<int, int>(joint_of_node)) {
      above.clear();
      size_t moved = 0;
      for (int p = parent[node]; p >= 0 && !joint_of_node.count(p); p = parent[p]) {
        above.push_back(p);
        if (animated.count(p)) moved = above.size();
      }
      for (size_t k = 0; k < moved; ++k)
        if (joint_of_node.emplace(above[k], static_cast<int>(skin.joint_names.size())).second) {
          const int n = above[k];
          skin.joint_names.push_back(model.nodes[n].name.empty() ? "joint_" + std::to_string(n) : model.nodes[n].name);
          skin.rest_world.push_back(world[n]);
          skin.parents.push_back(-1);
        }
    }
    for (auto [node, joint] : joint_of_node)
      for (int p = parent[node]; p >= 0; p = parent[p])
        if (auto it = joint_of_node.find(p); it != joint_of_node.end()) {
          skin.parents[joint] = it->second;
          break;
        }
    skin.joint_extras.assign(skin.joint_count(), "");
    for (auto [node, joint] : joint_of_node)
      if (model.nodes[node].extras.Type() != tinygltf::NULL_TYPE) skin.joint_extras[joint] = to_json(model.nodes[node].extras).dump();
    if (std::all_of(skin.joint_extras.begin(), skin.joint_extras.end(), [](const std::string& e) { return e.empty(); })) skin.joint_extras.clear();
    out.skin = std::move(skin);
  }
  const size_t other_extras = std::count_if(extras_of_others.begin(), extras_of_others.end(), [&](int k) { return !joint_of_node.count(k); });
  if (other_extras)
    dropped.push_back("custom properties (glTF extras) of " + std::to_string(other_extras) +
                      (other_extras == 1 ? " node that holds no mesh and is no joint (an empty)" : " nodes that hold no mesh and are no joint (empties)"));
  if (!model.cameras.empty()) dropped.push_back(counted_names(model.cameras.size(), "camera", names_of(model.cameras)));
  static const Skin no_skin;
  out.animations = read_animations(model, joint_of_node, parent, world, path, out.skin ? *out.skin : no_skin, shapes_of_node, out.morphs, dropped);
  if (not_kept) not_kept->insert(not_kept->end(), dropped.begin(), dropped.end());
  if (!any_colour) out.colors.clear();
  if (!any_uv1) out.uvs1.clear();
  for (auto& t : out.morphs) {  // zero for the vertices of the primitives that do not have it
    t.positions.resize(out.positions.size(), glm::vec3(0));
    if (!t.normals.empty()) t.normals.resize(out.positions.size(), glm::vec3(0));
  }
  // Missing (zero) normals are recomputed by load_mesh, for every format alike.
  return out;
}

namespace {

// Builds the binary buffer and its views and accessors as it goes.
class GltfBuilder {
 public:
  explicit GltfBuilder(tinygltf::Model& m) : m_(m) {
    m_.buffers.emplace_back();
  }
  // `stride` > sizeof(T) pads each element: glTF wants every vertex attribute element aligned
  // to 4 bytes, so a scalar unsigned short (`_PART`) takes 4.
  template <class T>
  int add(const std::vector<T>& data, int component_type, int type, int target, bool minmax = false, size_t stride = sizeof(T)) {
    const auto* bytes = reinterpret_cast<const char*>(data.data());
    std::string packed;
    if (stride == sizeof(T)) {
      packed.assign(bytes, data.size() * sizeof(T));
    } else {
      packed.reserve(data.size() * stride);
      for (size_t i = 0; i < data.size(); ++i) packed.append(bytes + i * sizeof(T), sizeof(T)).append(stride - sizeof(T), '\0');
    }
    const int view = add_bytes(packed, target, stride != sizeof(T) ? stride : 0);
    tinygltf::Accessor acc;
    acc.bufferView = view;
    acc.componentType = component_type;
    acc.type = type;
    acc.count = data.size();
    if (minmax && !data.empty()) {
      const int n = tinygltf::GetNumComponentsInType(type);
      acc.minValues.assign(n, 1e300);
      acc.maxValues.assign(n, -1e300);
      for (const auto& v : data)
        for (int k = 0; k < n; ++k) {
          const double x = reinterpret_cast<const float*>(&v)[k];
          acc.minValues[k] = std::min(acc.minValues[k], x);
          acc.maxValues[k] = std::max(acc.maxValues[k], x);
        }
    }
    m_.accessors.push_back(acc);
    return static_cast<int>(m_.accessors.size()) - 1;
  }
  // A buffer view of `bytes`, 4-byte aligned in the buffer; `target` and `stride` 0: none (an
  // image's).
  int add_bytes(const std::string& bytes, int target = 0, size_t stride = 0) {
    auto& buf = m_.buffers[0].data;
    while (buf.size() % 4) buf.push_back(0);
    tinygltf::BufferView view;
    view.buffer = 0;
    view.byteOffset = buf.size();
    view.byteLength = bytes.size();
    if (target) view.target = target;
    if (stride) view.byteStride = stride;
    buf.insert(buf.end(), bytes.begin(), bytes.end());
    m_.bufferViews.push_back(view);
    return static_cast<int>(m_.bufferViews.size()) - 1;
  }

 private:
  tinygltf::Model& m_;
};

// What a file's textures are written as so far: each image, by its bytes, embedded once however
// many materials use it; each texture, by its image and sampler; each sampler, by its settings.
struct TextureTable {
  std::map<std::string_view, int> images;
  std::map<std::array<int, 4>, int> samplers;
  std::map<std::pair<int, int>, int> textures;
};

// A texture for a material: its image, its sampler where it is not sampled by default, and the
// glTF texture of the two.
int add_texture(const Texture& t, tinygltf::Model& model, GltfBuilder& b, TextureTable& done) {
  auto [image_at, fresh_image] = done.images.emplace(t.bytes, static_cast<int>(model.images.size()));
  if (fresh_image) {
    tinygltf::Image image;
    image.bufferView = b.add_bytes(t.bytes);
    image.mimeType = t.mime;
    model.images.push_back(image);
  }
  int sampler = -1;
  if (!t.sampled_by_default()) {
    auto [at, fresh] = done.samplers.emplace(std::array<int, 4>{t.mag_filter, t.min_filter, t.wrap_s, t.wrap_t}, static_cast<int>(model.samplers.size()));
    if (fresh) {
      tinygltf::Sampler s;  // 0: unsaid (the filters the reader's, the wrapping REPEAT)
      s.magFilter = t.mag_filter ? t.mag_filter : -1;
      s.minFilter = t.min_filter ? t.min_filter : -1;
      s.wrapS = t.wrap_s ? t.wrap_s : 10497;
      s.wrapT = t.wrap_t ? t.wrap_t : 10497;
      model.samplers.push_back(s);
    }
    sampler = at->second;
  }
  auto [it, fresh] = done.textures.emplace(std::make_pair(image_at->second, sampler), static_cast<int>(model.textures.size()));
  if (fresh) {
    tinygltf::Texture texture;
    texture.sampler = sampler;
    if (const char* extension = texture_extension(t.mime)) {  // with no fallback: a reader needs it
      tinygltf::Value::Object source{{"source", tinygltf::Value(image_at->second)}};
      texture.extensions[extension] = tinygltf::Value(source);
      for (auto* list : {&model.extensionsUsed, &model.extensionsRequired})
        if (std::find(list->begin(), list->end(), extension) == list->end()) list->push_back(extension);
    } else {
      texture.source = image_at->second;
    }
    model.textures.push_back(texture);
  }
  return it->second;
}

// A material written, as materials_of reads it. One from another format is not metallic (glTF's
// default is fully metallic; what comes from a diffuse colour is not) and fully rough.
tinygltf::Material gltf_material(const Material& m, tinygltf::Model& model, GltfBuilder& b, TextureTable& textures) {
  tinygltf::Material g;
  g.name = m.name;
  auto& pbr = g.pbrMetallicRoughness;
  pbr.baseColorFactor = {m.base_color.r, m.base_color.g, m.base_color.b, m.base_color.a};
  pbr.metallicFactor = m.metallic;
  pbr.roughnessFactor = m.roughness;
  g.alphaMode = m.alpha_mode;
  if (g.alphaMode == "MASK") g.alphaCutoff = m.alpha_cutoff;
  g.doubleSided = m.double_sided;
  g.emissiveFactor = {m.emissive_factor.r, m.emissive_factor.g, m.emissive_factor.b};
  // A texture's index, and its placement (KHR_texture_transform) if it has one.
  auto use = [&](const Texture& t, auto& info) {
    if (t.bytes.empty()) return;
    info.index = add_texture(t, model, b, textures);
    info.texCoord = t.uv_set;
    tinygltf::ExtensionMap& extensions = info.extensions;
    if (!t.transformed()) return;
    tinygltf::Value::Object placed;
    placed["offset"] = tinygltf::Value(tinygltf::Value::Array{tinygltf::Value(t.offset.x), tinygltf::Value(t.offset.y)});
    placed["scale"] = tinygltf::Value(tinygltf::Value::Array{tinygltf::Value(t.scale.x), tinygltf::Value(t.scale.y)});
    placed["rotation"] = tinygltf::Value(static_cast<double>(t.rotation));
    extensions["KHR_texture_transform"] = tinygltf::Value(placed);
    if (std::find(model.extensionsUsed.begin(), model.extensionsUsed.end(), "KHR_texture_transform") == model.extensionsUsed.end())
      model.extensionsUsed.push_back("KHR_texture_transform");
  };
  use(m.base_texture, pbr.baseColorTexture);
  use(m.metallic_roughness, pbr.metallicRoughnessTexture);
  use(m.normal, g.normalTexture);
  if (!m.normal.bytes.empty()) g.normalTexture.scale = m.normal_scale;
  use(m.occlusion, g.occlusionTexture);
  if (!m.occlusion.bytes.empty()) g.occlusionTexture.strength = m.occlusion_strength;
  use(m.emissive, g.emissiveTexture);
  for (const auto& [name, json] : m.gltf_extensions) {  // kept as they came, from a glTF
    nlohmann::json j = nlohmann::json::parse(json, nullptr, false);
    // Each texture it names, written with the others, and named by its index in this file. One a
    // load left out (on texture coordinates the mesh does not have) is left out here too, its
    // reference with it.
    bool left_out = false;
    for_each_texture_reference(j, [&](nlohmann::json& info) {
      const auto k = info["index"].get<int64_t>();
      if (k < 0 || static_cast<uint64_t>(k) >= m.extension_textures.size() || m.extension_textures[k].bytes.empty()) {
        info = nullptr, left_out = true;
        return;
      }
      const Texture& t = m.extension_textures[k];
      info["index"] = add_texture(t, model, b, textures);
      // Its set of texture coordinates as the load found it (a set 1 the mesh lacks read as 0).
      if (t.uv_set == 1 || (info.contains("texCoord") && info["texCoord"] != 0)) info["texCoord"] = t.uv_set;
      if (info.contains("extensions") && info["extensions"].contains("KHR_texture_transform") &&
          std::find(model.extensionsUsed.begin(), model.extensionsUsed.end(), "KHR_texture_transform") == model.extensionsUsed.end())
        model.extensionsUsed.push_back("KHR_texture_transform");
    });
    if (left_out && j.is_object())
      for (auto it = j.begin(); it != j.end();) it = it->is_null() ? j.erase(it) : std::next(it);
    g.extensions[name] = to_value(j);
    if (std::find(model.extensionsUsed.begin(), model.extensionsUsed.end(), name) == model.extensionsUsed.end())
      model.extensionsUsed.push_back(name);
  }
  if (!m.gltf_extras.empty()) g.extras = to_value(nlohmann::json::parse(m.gltf_extras, nullptr, false));
  return g;
}

void set_trs(tinygltf::Node& node, const glm::mat4& local) {
  glm::vec3 scale, translation, skew;
  glm::vec4 perspective;
  glm::quat rotation;
  if (glm::decompose(local, scale, rotation, translation, skew, perspective)) {
    const glm::mat4 back = glm::translate(glm::mat4(1), translation) * glm::mat4_cast(rotation) * glm::scale(glm::mat4(1), scale);
    float err = 0;
    for (int c = 0; c < 4; ++c)
      for (int r = 0; r < 4; ++r) err = std::max(err, std::abs(back[c][r] - local[c][r]));
    if (err < 1e-4f * std::max(1.0f, glm::length(translation))) {
      rotation = glm::normalize(rotation);
      if (glm::distance(translation, glm::vec3(0)) > 0) node.translation = {translation.x, translation.y, translation.z};
      if (std::abs(rotation.w - 1) > 1e-7f) node.rotation = {rotation.x, rotation.y, rotation.z, rotation.w};
      if (glm::distance(scale, glm::vec3(1)) > 1e-6f) node.scale = {scale.x, scale.y, scale.z};
      return;
    }
  }
  // Sheared: glTF allows a matrix only if it decomposes, so keep the closest TRS.
  node.translation = {local[3][0], local[3][1], local[3][2]};
}

// The mesh's animations: a channel per animated property of a joint (node `joint_base` + joint)
// and, per node of `weighed` (a node and the blend shapes its mesh holds), one for the weights of
// its blend shapes; keys at strictly increasing times, as glTF requires (a key at the time of the
// one before it is left out).
// A root joint's translations and scales are divided by `joint_scale` (common_joint_scale), which
// the node above the joints holds instead.
void write_animations(const Mesh& mesh, int joint_base, float joint_scale, const std::vector<std::pair<int, std::vector<uint32_t>>>& weighed,
                      GltfBuilder& b, tinygltf::Model& model) {
  for (const Animation& anim : mesh.animations) {
    tinygltf::Animation ga;
    ga.name = anim.name;
    // `values`: `width` per key.
    auto channel = [&](int node, const char* path, bool step, const std::vector<float>& times, const auto& values, int type, size_t width) {
      std::vector<float> in;
      std::remove_cvref_t<decltype(values)> out;
      for (size_t k = 0; k < times.size(); ++k)
        if (in.empty() || times[k] > in.back()) {
          in.push_back(times[k]);
          out.insert(out.end(), values.begin() + k * width, values.begin() + (k + 1) * width);
        }
      if (in.empty()) return;
      tinygltf::AnimationSampler sampler;
      sampler.input = b.add(in, TINYGLTF_COMPONENT_TYPE_FLOAT, TINYGLTF_TYPE_SCALAR, 0, true);
      sampler.output = b.add(out, TINYGLTF_COMPONENT_TYPE_FLOAT, type, 0);
      sampler.interpolation = step ? "STEP" : "LINEAR";
      tinygltf::AnimationChannel c;
      c.sampler = static_cast<int>(ga.samplers.size());
      c.target_node = node;
      c.target_path = path;
      ga.samplers.push_back(sampler);
      ga.channels.push_back(c);
    };
    for (const JointTrack& t : anim.tracks) {
      const int node = joint_base + static_cast<int>(t.joint);
      std::vector<glm::vec4> unit = t.rotations;  // the validator wants unit quaternions
      for (auto& q : unit) q = glm::normalize(q);
      const bool root = mesh.skin && t.joint < mesh.skin->parents.size() && mesh.skin->parents[t.joint] < 0 && joint_scale != 1;
      auto unscaled = [&](std::vector<glm::vec3> v) {
        if (root)
          for (auto& x : v) x /= joint_scale;
        return v;
      };
      channel(node, "translation", t.step, t.translation_times, unscaled(t.translations), TINYGLTF_TYPE_VEC3, 1);
      channel(node, "rotation", t.step, t.rotation_times, unit, TINYGLTF_TYPE_VEC4, 1);
      channel(node, "scale", t.step, t.scale_times, unscaled(t.scales), TINYGLTF_TYPE_VEC3, 1);
    }
    const size_t S = mesh.morphs.size();
    if (anim.weights.values.size() == anim.weights.times.size() * S)
      for (const auto& [node, shapes] : weighed) {
        std::vector<float> values;  // its shapes' weights, key by key
        values.reserve(anim.weights.times.size() * shapes.size());
        for (size_t k = 0; k < anim.weights.times.size(); ++k)
          for (uint32_t q : shapes) values.push_back(anim.weights.values[k * S + q]);
        channel(node, "weights", anim.weights.step, anim.weights.times, values, TINYGLTF_TYPE_SCALAR, shapes.size());
      }
    if (!ga.channels.empty()) model.animations.push_back(std::move(ga));
  }
}

// `data` at `vertices`, in their order.
template <class T>
std::vector<T> picked(const std::vector<T>& data, const std::vector<uint32_t>& vertices) {
  std::vector<T> out;
  out.reserve(vertices.size());
  for (uint32_t v : vertices) out.push_back(data[v]);
  return out;
}

}  // namespace

std::string write_gltf(const Mesh& mesh, const Parts* parts, bool binary, const std::string& name) {
  tinygltf::Model model;
  model.asset.version = "2.0";
  model.asset.generator = "scaffold " SCAFFOLD_VERSION;
  model.asset.copyright = mesh.copyright;
  GltfBuilder b(model);
  const size_t n = mesh.vertex_count();
  if (parts && parts->labels.size() != n)
    throw std::runtime_error("parts do not fit the mesh: " + std::to_string(parts->labels.size()) + " labels for " + std::to_string(n) +
                             " vertices");
  std::vector<glm::vec3> normals = mesh.normals;
  if (normals.size() != n) {
    Mesh tmp;
    tmp.positions = mesh.positions;
    tmp.triangles = mesh.triangles;
    compute_normals(tmp);
    normals = tmp.normals;
  }
  for (auto& nv : normals) {  // the validator wants unit normals
    const float l = glm::length(nv);
    nv = l > 1e-12f && std::isfinite(l) ? nv / l : glm::vec3(0, 1, 0);
  }
  const bool skinned = mesh.skin && mesh.skin->joint_count() > 0;
  // The joints' common scale at rest moves to the node above them; the vertices and blend shapes
  // are written in the joints' space without it.
  const float joint_scale = skinned ? static_cast<float>(common_joint_scale(*mesh.skin)) : 1.0f;
  auto in_joint_space = [&](std::vector<glm::vec3> v) {
    if (joint_scale != 1)
      for (auto& x : v) x /= joint_scale;
    return v;
  };
  std::vector<glm::u16vec4> joints, joints1;  // JOINTS_0, and JOINTS_1 for a rig of eight influences
  std::vector<glm::vec4> weights, weights1;
  if (skinned) {
    const Skin& s = *mesh.skin;
    // glTF requires weights that sum to 1 and no joint named twice with a weight; a vertex the
    // skin left unbound goes to the first root joint, which at rest is the identity.
    int first_root = 0;
    for (size_t j = 0; j < s.joint_count(); ++j)
      if (s.parents[j] < 0) { first_root = static_cast<int>(j); break; }
    const bool eight = s.eight();
    joints.resize(s.joints.size());
    weights.resize(s.weights.size());
    if (eight) joints1.resize(s.joints.size()), weights1.resize(s.weights.size());
    std::array<uint16_t, 8> j;
    std::array<float, 8> w;
    for (size_t v = 0; v < s.joints.size(); ++v) {
      int k = 0;
      auto add = [&](uint16_t joint, float weight) {
        if (!(weight > 0)) return;
        int found = -1;
        for (int q = 0; q < k; ++q) if (j[q] == joint) found = q;
        if (found >= 0) w[found] += weight;
        else j[k] = joint, w[k] = weight, ++k;
      };
      const float share = s.four_share(v);
      for (int i = 0; i < 4; ++i) add(s.joints[v][i], s.weights[v][i] * share);
      if (eight)
        for (int i = 0; i < 4; ++i) add(s.more_joints[v][i], s.more_weights[v][i]);
      float total = 0;
      for (int q = 0; q < k; ++q) total += w[q];
      if (total <= 0) j[0] = static_cast<uint16_t>(first_root), w[0] = 1, k = 1, total = 1;
      for (int q = k; q < 8; ++q) j[q] = 0, w[q] = 0;
      for (int q = 0; q < 8; ++q) w[q] /= total;
      // Renormalise in float so the sum is as close to 1 as float allows.
      float rest = 0;
      for (int q = 1; q < 8; ++q) rest += w[q];
      w[0] = 1.0f - rest;
      joints[v] = glm::u16vec4(j[0], j[1], j[2], j[3]);
      weights[v] = glm::vec4(w[0], w[1], w[2], w[3]);
      if (eight) joints1[v] = glm::u16vec4(j[4], j[5], j[6], j[7]), weights1[v] = glm::vec4(w[4], w[5], w[6], w[7]);
    }
  }

  // The file's objects, a node and a mesh each (a body, its eyes, the axe it holds, for an engine
  // to take apart), or the whole as one.
  std::vector<MeshObject> objects = mesh_objects(mesh, name);
  const bool whole = objects.empty();
  if (whole) {
    MeshObject all{name, std::vector<uint32_t>(mesh.triangles.size()), std::vector<uint32_t>(n)};
    std::iota(all.triangles.begin(), all.triangles.end(), 0u);
    std::iota(all.vertices.begin(), all.vertices.end(), 0u);
    objects.push_back(std::move(all));
  }
  const int G = static_cast<int>(objects.size());
  // Nodes: each object's (under one named after the file, if there are several and no skin: glTF
  // ignores a skinned mesh's parents, and its validator warns of them), then a common skeleton
  // root (glTF wants one) and the joints.
  const bool parent = !whole && !skinned;
  const int first_object = parent ? 1 : 0, root_node = first_object + G, joint_base = root_node + 1;
  model.nodes.resize(first_object + G);
  if (parent) {
    model.nodes[0].name = name;
    for (int g = 0; g < G; ++g) model.nodes[0].children.push_back(first_object + g);
  }
  std::vector<std::pair<int, std::vector<uint32_t>>> weighed;  // per node with blend shapes, which
  // The materials the triangles use, in the mesh's order, whichever object uses them first.
  std::map<int, int> written;                // our material -> the glTF's
  TextureTable textures;
  for (int32_t k : mesh.triangle_materials)
    if (k >= 0) written.emplace(k, -1);
  for (auto& [k, at] : written) at = static_cast<int>(model.materials.size()), model.materials.push_back(gltf_material(mesh.materials[k], model, b, textures));
  std::vector<uint32_t> local(n, UINT32_MAX);
  for (int g = 0; g < G; ++g) {
    const MeshObject& o = objects[g];
    const std::vector<uint32_t>& vs = o.vertices;
    for (uint32_t k = 0; k < vs.size(); ++k) local[vs[k]] = k;
    tinygltf::Primitive prim;
    prim.mode = TINYGLTF_MODE_TRIANGLES;
    prim.attributes["POSITION"] = b.add(in_joint_space(picked(mesh.positions, vs)), TINYGLTF_COMPONENT_TYPE_FLOAT, TINYGLTF_TYPE_VEC3, TINYGLTF_TARGET_ARRAY_BUFFER, true);
    prim.attributes["NORMAL"] = b.add(picked(normals, vs), TINYGLTF_COMPONENT_TYPE_FLOAT, TINYGLTF_TYPE_VEC3, TINYGLTF_TARGET_ARRAY_BUFFER);
    if (!mesh.uvs.empty()) prim.attributes["TEXCOORD_0"] = b.add(picked(mesh.uvs, vs), TINYGLTF_COMPONENT_TYPE_FLOAT, TINYGLTF_TYPE_VEC2, TINYGLTF_TARGET_ARRAY_BUFFER);
    if (!mesh.uvs1.empty()) prim.attributes["TEXCOORD_1"] = b.add(picked(mesh.uvs1, vs), TINYGLTF_COMPONENT_TYPE_FLOAT, TINYGLTF_TYPE_VEC2, TINYGLTF_TARGET_ARRAY_BUFFER);
    if (!mesh.colors.empty()) prim.attributes["COLOR_0"] = b.add(picked(mesh.colors, vs), TINYGLTF_COMPONENT_TYPE_FLOAT, TINYGLTF_TYPE_VEC4, TINYGLTF_TARGET_ARRAY_BUFFER);
    // Blend shapes: a morph target each (of an object's, those that move it), named in the mesh's
    // `extras.targetNames` (as Blender and three.js read them), their weights at rest the mesh's
    // `weights`.
    tinygltf::Value::Array target_names;
    std::vector<double> target_weights;
    std::vector<uint32_t> shapes;
    for (uint32_t q = 0; q < mesh.morphs.size(); ++q) {
      const MorphTarget& t = mesh.morphs[q];
      const bool moves = whole || std::any_of(vs.begin(), vs.end(), [&](uint32_t v) {
                           return t.positions[v] != glm::vec3(0) || (!t.normals.empty() && t.normals[v] != glm::vec3(0));
                         });
      if (!moves) continue;
      std::map<std::string, int> target;
      target["POSITION"] = b.add(in_joint_space(picked(t.positions, vs)), TINYGLTF_COMPONENT_TYPE_FLOAT, TINYGLTF_TYPE_VEC3, TINYGLTF_TARGET_ARRAY_BUFFER, true);
      if (!t.normals.empty()) target["NORMAL"] = b.add(picked(t.normals, vs), TINYGLTF_COMPONENT_TYPE_FLOAT, TINYGLTF_TYPE_VEC3, TINYGLTF_TARGET_ARRAY_BUFFER);
      prim.targets.push_back(std::move(target));
      target_names.emplace_back(t.name);
      target_weights.push_back(t.weight);
      shapes.push_back(q);
    }
    tinygltf::Value::Object mesh_extras;
    if (parts) {
      prim.attributes["_PART"] =
          b.add(picked(parts->labels, vs), TINYGLTF_COMPONENT_TYPE_UNSIGNED_SHORT, TINYGLTF_TYPE_SCALAR, TINYGLTF_TARGET_ARRAY_BUFFER, false, 4);
      tinygltf::Value::Array part_names;
      for (const auto& p : parts->names) part_names.emplace_back(p);
      mesh_extras["parts"] = tinygltf::Value(part_names);
    }
    if (skinned) {
      prim.attributes["JOINTS_0"] = b.add(picked(joints, vs), TINYGLTF_COMPONENT_TYPE_UNSIGNED_SHORT, TINYGLTF_TYPE_VEC4, TINYGLTF_TARGET_ARRAY_BUFFER);
      prim.attributes["WEIGHTS_0"] = b.add(picked(weights, vs), TINYGLTF_COMPONENT_TYPE_FLOAT, TINYGLTF_TYPE_VEC4, TINYGLTF_TARGET_ARRAY_BUFFER);
      if (!joints1.empty()) {
        prim.attributes["JOINTS_1"] = b.add(picked(joints1, vs), TINYGLTF_COMPONENT_TYPE_UNSIGNED_SHORT, TINYGLTF_TYPE_VEC4, TINYGLTF_TARGET_ARRAY_BUFFER);
        prim.attributes["WEIGHTS_1"] = b.add(picked(weights1, vs), TINYGLTF_COMPONENT_TYPE_FLOAT, TINYGLTF_TYPE_VEC4, TINYGLTF_TARGET_ARRAY_BUFFER);
      }
    }
    // One primitive per material, the vertex attributes shared: each has its own triangles.
    std::map<int, std::vector<uint32_t>> by_material;  // material (-1: none) -> indices
    for (uint32_t i : o.triangles) {
      const glm::uvec3 t = mesh.triangles[i];
      auto& indices = by_material[i < mesh.triangle_materials.size() ? mesh.triangle_materials[i] : -1];
      indices.insert(indices.end(), {local[t.x], local[t.y], local[t.z]});
    }
    tinygltf::Mesh gmesh;
    gmesh.name = o.name;
    for (const auto& [material, indices] : by_material) {
      tinygltf::Primitive p = prim;
      p.indices = b.add(indices, TINYGLTF_COMPONENT_TYPE_UNSIGNED_INT, TINYGLTF_TYPE_SCALAR, TINYGLTF_TARGET_ELEMENT_ARRAY_BUFFER);
      if (material >= 0) p.material = written.at(material);
      gmesh.primitives.push_back(p);
    }
    if (!shapes.empty()) {
      mesh_extras["targetNames"] = tinygltf::Value(target_names);
      gmesh.weights = target_weights;
      weighed.emplace_back(first_object + g, shapes);
    }
    // The object's own custom properties, as it came, with scaffold's beside them.
    const Mesh::ComponentExtras* extras = o.component < mesh.component_extras.size() ? &mesh.component_extras[o.component] : nullptr;
    tinygltf::Value own;
    if (extras && !extras->mesh.empty()) own = to_value(nlohmann::json::parse(extras->mesh, nullptr, false));
    if (own.IsObject())
      for (const std::string& key : own.Keys()) mesh_extras.emplace(key, own.Get(key));  // scaffold's keys stay its own
    if (!mesh_extras.empty()) gmesh.extras = tinygltf::Value(mesh_extras);
    else if (own.Type() != tinygltf::NULL_TYPE) gmesh.extras = own;  // not an object: as it came
    model.meshes.push_back(gmesh);
    tinygltf::Node& node = model.nodes[first_object + g];
    node.name = o.name;
    if (extras && !extras->node.empty()) node.extras = to_value(nlohmann::json::parse(extras->node, nullptr, false));
    node.mesh = g;
    if (skinned) node.skin = 0;
    for (uint32_t v : vs) local[v] = UINT32_MAX;
  }

  if (skinned) {
    const Skin& s = *mesh.skin;
    const std::vector<glm::mat4> rest = rest_without_scale(s, joint_scale);
    std::vector<glm::mat4> ibm;
    for (const auto& m : rest) ibm.push_back(glm::inverse(m));
    for (auto& m : ibm) m[0][3] = m[1][3] = m[2][3] = 0, m[3][3] = 1;  // exactly affine, as the validator checks
    tinygltf::Skin gskin;
    gskin.inverseBindMatrices = b.add(ibm, TINYGLTF_COMPONENT_TYPE_FLOAT, TINYGLTF_TYPE_MAT4, 0);
    tinygltf::Node root;
    root.name = "skeleton";
    model.nodes.push_back(root);
    for (size_t j = 0; j < s.joint_count(); ++j) {
      tinygltf::Node jn;
      jn.name = s.joint_names[j];
      const glm::mat4 parent_world = s.parents[j] >= 0 ? rest[s.parents[j]] : glm::mat4(1);
      set_trs(jn, glm::inverse(parent_world) * rest[j]);
      if (j < s.joint_extras.size() && !s.joint_extras[j].empty()) jn.extras = to_value(nlohmann::json::parse(s.joint_extras[j], nullptr, false));
      gskin.joints.push_back(joint_base + static_cast<int>(j));
      model.nodes.push_back(jn);
    }
    for (size_t j = 0; j < s.joint_count(); ++j)
      model.nodes[s.parents[j] >= 0 ? joint_base + s.parents[j] : root_node].children.push_back(joint_base + static_cast<int>(j));
    gskin.skeleton = root_node;
    gskin.name = "skin";
    model.skins.push_back(gskin);
  }
  write_animations(mesh, joint_base, joint_scale, weighed, b, model);
  // The unit: glTF's is the metre, so a mesh in another is scaled on the node above it (for a
  // skinned one, above the joints, which alone place its vertices, with their common scale).
  if (const double u = mesh.metres_per_unit * joint_scale; u != 1) model.nodes[skinned ? root_node : 0].scale = {u, u, u};

  tinygltf::Scene scene;
  if (parent) scene.nodes.push_back(0);
  else
    for (int g = 0; g < G; ++g) scene.nodes.push_back(g);
  if (skinned) scene.nodes.push_back(root_node);
  model.scenes.push_back(scene);
  model.defaultScene = 0;
  model.buffers[0].name = "buffer";

  tinygltf::TinyGLTF writer;
  std::ostringstream out;
  // (prettyPrint, writeBinary). The stream form embeds the buffer (a data URI in a .gltf)
  // so that it is one file, written atomically.
  if (!writer.WriteGltfSceneToStream(&model, out, !binary, binary)) throw std::runtime_error("glTF encoding failed");
  return out.str();
}

}  // namespace scaffold::detail

namespace tinygltf {
// Compiled into Debian's libtinygltf with the rest of its implementation; its header declares it
// only in the implementation section, which this file does not compile.
std::string base64_encode(unsigned char const*, unsigned int len);
}  // namespace tinygltf

namespace scaffold {

std::string data_uri(const std::string& mime, const std::string& bytes) {
  if (bytes.size() > 0xffffffffu) throw std::length_error("data URI: more than 4 GiB");
  return "data:" + mime + ";base64," +
         tinygltf::base64_encode(reinterpret_cast<const unsigned char*>(bytes.data()), static_cast<unsigned int>(bytes.size()));
}

}  // namespace scaffold
