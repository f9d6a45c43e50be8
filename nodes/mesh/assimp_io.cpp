// scaffold — mesh library. SPDX-License-Identifier: MIT
// Everything Assimp reads (FBX, Collada .dae/.zae, .X, .blend, IQM, MD2, 3DS, ...), keeping the
// skeleton and its weights. The one translation unit that includes Assimp.
#include <assimp/commonMetaData.h>
#include <assimp/postprocess.h>
#include <assimp/scene.h>

#include <assimp/DefaultIOSystem.h>
#include <assimp/Importer.hpp>
#include <assimp/MemoryIOWrapper.h>
#include <fcntl.h>
#include <poll.h>
#include <signal.h>
#include <sys/prctl.h>
#include <sys/wait.h>
#include <unistd.h>

#include <algorithm>
#include <cctype>
#include <cerrno>
#include <chrono>
#include <climits>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <functional>
#include <map>
#include <numeric>
#include <set>
#include <string_view>
#include <stdexcept>

#include "graph/atomic_file.h"
#include "graph/child.h"
#include "graph/serialize.h"
#include "nodes/mesh/fbx_curves.h"
#include "nodes/mesh/fbx_records.h"
#include "nodes/mesh/mesh_io.h"
#include "nodes/render/image_plugin.h"

namespace scaffold::detail {
namespace {

glm::mat4 to_glm(const aiMatrix4x4& m) {
  // Assimp's matrices are row-major; glm's are column-major.
  return glm::mat4(m.a1, m.b1, m.c1, m.d1, m.a2, m.b2, m.c2, m.d2, m.a3, m.b3, m.c3, m.d3, m.a4, m.b4, m.c4, m.d4);
}

aiMatrix4x4 to_assimp(const glm::mat4& m) {
  return aiMatrix4x4(m[0][0], m[1][0], m[2][0], m[3][0], m[0][1], m[1][1], m[2][1], m[3][1], m[0][2], m[1][2], m[2][2], m[3][2], m[0][3],
                     m[1][3], m[2][3], m[3][3]);
}

// A texture a material names, as its file's bytes: embedded in the file (a Collada .zae's, an
// FBX's) or in a file beside it; nothing for one whose file is missing. One in a format glTF does
// not hold (an MD2's .bmp) load_mesh converts; texels stored raw (an HL1 model's skins) are
// written as PNG here.
Texture texture_of(const aiScene* scene, const aiString& file, const std::string& model_path, std::vector<std::string>* side_files,
                   std::vector<std::string>& dropped) {
  Texture out;
  // Assimp's name for a texture a file lacks (an MD2 without a skin), or none at all (an MD5
  // shader of no image): no file to look for.
  if (std::string_view(file.C_Str()).starts_with("$texture_dummy") || file.length == 0) return out;
  if (const aiTexture* t = scene->GetEmbeddedTexture(file.C_Str())) {
    if (t->mHeight == 0) {
      out.bytes.assign(reinterpret_cast<const char*>(t->pcData), t->mWidth);  // compressed: the file's bytes
    } else {
      std::vector<float> rgba(static_cast<size_t>(t->mWidth) * t->mHeight * 4);
      for (size_t i = 0; i < static_cast<size_t>(t->mWidth) * t->mHeight; ++i) {
        const aiTexel& x = t->pcData[i];
        rgba[4 * i] = x.r / 255.0f, rgba[4 * i + 1] = x.g / 255.0f, rgba[4 * i + 2] = x.b / 255.0f, rgba[4 * i + 3] = x.a / 255.0f;
      }
      out.bytes = render::encode_png(rgba, static_cast<int>(t->mWidth), static_cast<int>(t->mHeight), 4);
    }
  } else {
    out.bytes = texture_beside(model_path, file.C_Str(), side_files);
    if (out.bytes.empty()) dropped.push_back("the texture '" + std::string(file.C_Str()) + "', which is not beside the mesh");
  }
  out.mime = image_mime(out.bytes);
  return out;
}

// A material as glTF holds it: the colour (the base colour where the file has one, else the
// diffuse colour and opacity), the colour texture and the normal map. A texture left out
// (texture_of) keeps the UVs, so it can be put back by hand.
Material material_of(const aiScene* scene, const aiMaterial* m, const std::string& model_path, std::vector<std::string>* side_files,
                     std::vector<std::string>& dropped) {
  Material out;
  aiString name;
  if (m->Get(AI_MATKEY_NAME, name) == AI_SUCCESS) out.name = name.C_Str();
  aiColor4D colour;
  if (m->Get(AI_MATKEY_BASE_COLOR, colour) == AI_SUCCESS) {
    out.base_color = glm::vec4(colour.r, colour.g, colour.b, colour.a);
  } else if (m->Get(AI_MATKEY_COLOR_DIFFUSE, colour) == AI_SUCCESS) {
    float opacity = 1;
    m->Get(AI_MATKEY_OPACITY, opacity);
    // A Collada material of no opacity at all is opaque: 3ds Max's exporters write a
    // <transparency> of 0 for a material with none, which COLLADA's A_ONE rule makes invisible,
    // and Blender's importer reads as opaque (Debian's Collada/earthCylindrical.DAE, a globe that
    // came out as nothing).
    const std::string ext = graph::lower_extension(model_path);
    if (!(opacity > 0) && (ext == ".dae" || ext == ".zae")) opacity = 1;
    out.base_color = glm::vec4(colour.r, colour.g, colour.b, std::clamp(opacity, 0.0f, 1.0f));
  }
  if (out.base_color.a < 1) out.alpha_mode = "BLEND";  // glTF's way to show a translucent colour
  aiString file;
  // Which set of texture coordinates a texture is looked up with (the file's UV source); a third
  // set or beyond is not kept, nor a texture on it.
  auto uv_set = [&](aiTextureType type) {
    int source = 0;
    m->Get(AI_MATKEY_UVWSRC(type, 0), source);
    return source;
  };
  // How it wraps: clamped or mirrored (an FBX's, a Collada sampler's), as glTF's sampler says it.
  auto wrap = [&](aiTextureType type, Texture& t) {
    auto mode = [](int m) { return m == aiTextureMapMode_Clamp ? 33071 : m == aiTextureMapMode_Mirror ? 33648 : 0; };
    int u = aiTextureMapMode_Wrap, v = aiTextureMapMode_Wrap;
    m->Get(AI_MATKEY_MAPPINGMODE_U(type, 0), u);
    m->Get(AI_MATKEY_MAPPINGMODE_V(type, 0), v);
    t.wrap_s = mode(u), t.wrap_t = mode(v);
  };
  if (m->GetTexture(aiTextureType_NORMALS, 0, &file) == AI_SUCCESS && uv_set(aiTextureType_NORMALS) <= 1) {
    out.normal = texture_of(scene, file, model_path, side_files, dropped);
    out.normal.uv_set = uv_set(aiTextureType_NORMALS);
    wrap(aiTextureType_NORMALS, out.normal);
  }
  // Its glow (a glowing eye's, a screen's): the emissive colour, and its texture, which alone is
  // the glow where the colour is black.
  if (aiColor3D glow(0, 0, 0); m->Get(AI_MATKEY_COLOR_EMISSIVE, glow) == AI_SUCCESS) out.set_glow(glm::vec3(glow.r, glow.g, glow.b));
  if (m->GetTexture(aiTextureType_EMISSIVE, 0, &file) == AI_SUCCESS && uv_set(aiTextureType_EMISSIVE) <= 1) {
    out.emissive = texture_of(scene, file, model_path, side_files, dropped);
    out.emissive.uv_set = uv_set(aiTextureType_EMISSIVE);
    wrap(aiTextureType_EMISSIVE, out.emissive);
    if (!out.emissive.bytes.empty() && out.emissive_factor == glm::vec3(0)) out.emissive_factor = glm::vec3(1);
  }
  aiTextureType colour_type = aiTextureType_BASE_COLOR;
  if (m->GetTexture(colour_type, 0, &file) != AI_SUCCESS && m->GetTexture(colour_type = aiTextureType_DIFFUSE, 0, &file) != AI_SUCCESS)
    return out;
  // A textured material with no colour of its own (IQM's read as black): the texture alone.
  if (glm::vec3(out.base_color) == glm::vec3(0)) out.base_color = glm::vec4(1);
  if (uv_set(colour_type) > 1) return out;
  out.base_texture = texture_of(scene, file, model_path, side_files, dropped);
  out.base_texture.uv_set = uv_set(colour_type);
  wrap(colour_type, out.base_texture);
  return out;
}

// Assimp's file system, noting every file it opens or looks for beside the one it was asked to
// read (a material library, an external skin).
// `content`, if given, is read in place of the main file's bytes (an FBX with its cubic curves made
// linear, fbx_curves.h).
class NotingIO : public Assimp::DefaultIOSystem {
 public:
  NotingIO(std::string main, std::vector<std::string>* side_files, const std::string* content = nullptr)
      : main_(std::move(main)), side_files_(side_files), content_(content) {}
  bool Exists(const char* file) const override {
    note(file);
    return (content_ && main_ == file) || DefaultIOSystem::Exists(file);
  }
  Assimp::IOStream* Open(const char* file, const char* mode) override {
    note(file);
    if (content_ && main_ == file)
      return new Assimp::MemoryIOStream(reinterpret_cast<const uint8_t*>(content_->data()), content_->size(), false);
    return DefaultIOSystem::Open(file, mode);
  }

 private:
  void note(const char* file) const {
    if (side_files_) note_side_file(*side_files_, file, main_);
  }
  std::string main_;
  std::vector<std::string>* side_files_;
  const std::string* content_;
};

// The file's `a`th animation's name, or "animation_<a>" for one without.
std::string animation_name(const aiScene* scene, unsigned a) {
  const aiString& name = scene->mAnimations[a]->mName;
  return name.length ? name.C_Str() : "animation_" + std::to_string(a);
}

// Whether every key of a channel holds its first key's value (to a millionth of its size).
bool holds_still(const aiNodeAnim* ch) {
  auto same = [](const auto* keys, unsigned n, auto distance) {
    for (unsigned k = 1; k < n; ++k)
      if (!(distance(keys[k].mValue, keys[0].mValue) <= 1e-6)) return false;
    return true;
  };
  auto vectors = [](const aiVector3D& a, const aiVector3D& b) { return (a - b).Length() / std::max(1.0f, b.Length()); };
  // q and -q are one turn.
  auto turns = [](const aiQuaternion& a, const aiQuaternion& b) {
    return 1.0 - std::abs(double(a.w) * b.w + double(a.x) * b.x + double(a.y) * b.y + double(a.z) * b.z);
  };
  return same(ch->mPositionKeys, ch->mNumPositionKeys, vectors) && same(ch->mRotationKeys, ch->mNumRotationKeys, turns) &&
         same(ch->mScalingKeys, ch->mNumScalingKeys, vectors);
}

// The file's animations of the skin's joints (a channel of another node is not kept), relative to
// each joint's parent joint (rebase_track), and of its blend shapes' weights (Assimp's morph
// channels, an FBX's DeformPercent curves: `shape_of` gives each (mesh, anim mesh)'s blend shape),
// those of all the channels sampled at all their keys' times, a shape none keys at its weight at
// rest; each key's time in seconds (Assimp's ticks, at 25 a second where the file gives no rate).
std::vector<Animation> read_animations(const aiScene* scene, const std::map<const aiNode*, int>& joint_of,
                                       const std::map<const aiNode*, glm::mat4>& world, const Skin& skin,
                                       const std::map<std::pair<const aiMesh*, unsigned>, int>& shape_of, const std::vector<MorphTarget>& shapes,
                                       std::vector<std::string>& dropped) {
  std::vector<Animation> out;
  std::map<std::string, std::pair<const aiNode*, int>> by_name;
  for (auto [node, joint] : joint_of) by_name.emplace(node->mName.C_Str(), std::make_pair(node, joint));
  for (unsigned a = 0; a < scene->mNumAnimations; ++a) {
    const aiAnimation* src = scene->mAnimations[a];
    const double per_second = src->mTicksPerSecond > 0 ? src->mTicksPerSecond : 25.0;
    Animation anim;
    anim.name = animation_name(scene, a);
    size_t passed_over = 0;
    for (unsigned c = 0; c < src->mNumChannels; ++c) {
      const aiNodeAnim* ch = src->mChannels[c];
      const auto it = by_name.find(ch->mNodeName.C_Str());
      if (it == by_name.end()) {
        // One that holds a node still loses nothing: a key each, as .X files give every node, or
        // keys that all hold one value, as Blender's FBX exporter keys an armature's object.
        passed_over += !holds_still(ch);
        continue;
      }
      const auto [node, joint] = it->second;
      JointTrack t;
      t.joint = static_cast<uint32_t>(joint);
      auto seconds = [&](double ticks) { return static_cast<float>(ticks / per_second); };
      for (unsigned k = 0; k < ch->mNumPositionKeys; ++k) {
        const aiVectorKey& key = ch->mPositionKeys[k];
        t.translation_times.push_back(seconds(key.mTime)), t.translations.emplace_back(key.mValue.x, key.mValue.y, key.mValue.z);
      }
      for (unsigned k = 0; k < ch->mNumRotationKeys; ++k) {
        const aiQuatKey& key = ch->mRotationKeys[k];
        t.rotation_times.push_back(seconds(key.mTime)), t.rotations.emplace_back(key.mValue.x, key.mValue.y, key.mValue.z, key.mValue.w);
      }
      for (unsigned k = 0; k < ch->mNumScalingKeys; ++k) {
        const aiVectorKey& key = ch->mScalingKeys[k];
        t.scale_times.push_back(seconds(key.mTime)), t.scales.emplace_back(key.mValue.x, key.mValue.y, key.mValue.z);
      }
      const int joint_parent = skin.parents[joint];
      const glm::mat4 up = node->mParent ? world.at(node->mParent) : glm::mat4(1);
      rebase_track(t, joint_parent >= 0 ? glm::inverse(skin.rest_world[joint_parent]) * up : up);
      anim.tracks.push_back(std::move(t));
    }
    if (passed_over && skin.joint_count() == 0) dropped.push_back("animation '" + anim.name + "' of nodes (the mesh has no skin)");
    else if (passed_over)
      dropped.push_back("animation '" + anim.name + "': " + std::to_string(passed_over) + " channel" + (passed_over == 1 ? "" : "s") +
                        " of nodes that are not the skin's joints");
    if (src->mNumMeshChannels) dropped.push_back("animation '" + anim.name + "': its vertex animation");
    // The blend shapes' weights: each morph channel names its mesh ("body*0"), each key its anim
    // meshes and their weights; a shape a key leaves out is at 0 in it.
    std::vector<WeightChannel> keyed;
    for (unsigned c = 0; c < src->mNumMorphMeshChannels && !shapes.empty(); ++c) {
      const aiMeshMorphAnim* ch = src->mMorphMeshChannels[c];
      const std::string name = ch->mName.C_Str(), mesh_name = name.substr(0, name.find('*'));
      const aiMesh* mesh = nullptr;
      for (unsigned k = 0; k < scene->mNumMeshes && !mesh; ++k)
        if (scene->mMeshes[k]->mNumAnimMeshes && (mesh_name == scene->mMeshes[k]->mName.C_Str() || scene->mNumMeshes == 1)) mesh = scene->mMeshes[k];
      if (!mesh) continue;
      WeightChannel k;
      std::map<int, size_t> column;  // blend shape -> its place in the channel's keys
      for (unsigned a = 0; a < mesh->mNumAnimMeshes; ++a)
        if (auto it = shape_of.find({mesh, a}); it != shape_of.end() && column.emplace(it->second, k.shapes.size()).second) k.shapes.push_back(it->second);
      for (unsigned i = 0; i < ch->mNumKeys; ++i) {
        const aiMeshMorphKey& key = ch->mKeys[i];
        const float time = static_cast<float>(key.mTime / per_second);
        if (!k.times.empty() && time <= k.times.back()) continue;  // keys at increasing times
        k.times.push_back(time);
        k.values.resize(k.times.size() * k.shapes.size(), 0.0f);
        for (unsigned q = 0; q < key.mNumValuesAndWeights; ++q)
          if (auto it = shape_of.find({mesh, key.mValues[q]}); it != shape_of.end())
            k.values[(k.times.size() - 1) * k.shapes.size() + column.at(it->second)] = static_cast<float>(key.mWeights[q]);
      }
      if (!k.times.empty()) keyed.push_back(std::move(k));
    }
    anim.weights = merged_weights(keyed, shapes);
    // In the joints' order, as a glTF's are read.
    std::stable_sort(anim.tracks.begin(), anim.tracks.end(), [](const JointTrack& x, const JointTrack& y) { return x.joint < y.joint; });
    if (!anim.tracks.empty() || !anim.weights.times.empty()) out.push_back(std::move(anim));
  }
  return out;
}

}  // namespace

namespace {
// An aiNodeAnim's transform at `ticks`: each of its keys interpolated linearly (rotations along
// the shorter arc), held before the first and after the last, as aiNodeAnim's keys play.
aiMatrix4x4 channel_at(const aiNodeAnim& c, double ticks) {
  auto span = [&](const auto* keys, unsigned n, auto&& mix) {
    using Value = decltype(keys[0].mValue);
    if (n == 0) return Value();
    if (ticks <= keys[0].mTime) return keys[0].mValue;
    for (unsigned k = 1; k < n; ++k)
      if (ticks < keys[k].mTime) {
        const double f = (ticks - keys[k - 1].mTime) / (keys[k].mTime - keys[k - 1].mTime);
        return mix(keys[k - 1].mValue, keys[k].mValue, static_cast<float>(f));
      }
    return keys[n - 1].mValue;
  };
  auto lerp = [](const aiVector3D& a, const aiVector3D& b, float f) { return a + (b - a) * f; };
  auto slerp = [](const aiQuaternion& a, const aiQuaternion& b, float f) {
    aiQuaternion out;
    aiQuaternion::Interpolate(out, a, b, f);  // takes the shorter arc
    return out;
  };
  const aiVector3D t = c.mNumPositionKeys ? span(c.mPositionKeys, c.mNumPositionKeys, lerp) : aiVector3D(0, 0, 0);
  aiQuaternion r = c.mNumRotationKeys ? span(c.mRotationKeys, c.mNumRotationKeys, slerp) : aiQuaternion();
  const aiVector3D sc = c.mNumScalingKeys ? span(c.mScalingKeys, c.mNumScalingKeys, lerp) : aiVector3D(1, 1, 1);
  r.Normalize();
  return aiMatrix4x4(sc, r, t);
}

// Assimp keeps an FBX node's pivots and pre- and post-rotation (a Maya joint's orient) as helper
// nodes above it, "<node>_$AssimpFbx$_<part>", and its animation either as one channel of the node
// (its whole local transform, when it has no pivots) or as a channel of each helper that moves
// (with pivots). Each chain is folded into its node here: the node takes the helpers' place, its
// transform their product with its own, and its animation one channel that plays that product.
// A helper would otherwise be taken for a joint, and a node's own channel played under its
// helpers would apply its orient twice. Assimp's own folding (AI_CONFIG_IMPORT_FBX_PRESERVE_PIVOTS
// off) leaves a pivoted node's channels naming helpers that are gone (assimp issue #1068), and
// Debian 12's Assimp 5.2 turns a node's own channel by its post-rotation where the FBX SDK turns
// it by the inverse (the static helper is right): that is mended too. Written by hand: no library
// but Assimp reads FBX here, and this is how its output has to be read.
void fold_fbx_helpers(aiScene* scene) {
  static const std::string kMark = "_$AssimpFbx$_";
  auto part_of = [&](const aiNode* n, const std::string& base) -> std::string {  // "" if not base's helper
    const std::string name = n->mName.C_Str();
    if (name.size() <= base.size() + kMark.size() || name.compare(0, base.size(), base) != 0 || name.compare(base.size(), kMark.size(), kMark) != 0)
      return "";
    return name.substr(base.size() + kMark.size());
  };
  // Every node with a chain above it, found before any is changed.
  std::vector<aiNode*> bases;
  std::function<void(aiNode*)> find = [&](aiNode* n) {
    if (n->mParent && !part_of(n->mParent, n->mName.C_Str()).empty()) bases.push_back(n);
    for (unsigned c = 0; c < n->mNumChildren; ++c) find(n->mChildren[c]);
  };
  find(scene->mRootNode);
  for (aiNode* node : bases) {
    const std::string base = node->mName.C_Str();
    std::vector<aiNode*> chain;  // top to bottom, then the node
    for (aiNode* h = node->mParent; h && !part_of(h, base).empty(); h = h->mParent) {
      if (h->mNumChildren != 1 || h->mNumMeshes != 0 || !h->mParent) break;
      chain.insert(chain.begin(), h);
    }
    if (chain.empty() || chain.front()->mParent == nullptr) continue;
    chain.push_back(node);
    std::vector<aiMatrix4x4> still;  // each one's own transform
    for (const aiNode* n : chain) still.push_back(n->mTransformation);
    // The post-rotation the node's own channel is to be turned by (the static helper's; Assimp
    // 5.2 applied its inverse), and whether a channel is the node's alone.
    aiQuaternion post;
    bool has_post = false;
    for (size_t i = 0; i + 1 < chain.size(); ++i)
      if (part_of(chain[i], base) == "PostRotation") {
        aiVector3D sc, t;
        still[i].Decompose(sc, post, t);
        has_post = true;
      }
    for (unsigned a = 0; a < scene->mNumAnimations; ++a) {
      aiAnimation* anim = scene->mAnimations[a];
      std::vector<aiNodeAnim*> of(chain.size(), nullptr);
      std::vector<unsigned> slots;
      for (unsigned c = 0; c < anim->mNumChannels; ++c)
        for (size_t i = 0; i < chain.size(); ++i)
          if (anim->mChannels[c]->mNodeName == chain[i]->mName) of[i] = anim->mChannels[c], slots.push_back(c);
      if (slots.empty()) continue;
      const bool own = of.back() && std::count(of.begin(), of.end(), nullptr) + 1 == static_cast<std::ptrdiff_t>(chain.size());
      std::vector<double> times;
      for (const aiNodeAnim* c : of) {
        if (!c) continue;
        for (unsigned k = 0; k < c->mNumPositionKeys; ++k) times.push_back(c->mPositionKeys[k].mTime);
        for (unsigned k = 0; k < c->mNumRotationKeys; ++k) times.push_back(c->mRotationKeys[k].mTime);
        for (unsigned k = 0; k < c->mNumScalingKeys; ++k) times.push_back(c->mScalingKeys[k].mTime);
      }
      std::sort(times.begin(), times.end());
      times.erase(std::unique(times.begin(), times.end()), times.end());
      auto* folded = new aiNodeAnim();
      folded->mNodeName = node->mName;
      folded->mNumPositionKeys = folded->mNumRotationKeys = folded->mNumScalingKeys = static_cast<unsigned>(times.size());
      folded->mPositionKeys = new aiVectorKey[times.size()];
      folded->mRotationKeys = new aiQuatKey[times.size()];
      folded->mScalingKeys = new aiVectorKey[times.size()];
      for (size_t k = 0; k < times.size(); ++k) {
        aiMatrix4x4 m;
        if (own) {
          m = channel_at(*of.back(), times[k]);  // the whole local transform already
        } else {
          for (size_t i = 0; i < chain.size(); ++i) m = m * (of[i] ? channel_at(*of[i], times[k]) : still[i]);
        }
        aiVector3D sc, t;
        aiQuaternion r;
        m.Decompose(sc, r, t);
        if (own && has_post) r = r * post * post;
        if (k > 0) {  // on the side of the key before, so that no key turns the long way
          const aiQuaternion& q = folded->mRotationKeys[k - 1].mValue;
          if (q.x * r.x + q.y * r.y + q.z * r.z + q.w * r.w < 0) r = aiQuaternion(-r.w, -r.x, -r.y, -r.z);
        }
        folded->mPositionKeys[k] = aiVectorKey(times[k], t);
        folded->mRotationKeys[k] = aiQuatKey(times[k], r);
        folded->mScalingKeys[k] = aiVectorKey(times[k], sc);
      }
      // The chain's channels give way to the folded one, in the first one's place.
      std::vector<aiNodeAnim*> kept;
      for (unsigned c = 0; c < anim->mNumChannels; ++c) {
        if (std::find(slots.begin(), slots.end(), c) == slots.end()) kept.push_back(anim->mChannels[c]);
        else if (c == slots.front()) kept.push_back(folded), delete anim->mChannels[c];
        else delete anim->mChannels[c];
      }
      std::copy(kept.begin(), kept.end(), anim->mChannels);
      anim->mNumChannels = static_cast<unsigned>(kept.size());
    }
    // The node in its chain's place, with their product for its transform.
    aiMatrix4x4 product;
    for (const aiMatrix4x4& m : still) product = product * m;
    aiNode* top = chain.front();
    aiNode* parent = top->mParent;
    for (unsigned c = 0; c < parent->mNumChildren; ++c)
      if (parent->mChildren[c] == top) parent->mChildren[c] = node;
    node->mParent = parent;
    node->mTransformation = product;
    for (size_t i = 0; i + 1 < chain.size(); ++i) {
      chain[i]->mChildren[0] = nullptr;  // each helper's one child is the next in the chain
      chain[i]->mNumChildren = 0;
      delete chain[i];
    }
  }
}

// load_assimp's reading, in this process.
Mesh read_assimp(const std::string& path, std::vector<std::string>* side_files, std::vector<std::string>* not_kept) {
  // Assimp plays every FBX curve linearly between its keys: a cubic one (a Maya or Max key's
  // tangents) is given to it as linear keys that follow the curve, the file read from memory.
  std::optional<std::string> linear;
  if (graph::lower_extension(path) == ".fbx") {
    std::ifstream file(path, std::ios::binary);
    const std::string bytes((std::istreambuf_iterator<char>(file)), std::istreambuf_iterator<char>());
    if (bytes.find("AnimationCurve") != std::string::npos) linear = edited_fbx_curves(bytes, linear_fbx_curve);
  }
  Assimp::Importer importer;
  if (side_files || linear) importer.SetIOHandler(new NotingIO(path, side_files, linear ? &*linear : nullptr));
  importer.SetPropertyInteger(AI_CONFIG_PP_LBW_MAX_WEIGHTS, 8);
  const unsigned flags = aiProcess_Triangulate | aiProcess_JoinIdenticalVertices | aiProcess_SortByPType |
                         aiProcess_LimitBoneWeights | aiProcess_FlipUVs | aiProcess_ValidateDataStructure | aiProcess_GenUVCoords;
  const aiScene* scene = importer.ReadFile(path, flags);
  if (!scene || !scene->mRootNode) {
    std::string hint;
    // Assimp's .blend reader knows Blender's old file layout only (the last that reads is 2.79,
    // assimp issue #1172; the reader is deprecated, #5348); a file from a newer Blender, or one
    // Blender 3+ compressed, fails with a message about the stream that says nothing of it.
    if (graph::lower_extension(path) == ".blend") {
      char head[12] = {};
      std::ifstream(path, std::ios::binary).read(head, sizeof head);
      const std::string magic(head, 7), version(head + 9, 3);
      const std::string advice = "Assimp reads .blend files from Blender 2.79 and older: export .glb or .fbx from Blender instead";
      const bool digits = std::all_of(version.begin(), version.end(), [](unsigned char c) { return std::isdigit(c); });
      if (magic == "BLENDER" && digits && version >= "280")
        hint = " (it is from Blender " + version.substr(0, 1) + "." + std::to_string(std::stoi(version.substr(1))) + "; " + advice + ")";
      else if (magic != "BLENDER")
        hint = " (a compressed .blend, as Blender 3 and later can save; " + advice + ")";
    }
    throw std::runtime_error(path + ": cannot read: " + importer.GetErrorString() + hint);
  }

  fold_fbx_helpers(const_cast<aiScene*>(scene));  // the importer's own scene, changed before it is read

  // Node world transforms, and every node by name (bones refer to nodes by name).
  std::map<const aiNode*, glm::mat4> world;
  std::map<std::string, const aiNode*> by_name;
  std::vector<std::pair<const aiNode*, glm::mat4>> mesh_nodes;
  std::function<void(const aiNode*, const glm::mat4&)> walk = [&](const aiNode* n, const glm::mat4& up) {
    const glm::mat4 w = up * to_glm(n->mTransformation);
    world[n] = w;
    by_name.emplace(n->mName.C_Str(), n);
    if (n->mNumMeshes) mesh_nodes.emplace_back(n, w);
    for (unsigned c = 0; c < n->mNumChildren; ++c) walk(n->mChildren[c], w);
  };
  walk(scene->mRootNode, glm::mat4(1));

  Mesh out;
  out.source = path;
  // An FBX's unit, in centimetres (Assimp keeps the file's own coordinates and says its unit in
  // the scene's metadata, as a float or a double by version).
  if (scene->mMetaData) {
    float f = 0;
    double d = 0;
    const double cm = scene->mMetaData->Get("UnitScaleFactor", f) ? double(f) : scene->mMetaData->Get("UnitScaleFactor", d) ? d : 0;
    if (cm > 0 && std::isfinite(cm)) out.metres_per_unit = cm / 100;
    aiString notice;
    if (scene->mMetaData->Get(AI_METADATA_SOURCE_COPYRIGHT, notice)) {
      std::string text = notice.C_Str();
      text.erase(0, text.find_first_not_of(" \t\r\n"));
      text.erase(text.find_last_not_of(" \t\r\n") + 1);
      out.copyright = text;
    }
  }
  std::vector<std::string> dropped;
  for (unsigned i = 0; i < scene->mNumMaterials; ++i) out.materials.push_back(material_of(scene, scene->mMaterials[i], path, side_files, dropped));
  Skin skin;
  std::map<const aiNode*, int> joint_of;
  uint32_t component = 0;
  bool any_bones = false, any_colour = false, any_uv1 = false, any_more = false;
  std::map<std::pair<const aiMesh*, unsigned>, int> shape_of;  // (mesh, its anim mesh) -> blend shape
  size_t lone_points_and_lines = 0;

  for (const auto& [node, node_world] : mesh_nodes) {
    for (unsigned k = 0; k < node->mNumMeshes; ++k) {
      const aiMesh* m = scene->mMeshes[node->mMeshes[k]];
      // Points and lines (SortByPType puts them in meshes of their own) carry no surface: said.
      if (!(m->mPrimitiveTypes & aiPrimitiveType_TRIANGLE)) {
        lone_points_and_lines += m->mNumFaces;
        continue;
      }
      if (m->mTextureCoords[2]) dropped.push_back("a third set of texture coordinates");
      if (m->mColors[1]) dropped.push_back("a second set of vertex colours");
      const size_t base = out.positions.size();
      // Per vertex: the rest-pose matrix (a weighted sum of bone world x offset) and its weights.
      std::vector<glm::mat4> mats(m->mNumVertices, glm::mat4(0));
      std::vector<float> total(m->mNumVertices, 0);
      std::vector<std::vector<std::pair<int, float>>> bind(m->mNumVertices);
      for (unsigned b = 0; b < m->mNumBones; ++b) {
        const aiBone* bone = m->mBones[b];
        auto it = by_name.find(bone->mName.C_Str());
        if (it == by_name.end()) throw std::runtime_error(path + ": bone '" + std::string(bone->mName.C_Str()) + "' has no node");
        any_bones = true;
        auto [jt, fresh] = joint_of.emplace(it->second, static_cast<int>(skin.joint_names.size()));
        if (fresh) {
          skin.joint_names.push_back(bone->mName.C_Str());
          skin.rest_world.push_back(world[it->second]);
          skin.parents.push_back(-1);
        }
        const glm::mat4 skin_mat = world[it->second] * to_glm(bone->mOffsetMatrix);
        for (unsigned w = 0; w < bone->mNumWeights; ++w) {
          const aiVertexWeight& vw = bone->mWeights[w];
          if (vw.mVertexId >= m->mNumVertices || !(vw.mWeight > 0)) continue;
          mats[vw.mVertexId] += vw.mWeight * skin_mat;
          total[vw.mVertexId] += vw.mWeight;
          bind[vw.mVertexId].emplace_back(jt->second, vw.mWeight);
        }
      }
      // A vertex placed by a mirroring matrix (a negative scale: a left shoe made from the right
      // one), whose triangles then wind the other way (mirrored_winding).
      std::vector<uint8_t> mirrored(m->mNumVertices, 0);
      for (unsigned v = 0; v < m->mNumVertices; ++v) {
        const glm::mat4 mat = total[v] > 0 ? mats[v] / total[v] : node_world;
        mirrored[v] = glm::determinant(glm::mat3(mat)) < 0;
        const aiVector3D& p = m->mVertices[v];
        out.positions.push_back(glm::vec3(mat * glm::vec4(p.x, p.y, p.z, 1)));
        if (m->mNormals) {
          const aiVector3D& n = m->mNormals[v];
          out.normals.push_back(glm::vec3(glm::transpose(glm::inverse(mat)) * glm::vec4(n.x, n.y, n.z, 0)));
        } else {
          out.normals.push_back(glm::vec3(0));
        }
        out.uvs.push_back(m->mTextureCoords[0] ? glm::vec2(m->mTextureCoords[0][v].x, m->mTextureCoords[0][v].y) : glm::vec2(0));
        out.uvs1.push_back(m->mTextureCoords[1] ? glm::vec2(m->mTextureCoords[1][v].x, m->mTextureCoords[1][v].y) : glm::vec2(0));
        any_uv1 = any_uv1 || m->mTextureCoords[1];
        // A mesh without colours beside one with them: white, which leaves its material's.
        const aiColor4D c = m->mColors[0] ? m->mColors[0][v] : aiColor4D(1, 1, 1, 1);
        out.colors.push_back(srgb_to_linear(glm::vec4(c.r, c.g, c.b, c.a)));
        any_colour = any_colour || m->mColors[0];
        out.components.push_back(component);
        glm::u16vec4 j(0), mj(0);
        glm::vec4 w(0), mw(0);
        // LimitBoneWeights has kept at most eight: the four strongest, their sum made one, and
        // the rest as their shares of all (Skin::more_weights).
        std::stable_sort(bind[v].begin(), bind[v].end(), [](const auto& a, const auto& b) { return a.second > b.second; });
        float all = 0;
        for (size_t i = 0; i < bind[v].size() && i < 8; ++i) {
          (i < 4 ? j[i] : mj[i - 4]) = static_cast<uint16_t>(bind[v][i].first);
          (i < 4 ? w[i] : mw[i - 4]) = bind[v][i].second;
          all += bind[v][i].second;
        }
        const float sum = w.x + w.y + w.z + w.w;
        if (sum > 0) w /= sum, mw /= all;
        any_more = any_more || bind[v].size() > 4;
        skin.joints.push_back(j);
        skin.weights.push_back(w);
        skin.more_joints.push_back(mj);
        skin.more_weights.push_back(mw);
      }
      // Blend shapes (an FBX's, a Collada morph's): Assimp holds each as the vertices' places and
      // normals at full weight; by name, across the file's meshes.
      for (unsigned a = 0; a < m->mNumAnimMeshes; ++a) {
        const aiAnimMesh* shape = m->mAnimMeshes[a];
        if (!shape->mVertices || shape->mNumVertices != m->mNumVertices) continue;
        const std::string name = shape->mName.length ? shape->mName.C_Str() : "shape_" + std::to_string(out.morphs.size());
        auto it = std::find_if(out.morphs.begin(), out.morphs.end(), [&](const MorphTarget& t) { return t.name == name; });
        if (it == out.morphs.end()) {
          // At rest, unweighted: Assimp's weight is an FBX's full weight (100%), not the current one.
          out.morphs.push_back({name, {}, {}, 0.0f});
          it = out.morphs.end() - 1;
        }
        shape_of[{m, a}] = static_cast<int>(it - out.morphs.begin());
        it->positions.resize(base + m->mNumVertices, glm::vec3(0));
        const bool normals = shape->mNormals && m->mNormals;
        if (normals) it->normals.resize(base + m->mNumVertices, glm::vec3(0));
        for (unsigned v = 0; v < m->mNumVertices; ++v) {
          const glm::mat4 mat = total[v] > 0 ? mats[v] / total[v] : node_world;
          const aiVector3D d = shape->mVertices[v] - m->mVertices[v];
          it->positions[base + v] = glm::mat3(mat) * glm::vec3(d.x, d.y, d.z);
          if (normals) {
            const aiVector3D dn = shape->mNormals[v] - m->mNormals[v];
            it->normals[base + v] = glm::mat3(glm::transpose(glm::inverse(mat))) * glm::vec3(dn.x, dn.y, dn.z);
          }
        }
      }
      for (unsigned f = 0; f < m->mNumFaces; ++f) {
        const aiFace& face = m->mFaces[f];
        if (face.mNumIndices != 3) continue;
        glm::uvec3 t(face.mIndices[0], face.mIndices[1], face.mIndices[2]);
        if (t.x >= m->mNumVertices || t.y >= m->mNumVertices || t.z >= m->mNumVertices)
          throw std::runtime_error(path + ": index out of range in mesh '" + std::string(m->mName.C_Str()) + "'");
        out.triangles.push_back(mirrored_winding(t, mirrored[t.x]) + glm::uvec3(base));
      }
      out.triangle_materials.resize(out.triangles.size(), m->mMaterialIndex < out.materials.size() ? static_cast<int32_t>(m->mMaterialIndex) : -1);
      out.component_names.push_back(node->mName.length ? node->mName.C_Str() : m->mName.C_Str());
      ++component;
    }
  }
  if (any_bones) {
    // A node between two joints is a joint too, though no vertex is weighted to it: Assimp makes
    // no bone of an FBX cluster without weights, and such a bone (Blender's chains have them)
    // still moves the joints below it, in its animation as at rest.
    std::vector<const aiNode*> between;
    for (const auto& [node, joint] : std::map<const aiNode*, int>(joint_of)) {
      between.clear();
      for (const aiNode* p = node->mParent; p; p = p->mParent) {
        if (joint_of.count(p)) {
          for (const aiNode* b : between)
            if (joint_of.emplace(b, static_cast<int>(skin.joint_names.size())).second)
              skin.joint_names.push_back(b->mName.C_Str()), skin.rest_world.push_back(world[b]), skin.parents.push_back(-1);
          break;
        }
        between.push_back(p);
      }
    }
    // So is a node above the topmost joints that an animation moves, and every node between:
    // a game rig's root bone, weighted to no vertex, which carries the character's travel (the
    // run cycle's bounce of X/Testwuson.X's Root, above its two spine chains). Its keys were
    // dropped, and the character ran in place.
    std::set<std::string> animated;
    for (unsigned a = 0; a < scene->mNumAnimations; ++a)
      for (unsigned c = 0; c < scene->mAnimations[a]->mNumChannels; ++c)
        if (!holds_still(scene->mAnimations[a]->mChannels[c])) animated.insert(scene->mAnimations[a]->mChannels[c]->mNodeName.C_Str());
    for (const auto& [node, joint] : std::map<const aiNode*, int>(joint_of)) {
      between.clear();
      size_t moved = 0;  // how many of the ancestors, nearest first, up to the highest animated
      for (const aiNode* p = node->mParent; p && !joint_of.count(p); p = p->mParent) {
        between.push_back(p);
        if (animated.count(p->mName.C_Str())) moved = between.size();
      }
      for (size_t k = 0; k < moved; ++k)
        if (joint_of.emplace(between[k], static_cast<int>(skin.joint_names.size())).second)
          skin.joint_names.push_back(between[k]->mName.C_Str()), skin.rest_world.push_back(world[between[k]]), skin.parents.push_back(-1);
    }
    for (auto [node, joint] : joint_of)
      for (const aiNode* p = node->mParent; p; p = p->mParent)
        if (auto it = joint_of.find(p); it != joint_of.end()) {
          skin.parents[joint] = it->second;
          break;
        }
    if (!any_more) skin.more_joints.clear(), skin.more_weights.clear();
    out.skin = std::move(skin);
  }
  if (!any_colour) out.colors.clear();
  // Every vertex's colour transparent black is no painting: Assimp reads some .blend files' colour
  // layers so (BLEND/BlenderDefault_250.blend, whose layer Blender reads as white), and a viewer
  // multiplying the material by it shows nothing but black.
  if (any_colour && std::all_of(out.colors.begin(), out.colors.end(), [](const glm::vec4& c) { return c == glm::vec4(0); })) {
    out.colors.clear();
    dropped.push_back("vertex colours, every one of them transparent black (as Assimp reads some files' colour layers), which would hide the surface");
  }
  if (!any_uv1) out.uvs1.clear();
  // "157 points and lines (...), which carry no surface"; "a point or line ..., which carries".
  const std::string points_and_lines = lone_points_and_lines == 1 ? "a point or line, which carries no surface"
                                                                  : std::to_string(lone_points_and_lines) + " points and lines, which carry no surface";
  if (lone_points_and_lines && !out.positions.empty())
    dropped.push_back(points_and_lines + " (edges or vertices without a face: a curve, a guide)");
  // A scene's cameras and lights (a Collada shot's, an FBX's from Maya) have no place in a Mesh.
  auto scene_objects = [&](auto* const* objects, unsigned count, const std::string& kind) {
    std::vector<std::string> names;
    for (unsigned i = 0; i < count; ++i) names.push_back(objects[i]->mName.C_Str());
    if (count) dropped.push_back(counted_names(count, kind, names));
  };
  scene_objects(scene->mCameras, scene->mNumCameras, "camera");
  scene_objects(scene->mLights, scene->mNumLights, "light");
  static const Skin no_skin;
  out.animations = read_animations(scene, joint_of, world, out.skin ? *out.skin : no_skin, shape_of, out.morphs, dropped);
  if (not_kept) not_kept->insert(not_kept->end(), dropped.begin(), dropped.end());
  for (auto& t : out.morphs) {  // zero for the vertices of the meshes that do not have it
    t.positions.resize(out.positions.size(), glm::vec3(0));
    if (!t.normals.empty()) t.normals.resize(out.positions.size(), glm::vec3(0));
  }
  // Missing (zero) normals are recomputed by load_mesh, for every format alike.
  if (out.positions.empty())
    throw std::runtime_error(path + ": the file holds no triangle meshes" +
                             (lone_points_and_lines ? ", only " + points_and_lines : std::string()));
  return out;
}

}  // namespace

// Assimp's readers abort the process on some damaged files (an assertion: a glTF 1.0 primitive
// without POSITION) and loop for ever on others (a Collada file with a few bytes changed): both
// found by fuzzing LoadMesh. So the file is read in a child process, which hands the mesh back
// through a pipe as the cache would store it (Mesh::serialize), and a child that dies or takes
// longer than a minute and two seconds a megabyte (or the environment's SCAFFOLD_READ_TIMEOUT, in
// seconds) is an error naming the file, not the end of the run or a build that never finishes.
// Where no child can be made, the file is read here.
Mesh load_assimp(const std::string& path, std::vector<std::string>* side_files, std::vector<std::string>* not_kept) {
  int out[2], err[2];
  if (::pipe2(out, O_CLOEXEC) != 0) return read_assimp(path, side_files, not_kept);
  if (::pipe2(err, O_CLOEXEC) != 0) {
    ::close(out[0]), ::close(out[1]);
    return read_assimp(path, side_files, not_kept);
  }
  const pid_t parent = ::getpid(), child = ::fork();
  if (child < 0) {
    for (int fd : {out[0], out[1], err[0], err[1]}) ::close(fd);
    return read_assimp(path, side_files, not_kept);
  }
  if (child == 0) {  // only this thread is here: Assimp, the mesh, the pipe, and out
    // Killed with the parent, so that a run stopped while Assimp loops leaves nothing behind.
    ::prctl(PR_SET_PDEATHSIG, SIGKILL);
    if (::getppid() != parent) ::_exit(4);
    // Its output on 3, what it says on 2, and no other thread's pipes held open (a reader in
    // another thread waits for its own child's end of the pipe to close).
    ::dup2(err[1], 2);
    if (out[1] != 3) ::dup2(out[1], 3), out[1] = 3;
    ::close_range(4, ~0u, 0);
    graph::Writer w;
    try {
      std::vector<std::string> side, kept;
      Mesh m = read_assimp(path, side_files ? &side : nullptr, &kept);
      // Textures in a format glTF does not hold go beside the mesh, which must be valid to pass,
      // and load_mesh converts them in the parent (OpenImageIO's plugin is not opened after a fork).
      std::vector<std::string> raw;
      for (auto& material : m.materials)
        for (Texture* t : material.maps()) {
          raw.push_back(t->mime.empty() ? t->bytes : std::string());
          if (t->mime.empty()) t->bytes.clear();
        }
      w.u32(1);
      m.serialize(w);
      w.strings(side), w.strings(kept), w.strings(raw);
    } catch (const std::exception& e) {
      w = graph::Writer();
      w.u32(0);
      w.str(e.what());
    }
    ::_exit(graph::write_all(out[1], w.bytes().data(), w.bytes().size()) ? 0 : 3);
  }
  ::close(out[1]), ::close(err[1]);
  std::error_code ec;
  const uintmax_t size = std::filesystem::file_size(path, ec);
  const double seconds = graph::read_timeout_seconds(ec ? 0 : static_cast<size_t>(size));
  const auto deadline = std::chrono::steady_clock::now() + std::chrono::milliseconds(static_cast<int64_t>(1000 * seconds));
  std::string bytes, said;  // the child's mesh, and what it printed
  const graph::ChildRead got = graph::read_to_end(out[0], err[0], bytes, said, deadline);
  if (got == graph::ChildRead::Late) ::kill(child, SIGKILL);  // too slow: it is not waited for
  int status = 0;
  while (::waitpid(child, &status, 0) < 0 && errno == EINTR) {
  }
  ::close(out[0]), ::close(err[0]);
  if (got == graph::ChildRead::Late)
    throw std::runtime_error(path + ": Assimp did not finish reading it in " + std::to_string(static_cast<int>(std::ceil(seconds))) +
                             " s, and was stopped (a damaged file can make its readers loop; SCAFFOLD_READ_TIMEOUT sets the limit)");
  if (WIFSIGNALED(status) || !WIFEXITED(status) || WEXITSTATUS(status) != 0)
    throw std::runtime_error(path + ": Assimp crashed reading it" + graph::how_it_ended(status, said) +
                             "; the file is damaged, or Assimp cannot read this kind of it");
  graph::Reader r(bytes);
  if (r.u32() == 0) throw std::runtime_error(r.str());
  Mesh m = *Mesh::deserialize(r);
  const std::vector<std::string> side = r.strings(), kept = r.strings(), raw = r.strings();
  size_t k = 0;  // the textures the child set beside the mesh, in the same order
  for (auto& material : m.materials)
    for (Texture* t : material.maps()) {
      if (k < raw.size() && !raw[k].empty()) t->bytes = raw[k];
      ++k;
    }
  if (side_files) side_files->insert(side_files->end(), side.begin(), side.end());
  if (not_kept) not_kept->insert(not_kept->end(), kept.begin(), kept.end());
  return m;
}

}  // namespace scaffold::detail

#include <assimp/Exporter.hpp>

namespace scaffold::detail {

namespace {
// A name an OBJ or .mtl statement can hold: no spaces (`mtllib` lists several files, and readers
// split `usemtl` differently), not empty.
std::string obj_word(const std::string& name, const std::string& otherwise) {
  std::string out;
  for (unsigned char c : name) out += std::isspace(c) || std::iscntrl(c) ? '_' : static_cast<char>(c);
  return out.empty() ? otherwise : out;
}

// A material's name as part of a file name, on any system a TD copies the files to: what Linux,
// macOS or Windows cannot hold in a file name (a `/` of a glTF's "Body/Skin", a Maya namespace's
// `:`) as `_`.
std::string file_word(std::string name) {
  for (char& c : name)
    if (std::strchr("/\\:*?\"<>|", c) || std::iscntrl(static_cast<unsigned char>(c))) c = '_';
  return name;
}

// An OBJ's or FBX's materials, and the texture files that go beside it: per material of the mesh
// its name there (each once), colour, opacity, texture file (`stem`_name.png or .jpg; one file
// for materials that share an image's bytes) and normal map (`stem`_name_normal.png, an OBJ's
// `map_bump`, an FBX's NormalMap); a last "default" one for triangles with none.
struct FileMaterials {
  std::vector<aiMaterial*> materials;
  std::vector<std::pair<std::string, std::string>> textures;  // file name, bytes
  // Statements for an OBJ's .mtl that Debian 12's Assimp does not write (a glow's `map_Ke`), by
  // the material's name there.
  std::map<std::string, std::vector<std::string>> mtl_lines;
};
FileMaterials file_materials(const Mesh& mesh, const std::string& stem, bool with_default, bool obj) {
  FileMaterials out;
  std::set<std::string> names;
  std::map<std::string, std::string> file_of;  // image bytes -> its file
  auto unique = [&](const std::string& base) {  // base, or base_2, base_3...: each name once
    std::string name = base;
    for (int k = 2; !names.insert(name).second; ++k) name = base + "_" + std::to_string(k);
    return name;
  };
  for (size_t k = 0; k < mesh.materials.size(); ++k) {
    const Material& m = mesh.materials[k];
    auto* a = new aiMaterial();
    const aiString name(unique(obj_word(m.name, "material_" + std::to_string(k))));
    a->AddProperty(&name, AI_MATKEY_NAME);
    const aiColor3D colour(m.base_color.r, m.base_color.g, m.base_color.b);
    a->AddProperty(&colour, 1, AI_MATKEY_COLOR_DIFFUSE);
    const float opacity = m.base_color.a;
    if (opacity < 1) a->AddProperty(&opacity, 1, AI_MATKEY_OPACITY);
    // Each image in one file, named after the first material that uses it (less an image
    // extension of the material's own name: IQM's are "Body.jpg") and what it is for.
    auto file_for = [&](const std::string& bytes, const std::string& mime, const std::string& what) {
      auto [it, fresh] = file_of.emplace(bytes, "");
      if (fresh) {
        std::string base = file_word(name.C_Str());
        const size_t dot = base.rfind('.');
        if (dot != std::string::npos && dot > 0) {
          std::string ext = base.substr(dot);
          std::transform(ext.begin(), ext.end(), ext.begin(), [](unsigned char c) { return std::tolower(c); });
          if (ext == ".png" || ext == ".jpg" || ext == ".jpeg" || ext == ".webp" || ext == ".tga" || ext == ".bmp") base.resize(dot);
        }
        it->second = unique(stem + "_" + base + what) + image_extension(mime);
        out.textures.emplace_back(it->second, bytes);
      }
      return aiString(it->second);
    };
    // An OBJ's texture placed on its UVs (a tiling detail map): the .mtl's -o and -s before the
    // file, which Assimp writes as the name it is given. OBJ's v points up (mtl_map). A normal
    // map's strength goes as -bm, always: Blender 3.4 reads a bump map without it as of strength 0.
    auto placed = [&](const Texture& t, aiString file, float bump = -1) {
      if (!obj) return file;
      std::string options;
      char option[160];
      if (bump >= 0) std::snprintf(option, sizeof option, "-bm %.9g ", bump), options += option;
      if (t.transformed() && t.rotation == 0)
        std::snprintf(option, sizeof option, "-o %.9g %.9g -s %.9g %.9g ", t.offset.x, 1 - t.scale.y - t.offset.y, t.scale.x, t.scale.y),
            options += option;
      return aiString(options + file.C_Str());
    };
    // (A KTX2 texture is left out: SaveMesh says so.)
    if (!m.base_texture.bytes.empty() && read_beside_obj_and_fbx(m.base_texture.mime)) {
      const aiString file = placed(m.base_texture, file_for(m.base_texture.bytes, m.base_texture.mime, ""));
      a->AddProperty(&file, AI_MATKEY_TEXTURE_DIFFUSE(0));
      a->AddProperty(&m.base_texture.uv_set, 1, AI_MATKEY_UVWSRC(aiTextureType_DIFFUSE, 0));
    }
    if (!m.normal.bytes.empty() && read_beside_obj_and_fbx(m.normal.mime)) {
      const aiString file = placed(m.normal, file_for(m.normal.bytes, m.normal.mime, "_normal"), m.normal_scale);
      a->AddProperty(&file, AI_MATKEY_TEXTURE_NORMALS(0));
      a->AddProperty(&m.normal.uv_set, 1, AI_MATKEY_UVWSRC(aiTextureType_NORMALS, 0));
    }
    // Its glow: the colour at its full brightness (an .mtl's Ke and an FBX's emissive colour go
    // beyond 1), and its texture (`stem`_name_glow.png).
    if (m.emissive_factor != glm::vec3(0)) {
      const glm::vec3 g = m.emissive_factor * m.emissive_strength();
      const aiColor3D glow(g.r, g.g, g.b);
      a->AddProperty(&glow, 1, AI_MATKEY_COLOR_EMISSIVE);
    }
    if (!m.emissive.bytes.empty() && read_beside_obj_and_fbx(m.emissive.mime)) {
      const aiString file = placed(m.emissive, file_for(m.emissive.bytes, m.emissive.mime, "_glow"));
      a->AddProperty(&file, AI_MATKEY_TEXTURE_EMISSIVE(0));
      a->AddProperty(&m.emissive.uv_set, 1, AI_MATKEY_UVWSRC(aiTextureType_EMISSIVE, 0));
      if (obj) out.mtl_lines[name.C_Str()].push_back("map_Ke " + std::string(file.C_Str()));
    }
    out.materials.push_back(a);
  }
  if (with_default || out.materials.empty()) {
    auto* a = new aiMaterial();
    const aiString name(unique("default"));
    a->AddProperty(&name, AI_MATKEY_NAME);
    out.materials.push_back(a);
  }
  return out;
}
}  // namespace

namespace {
// Debian 12's Assimp 5.2 writes FBX that readers refuse or misread, in three ways this mends:
// - A binary FBX lacks the null record that must end each node's list of children (assimp issue
//   #4686, fixed in 5.3: its 25 zero bytes were passed on as a C string, which is empty), so no
//   reader accepts it: Blender says "failed to read nested block sentinel", Assimp's own reader
//   "block offset is out of range". Its node tree is right, and its offsets are, for a file
//   without the records: it is read back from them and written again with the records where the
//   FBX SDK writes them (fbx_ends_children), each node's end offset moved to match, then the
//   footer with its padding to 16 bytes made again.
// - A blend shape's geometry is named as of class "Blendshape", and the deformer holding the
//   shapes "Blendshapes" (assimp issue #5418), where readers want "Geometry" and "Deformer", as
//   the FBX SDK names them: Blender stops at the first with an assertion.
// - An animation stack ends at its duration cut down to a whole second, and readers (Assimp's,
//   engines taking a clip's length) drop the keys after it: its LocalStop and ReferenceStop are put
//   at its last key.
// And it adds what Assimp's writer leaves out: the animations of the blend shapes' weights; and
// it puts the header's CreationTimeStamp, which Assimp sets to the moment of writing, at a fixed
// time (kFbxStamp), so that a graph run twice writes the same FBX, as it writes the same glTF.
// Written by hand because no library on Debian writes FBX but Assimp (Autodesk's SDK is not free
// software), whose writer is otherwise sound.
constexpr std::pair<std::string_view, std::string_view> kFbxClasses[] = {{"Blendshapes", "Deformer"}, {"Blendshape", "Geometry"}};

// The CreationTimeStamp's fields, and what SaveMesh puts in them: the time the file's CreationTime
// already says (Assimp writes 1970-01-01 10:00:00, as Blender does beside the FileId it pairs
// with). Not the time of writing, nor SOURCE_DATE_EPOCH: the file is a function of the graph's
// inputs alone, which is what the cache keys it by.
constexpr std::pair<std::string_view, int32_t> kFbxStamp[] = {{"Year", 1970}, {"Month", 1},  {"Day", 1},        {"Hour", 10},
                                                               {"Minute", 0},  {"Second", 0}, {"Millisecond", 0}};

// Where each of a binary FBX node's `count` properties starts in `props`, and (last) where they end.
std::vector<size_t> property_starts(const std::string& props, uint64_t count) {
  auto u32 = [&](size_t k) {
    uint32_t v = 0;
    if (k + 4 > props.size()) throw std::logic_error("Assimp's binary FBX has a property past its node");
    std::memcpy(&v, props.data() + k, 4);
    return size_t(v);
  };
  std::vector<size_t> starts{0};
  for (uint64_t k = 0; k < count; ++k) {
    const size_t at = starts.back();
    if (at >= props.size()) throw std::logic_error("Assimp's binary FBX has a property past its node");
    switch (props[at]) {  // a type code, then the value
      case 'Y': starts.push_back(at + 3); break;
      case 'C': starts.push_back(at + 2); break;
      case 'I': case 'F': starts.push_back(at + 5); break;
      case 'D': case 'L': starts.push_back(at + 9); break;
      case 'S': case 'R': starts.push_back(at + 5 + u32(at + 1)); break;
      default: starts.push_back(at + 13 + u32(at + 9));  // an array: length, encoding, bytes that follow
    }
  }
  return starts;
}

// A binary FBX node's properties (`count` of them, `props` their bytes), mended:
// - a Geometry's or Deformer's name (its second, a string "name\0\1Class") in the class the
//   readers want;
// - an animation stack's LocalStop and ReferenceStop (each a P node of its Properties70, named by
//   its first property, its time its last) at `stop`, where given: Assimp 5.2 writes its
//   animation's duration in whole seconds, cut down, and readers then cut the keys after it.
std::string mended_properties(std::string_view node, std::string_view grandparent, std::string props, uint64_t count, const int64_t* stop) {
  const bool named = (node == "Geometry" || node == "Deformer") && count >= 2, timed = node == "P" && grandparent == "AnimationStack" && stop;
  if (!named && !timed) return props;
  const std::vector<size_t> at = property_starts(props, count);
  auto string_at = [&](size_t k) {
    if (props[at[k]] != 'S') return std::string();
    return props.substr(at[k] + 5, at[k + 1] - at[k] - 5);
  };
  if (timed) {
    const std::string what = string_at(0);
    if ((what == "LocalStop" || what == "ReferenceStop") && props[at[count - 1]] == 'L') std::memcpy(props.data() + at[count - 1] + 1, stop, 8);
    return props;
  }
  const std::string value = string_at(1);
  for (const auto& [from, to] : kFbxClasses) {
    const std::string tail = std::string("\0\1", 2) + std::string(from);
    if (value.size() < tail.size() || value.compare(value.size() - tail.size(), tail.size(), tail) != 0) continue;
    const std::string renamed = value.substr(0, value.size() - from.size()) + std::string(to);
    const uint32_t n = static_cast<uint32_t>(renamed.size());
    return props.substr(0, at[1] + 1) + std::string(reinterpret_cast<const char*>(&n), 4) + renamed + props.substr(at[2]);
  }
  return props;
}

// Keys as an FBX curve, always interpolated, holds them: each (time, the key whose value), with a
// key just before each key held until it (glTF's STEP), holding the one before.
std::vector<std::pair<double, size_t>> interpolated_keys(const std::vector<float>& times, bool step) {
  std::vector<std::pair<double, size_t>> at;
  for (size_t k = 0; k < times.size(); ++k) {
    const double held = times[k] - 1e-4;
    if (step && k > 0 && held > times[k - 1]) at.emplace_back(held, k - 1);
    at.emplace_back(times[k], k);
  }
  return at;
}

// FBX time: 46,186,158,000 ticks a second.
int64_t fbx_time(double seconds) { return static_cast<int64_t>(std::llround(seconds * 46186158000.0)); }

// An animation of the blend shapes' weights, which Assimp's FBX writer does not write, to add to
// its file: per blend shape (by name), its keys' FBX times and percentages (FBX's DeformPercent).
struct FbxShapeCurves {
  std::string animation;  // its stack's name: a stack of that name gets the curves, else a new one
  int64_t stop = 0;       // where a new stack ends
  std::vector<std::pair<std::string, std::pair<std::vector<int64_t>, std::vector<float>>>> shapes;
};

// Whether a node's list of children ends with a null record: where it has children, no
// properties, or is an animation stack or layer, as the FBX SDK writes them (readers want the
// layer's: Assimp's drops the whole stack without it).
bool fbx_ends_children(std::string_view name, uint64_t properties, bool children) {
  return children || properties == 0 || name == "AnimationLayer" || name == "AnimationStack";
}

// A binary FBX 7.5 node to write: its properties encoded, as the format encodes them.
struct FbxNode {
  std::string name, props;
  uint64_t count = 0;
  std::vector<FbxNode> children;
  explicit FbxNode(std::string n) : name(std::move(n)) {}
  template <class T>
  FbxNode& raw(char type, const T& v) {
    props += type, props.append(reinterpret_cast<const char*>(&v), sizeof v), ++count;
    return *this;
  }
  FbxNode& L(int64_t v) { return raw('L', v); }
  FbxNode& D(double v) { return raw('D', v); }
  FbxNode& I(int32_t v) { return raw('I', v); }
  FbxNode& S(const std::string& v) {
    const uint32_t n = static_cast<uint32_t>(v.size());
    props += 'S', props.append(reinterpret_cast<const char*>(&n), 4).append(v), ++count;
    return *this;
  }
  template <class T>
  FbxNode& array(char type, const std::vector<T>& v) {
    props += fbx_array_property(type, v), ++count;
    return *this;
  }
  FbxNode& child(FbxNode c) {
    children.push_back(std::move(c));
    return *this;
  }
};

// A Properties70 entry: P "name", "type", "label", "flags", values.
FbxNode fbx_p(const std::string& name, const std::string& type, const std::string& label, const std::string& flags) {
  FbxNode p("P");
  p.S(name).S(type).S(label).S(flags);
  return p;
}

// A material's glow where FBX readers look for it (Assimp's own, Blender's, engines'), from the old
// `Emissive` Assimp 5.2 writes: `EmissiveColor` and `EmissiveFactor`, the colour brought within 1
// and the factor taking the rest (a glow brighter than 1, as an .mtl's Ke or a glTF's strength
// gives one, is Blender's Emission strength).
std::vector<FbxNode> fbx_glow(double r, double g, double b) {
  const double factor = std::max({1.0, r, g, b});
  return {fbx_p("EmissiveColor", "Color", "", "A").D(r / factor).D(g / factor).D(b / factor),
          fbx_p("EmissiveFactor", "Number", "", "A").D(factor)};
}

// What adds `curves` to a file, as objects and their connections: a stack and layer where the
// file has no stack of the animation's name (`layer_of`: each stack's layer, by the stack's name),
// then per blend shape channel (`channels`: each shape's channel ids, by its name) a curve node and
// its curve, each linked as the FBX SDK links them (node to layer, node to the channel's
// DeformPercent, curve to the node's); new ids count up from `next_id`.
struct FbxAdded {
  std::vector<FbxNode> objects, links;
};
FbxAdded fbx_shape_curves(const std::vector<FbxShapeCurves>& curves, const std::map<std::string, int64_t>& layer_of,
                          const std::map<std::string, std::vector<int64_t>>& channels, int64_t next_id) {
  FbxAdded added;
  for (const FbxShapeCurves& c : curves) {
    int64_t layer = 0;
    if (auto it = layer_of.find(c.animation); it != layer_of.end()) {
      layer = it->second;
    } else {
      const int64_t stack = ++next_id;
      layer = ++next_id;
      FbxNode props("Properties70");
      for (const char* key : {"LocalStart", "LocalStop", "ReferenceStart", "ReferenceStop"})
        props.child(fbx_p(key, "KTime", "Time", "").L(std::string_view(key).ends_with("Stop") ? c.stop : 0));
      added.objects.push_back(FbxNode("AnimationStack").L(stack).S(c.animation + std::string("\0\1AnimStack", 11)).S("").child(props));
      added.objects.push_back(FbxNode("AnimationLayer").L(layer).S(std::string("\0\1AnimLayer", 11)).S(""));
      added.links.push_back(FbxNode("C").S("OO").L(layer).L(stack));
    }
    for (const auto& [shape, keys] : c.shapes) {
      const auto& [times, values] = keys;
      const auto found = channels.find(shape);
      if (found == channels.end()) continue;
      for (int64_t channel : found->second) {
        const int64_t node = ++next_id, curve = ++next_id;
        FbxNode props("Properties70");
        props.child(fbx_p("d|DeformPercent", "Number", "", "A").D(values.empty() ? 0.0 : values[0]));
        added.objects.push_back(FbxNode("AnimationCurveNode").L(node).S(std::string("DeformPercent\0\1AnimCurveNode", 28)).S("").child(props));
        FbxNode k("AnimationCurve");
        k.L(curve).S(std::string("\0\1AnimCurve", 11)).S("");
        k.child(FbxNode("Default").D(values.empty() ? 0.0 : values[0]));
        k.child(FbxNode("KeyVer").I(4009));
        k.child(FbxNode("KeyTime").array('l', times));
        k.child(FbxNode("KeyValueFloat").array('f', values));
        k.child(FbxNode("KeyAttrFlags").array('i', std::vector<int32_t>{0x00000104}));  // linear
        k.child(FbxNode("KeyAttrDataFloat").array('f', std::vector<float>{0, 0, 0, 0}));
        k.child(FbxNode("KeyAttrRefCount").array('i', std::vector<int32_t>{static_cast<int32_t>(times.size())}));
        added.objects.push_back(std::move(k));
        added.links.push_back(FbxNode("C").S("OO").L(node).L(layer));
        added.links.push_back(FbxNode("C").S("OP").L(node).L(channel).S("DeformPercent"));
        added.links.push_back(FbxNode("C").S("OP").L(curve).L(node).S("d|DeformPercent"));
      }
    }
  }
  return added;
}

// Assimp's binary FBX `in`, mended; `stops`: each animation stack's end, in FBX time; `curves`:
// the blend shapes' weight animations to add.
std::string mended_fbx(const std::string& in, const std::vector<int64_t>& stops, const std::vector<FbxShapeCurves>& curves = {}) {
  static const char kMagic[] = "Kaydara FBX Binary  ";
  if (in.size() < 27 || in.compare(0, 20, kMagic) != 0) throw std::logic_error("Assimp's FBX writer wrote no binary FBX");
  const FbxRecords records = FbxRecords::of(in);
  const size_t word = records.word, header = records.header;
  auto read_word = [&](size_t at) -> uint64_t {
    if (at + word > in.size()) throw std::logic_error("Assimp's binary FBX ends inside a node");
    return records.read(in, at);
  };
  std::string out = in.substr(0, 27);
  size_t stacks = 0;  // animation stacks met
  // What the added curves hang on, found as Objects is copied: each stack's layer (Assimp writes
  // a stack's layer right after it), each blend shape channel by its shape's name, and the
  // largest object id, above which the new objects' ids go.
  std::map<std::string, int64_t> layer_of;
  std::string last_stack;
  std::map<std::string, std::vector<int64_t>> channels;
  int64_t next_id = 0;
  std::vector<FbxNode> links;  // the new objects' connections, written into Connections
  // An object's id, name (without its class) and kind: its first three properties.
  struct Object {
    int64_t id = 0;
    std::string name, kind;
  };
  auto object_of = [&](const std::string& props, uint64_t count) {
    Object o;
    if (count < 3 || props.empty() || props[0] != 'L') return o;
    const std::vector<size_t> at = property_starts(props, count);
    auto string_at = [&](size_t k) { return props[at[k]] == 'S' ? props.substr(at[k] + 5, at[k + 1] - at[k] - 5) : std::string(); };
    std::memcpy(&o.id, props.data() + 1, 8);
    const std::string full = string_at(1);
    o.name = full.substr(0, full.find(std::string("\0\1", 2)));
    o.kind = string_at(2);
    return o;
  };
  // Writes `n` at the end of `out`, ending its children with a record as readers want.
  std::function<void(const FbxNode&)> put = [&](const FbxNode& n) {
    const size_t start = records.begin(out, n.name, n.count, n.props);
    for (const auto& c : n.children) put(c);
    records.end(out, start, fbx_ends_children(n.name, n.count, !n.children.empty()));
  };
  // The added objects, at the end of Objects, and their connections, into Connections.
  auto add_objects = [&] {
    FbxAdded added = fbx_shape_curves(curves, layer_of, channels, next_id);
    for (const FbxNode& o : added.objects) put(o);
    links = std::move(added.links);
  };
  // Copies the node at `at` (ending at its end offset) into `out`, its children first read and
  // written the same way; returns where it ended in `in`.
  std::function<size_t(size_t, int, std::string_view, std::string_view)> copy = [&](size_t at, int depth, std::string_view parent,
                                                                                    std::string_view grandparent) -> size_t {
    const uint64_t end = read_word(at), properties = read_word(at + word), length = read_word(at + 2 * word);
    if (depth > 64 || at + header > in.size()) throw std::logic_error("Assimp's binary FBX nests too deep or ends early");
    const size_t name = static_cast<unsigned char>(in[at + 3 * word]);
    const size_t children = at + header + name + length;
    if (end > in.size() || children > end) throw std::logic_error("Assimp's binary FBX has a node past its end");
    const std::string_view node_name = std::string_view(in).substr(at + header, name);
    stacks += node_name == "AnimationStack";
    const int64_t* stop = stacks > 0 && stacks <= stops.size() ? &stops[stacks - 1] : nullptr;
    std::string props = mended_properties(node_name, grandparent, in.substr(at + header + name, length), properties, stop);
    if (parent == "CreationTimeStamp" && grandparent == "FBXHeaderExtension" && props.size() == 5 && props[0] == 'I')
      for (const auto& [field, value] : kFbxStamp)
        if (node_name == field) std::memcpy(props.data() + 1, &value, 4);
    const size_t start = records.begin(out, node_name, properties, props);
    if (parent == "Objects" && !curves.empty()) {
      const Object o = object_of(props, properties);
      next_id = std::max(next_id, o.id);
      if (node_name == "AnimationStack") last_stack = o.name;
      if (node_name == "AnimationLayer" && !last_stack.empty()) layer_of.emplace(last_stack, o.id);
      if (node_name == "Deformer" && o.kind == "BlendShapeChannel") channels[o.name].push_back(o.id);
    }
    size_t next = children;
    bool any = false;
    while (next < end) next = copy(next, depth + 1, node_name, parent), any = true;
    if (next != end) throw std::logic_error("Assimp's binary FBX has a child past its node's end");
    if (depth == 0 && node_name == "Objects" && !curves.empty()) add_objects(), any = true;
    if (depth == 0 && node_name == "Connections" && !links.empty()) {
      for (const FbxNode& l : links) put(l);
      any = true;
    }
    records.end(out, start, fbx_ends_children(node_name, properties, any));
    if (node_name == "P" && parent == "Properties70" && grandparent == "Material" && properties == 7) {
      const std::vector<size_t> p = property_starts(props, properties);
      auto number = [&](size_t k) {
        double v = 0;
        if (props[p[k]] == 'D') std::memcpy(&v, props.data() + p[k] + 1, 8);
        return v;
      };
      if (props[p[0]] == 'S' && props.compare(p[0] + 5, p[1] - p[0] - 5, "Emissive") == 0)
        for (const FbxNode& glow : fbx_glow(number(4), number(5), number(6))) put(glow);
    }
    return end;
  };
  size_t at = 27;
  while (read_word(at) != 0) at = copy(at, 0, "", "");
  out.append(header, '\0');  // the top level's own record
  // The footer: its id, four zeros, padding to 16 bytes (16 where already aligned), the version,
  // 120 zeros and its closing magic, as the FBX SDK writes it.
  static const unsigned char kFooterId[16] = {0xfa, 0xbc, 0xab, 0x09, 0xd0, 0xc8, 0xd4, 0x66, 0xb1, 0x76, 0xfb, 0x83, 0x1c, 0xf7, 0x26, 0x7e};
  static const unsigned char kClosing[16] = {0xf8, 0x5a, 0x8c, 0x6a, 0xde, 0xf5, 0xd9, 0x7e, 0xec, 0xe9, 0x0c, 0xe3, 0x75, 0x8f, 0x29, 0x0b};
  out.append(reinterpret_cast<const char*>(kFooterId), 16).append(4, '\0');
  const size_t pad = 16 - out.size() % 16;
  out.append(pad, '\0').append(in, 23, 4).append(120, '\0');  // the version, as the header has it
  out.append(reinterpret_cast<const char*>(kClosing), 16);
  return out;
}

// `n` as an ASCII FBX writes it, at `depth` tabs: `Name: property, ... {` and its children, an
// array as `*count { a: values }`, a name "name\0\1Class" as "Class::name".
std::string fbx_ascii(const FbxNode& n, int depth) {
  const std::string tabs(depth, '\t');
  std::string line = tabs + n.name + ": ";
  std::string arrays;
  const std::vector<size_t> at = property_starts(n.props, n.count);
  auto number = [](auto v) {
    std::ostringstream o;
    o.precision(std::numeric_limits<decltype(v)>::max_digits10);
    o << v;
    return o.str();
  };
  for (size_t k = 0; k < n.count; ++k) {
    const char type = n.props[at[k]];
    const char* v = n.props.data() + at[k] + 1;
    auto value = [&](auto zero) {
      decltype(zero) x;
      std::memcpy(&x, v, sizeof x);
      return x;
    };
    std::string text;
    if (type == 'L') text = std::to_string(value(int64_t()));
    else if (type == 'I') text = std::to_string(value(int32_t()));
    else if (type == 'D') text = number(value(double()));
    else if (type == 'S') {
      std::string str(v + 4, at[k + 1] - at[k] - 5);
      if (const size_t cut = str.find(std::string("\0\1", 2)); cut != std::string::npos) str = str.substr(cut + 2) + "::" + str.substr(0, cut);
      text = "\"" + str + "\"";
    } else {  // an array: its length, its encoding (0), its bytes
      uint32_t length = 0;
      std::memcpy(&length, v, 4);
      const char* bytes = v + 12;
      std::string values;
      auto element = [&](auto zero, uint32_t i) {  // copied out: an array's bytes need not be aligned
        decltype(zero) x;
        std::memcpy(&x, bytes + i * sizeof x, sizeof x);
        return x;
      };
      for (uint32_t i = 0; i < length; ++i) {
        if (i) values += ",";
        if (type == 'l') values += std::to_string(element(int64_t(), i));
        else if (type == 'i') values += std::to_string(element(int32_t(), i));
        else if (type == 'f') values += number(element(float(), i));
        else values += number(element(double(), i));
      }
      text = "*" + std::to_string(length);
      arrays = tabs + "\ta: " + values + "\n";
    }
    line += (k ? ", " : "") + text;
  }
  if (!arrays.empty()) return line + " {\n" + arrays + tabs + "}\n";
  if (n.children.empty() && !fbx_ends_children(n.name, n.count, false)) return line + "\n";
  line += " {\n";  // a layer's, though it has no children, as readers want
  for (const FbxNode& c : n.children) line += fbx_ascii(c, depth + 1);
  return line + tabs + "}\n";
}

// The same in an ASCII FBX: the classes (`Geometry: 1000004, "Blendshape::smile", "Shape"`),
// each animation stack's `P: "LocalStop", "KTime", "Time", "", 138558474000`, and the blend
// shapes' weight animations (`curves`), added as in a binary one.
std::string mended_ascii_fbx(std::string text, const std::vector<int64_t>& stops, const std::vector<FbxShapeCurves>& curves) {
  if (const size_t at = text.find("\n\tCreationTimeStamp:  {"); at != std::string::npos) {
    const size_t block_end = text.find("\n\t}", at);
    for (const auto& [field, value] : kFbxStamp) {
      const std::string key = "\n\t\t" + std::string(field) + ": ";
      const size_t p = text.find(key, at);
      if (p == std::string::npos || p > block_end) continue;
      const size_t from = p + key.size(), to = text.find('\n', from);
      text.replace(from, to - from, std::to_string(value));
    }
  }
  size_t stack = 0;
  for (size_t at = text.find("\tAnimationStack: "); at != std::string::npos && stack < stops.size(); at = text.find("\tAnimationStack: ", at + 1), ++stack) {
    const size_t block_end = text.find("\n\t}", at);
    for (const std::string key : {"P: \"LocalStop\", \"KTime\", \"Time\", \"\", ", "P: \"ReferenceStop\", \"KTime\", \"Time\", \"\", "}) {
      const size_t p = text.find(key, at);
      if (p == std::string::npos || p > block_end) continue;
      const size_t from = p + key.size(), to = text.find('\n', from);
      text.replace(from, to - from, std::to_string(stops[stack]));
    }
  }
  // A material's glow (fbx_glow), after its `P: "Emissive", "Vector3D", "Vector", "", r, g, b`.
  const std::string emissive = "P: \"Emissive\", \"Vector3D\", \"Vector\", \"\", ";
  for (size_t at = text.find(emissive); at != std::string::npos; at = text.find(emissive, at + 1)) {
    const size_t line = text.rfind('\n', at) + 1, line_end = text.find('\n', at);
    double rgb[3] = {0, 0, 0};
    std::istringstream values(text.substr(at + emissive.size(), line_end - at - emissive.size()));
    char comma = 0;
    values >> rgb[0] >> comma >> rgb[1] >> comma >> rgb[2];
    std::string glow;
    for (const FbxNode& p : fbx_glow(rgb[0], rgb[1], rgb[2])) glow += fbx_ascii(p, static_cast<int>(at - line));
    text.insert(line_end + 1, glow);
  }
  for (const auto& [from, to] : kFbxClasses)
    for (const std::string node : {"Geometry: ", "Deformer: "}) {
      const std::string was = std::string("\"") + std::string(from) + "::", now = std::string("\"") + std::string(to) + "::";
      for (size_t at = text.find(node); at != std::string::npos; at = text.find(node, at + 1)) {
        const size_t line_end = text.find('\n', at), name = text.find(was, at);
        if (name != std::string::npos && name < line_end) text.replace(name, was.size(), now);
      }
    }
  if (curves.empty()) return text;
  // What the curves hang on, from the objects' lines (`\tKind: id, "Class::name", "kind" {`): each
  // stack's layer (written right after it), each blend shape channel by its name, the largest id.
  const size_t objects = text.find("\nObjects:  {"), objects_end = objects == std::string::npos ? objects : text.find("\n}", objects + 1);
  const size_t connections = text.find("\nConnections:  {");
  if (objects_end == std::string::npos || connections == std::string::npos || text.find("\n}", connections + 1) == std::string::npos)
    throw std::logic_error("Assimp's ASCII FBX has no Objects or Connections");
  std::map<std::string, int64_t> layer_of;
  std::map<std::string, std::vector<int64_t>> channels;
  std::string last_stack;
  int64_t next_id = 0;
  for (size_t at = text.find("\n\t", objects); at < objects_end; at = text.find("\n\t", at + 1)) {
    if (text[at + 2] == '\t') continue;  // an object's own lines
    const size_t colon = text.find(": ", at), line_end = text.find('\n', at + 1);
    if (colon > line_end) continue;
    const std::string kind = text.substr(at + 2, colon - at - 2);
    const int64_t id = std::strtoll(text.c_str() + colon + 2, nullptr, 10);
    next_id = std::max(next_id, id);
    const size_t q = text.find('"', colon), q_end = q < line_end ? text.find('"', q + 1) : std::string::npos;
    if (q_end == std::string::npos || q_end > line_end) continue;
    const std::string full = text.substr(q + 1, q_end - q - 1);
    const size_t sep = full.find("::");
    const std::string name = sep == std::string::npos ? full : full.substr(sep + 2);
    if (kind == "AnimationStack") last_stack = name;
    if (kind == "AnimationLayer" && !last_stack.empty()) layer_of.emplace(last_stack, id);
    if (kind == "Deformer" && text.compare(line_end - 21, 21, "\"BlendShapeChannel\" {") == 0) channels[name].push_back(id);
  }
  const FbxAdded added = fbx_shape_curves(curves, layer_of, channels, next_id);
  std::string links;
  for (const FbxNode& l : added.links) links += fbx_ascii(l, 1);
  text.insert(text.find("\n}", connections + 1) + 1, links);  // Connections is after Objects
  std::string more;
  for (const FbxNode& o : added.objects) more += fbx_ascii(o, 1);
  text.insert(objects_end + 1, more);
  return text;
}
}  // namespace

// OBJ, PLY, FBX and STL out through Assimp's exporters, which (unlike OpenMesh) also store the
// non-manifold meshes artists make. FBX also keeps the skin (the joints as a node hierarchy beside
// the mesh, each a bone with its weights and its rest frame's inverse); the others have none. An
// OBJ of a mesh with materials names its .mtl (`stem`.mtl), which goes beside it with the
// textures; an FBX names its textures, which go beside it.
EncodedMesh write_assimp(const Mesh& mesh, const std::string& format_id, const Parts* parts, const std::string& stem) {
  auto scene = std::make_unique<aiScene>();
  // The unit, which an FBX says in centimetres (Assimp's FBX writer takes it from the metadata).
  scene->mMetaData = new aiMetadata();
  scene->mMetaData->Add("UnitScaleFactor", 100 * mesh.metres_per_unit);
  scene->mMetaData->Add("OriginalUnitScaleFactor", 100 * mesh.metres_per_unit);
  const bool skinned = format_id.rfind("fbx", 0) == 0 && mesh.skin && mesh.skin->joint_count() > 0 &&
                       mesh.skin->joints.size() == mesh.positions.size() && mesh.skin->weights.size() == mesh.positions.size();
  const float joint_scale = skinned ? static_cast<float>(common_joint_scale(*mesh.skin)) : 1.0f;
  // The object is named after the file (`hero.fbx`'s is "hero"), as an application that imports
  // several shows them, and not after a joint (bones find their nodes by name).
  const std::string file_stem = obj_word(stem, "mesh");
  std::string object = file_stem;
  if (mesh.skin && std::find(mesh.skin->joint_names.begin(), mesh.skin->joint_names.end(), object) != mesh.skin->joint_names.end())
    object += "_mesh";
  scene->mRootNode = new aiNode(skinned ? "root" : object);
  aiNode* mesh_node = scene->mRootNode;
  if (skinned) {
    // root -> the mesh's node, and the joints' roots; each joint's transform is its rest frame in
    // its parent's.
    // The joints' common scale at rest (common_joint_scale) is held by a node above them, as
    // Blender's own FBX armatures hold theirs, and taken off the joints.
    const Skin& s = *mesh.skin;
    const size_t J = s.joint_count();
    std::vector<aiNode*> nodes(J);
    std::vector<std::vector<aiNode*>> children(J + 1);  // J: the joints' roots'
    mesh_node = new aiNode(object);
    std::vector<aiNode*> top{mesh_node};
    aiNode* above_joints = scene->mRootNode;
    if (joint_scale != 1) {
      // Named apart from every joint and the object (bones find their nodes by name).
      std::string name = "skeleton";
      while (name == object || std::find(s.joint_names.begin(), s.joint_names.end(), name) != s.joint_names.end()) name += "_";
      above_joints = new aiNode(name);
      above_joints->mTransformation = to_assimp(glm::scale(glm::mat4(1), glm::vec3(joint_scale)));
      top.push_back(above_joints);
    }
    const std::vector<glm::mat4> rest = rest_without_scale(s, joint_scale);
    for (size_t j = 0; j < J; ++j) {
      nodes[j] = new aiNode(s.joint_names[j]);
      const glm::mat4 parent = s.parents[j] >= 0 ? rest[s.parents[j]] : glm::mat4(1);
      nodes[j]->mTransformation = to_assimp(glm::inverse(parent) * rest[j]);
      children[s.parents[j] >= 0 ? s.parents[j] : J].push_back(nodes[j]);
    }
    auto adopt = [](aiNode* parent, const std::vector<aiNode*>& kids) {
      if (kids.empty()) return;
      parent->mNumChildren = static_cast<unsigned>(kids.size());
      parent->mChildren = new aiNode*[kids.size()];
      for (size_t k = 0; k < kids.size(); ++k) parent->mChildren[k] = kids[k], kids[k]->mParent = parent;
    };
    if (above_joints == scene->mRootNode) top.insert(top.end(), children[J].begin(), children[J].end());
    else adopt(above_joints, children[J]);
    adopt(scene->mRootNode, top);
    for (size_t j = 0; j < J; ++j) adopt(nodes[j], children[j]);
  }
  const unsigned n = static_cast<unsigned>(mesh.positions.size());
  // An OBJ's and an FBX's materials: each triangle's, in a mesh per material within each group
  // (both formats give a run of faces, or a mesh, one material).
  const bool obj = format_id.rfind("obj", 0) == 0, fbx = format_id.rfind("fbx", 0) == 0;
  const bool materials = (obj || fbx) && !mesh.materials.empty() && mesh.triangle_materials.size() == mesh.triangles.size();
  const bool unassigned = materials && std::any_of(mesh.triangle_materials.begin(), mesh.triangle_materials.end(), [&](int32_t k) {
                            return k < 0 || static_cast<size_t>(k) >= mesh.materials.size();
                          });
  FileMaterials mats = materials ? file_materials(mesh, file_stem, unassigned, obj) : FileMaterials{{new aiMaterial()}, {}, {}};
  scene->mNumMaterials = static_cast<unsigned>(mats.materials.size());
  scene->mMaterials = new aiMaterial*[mats.materials.size()];
  std::copy(mats.materials.begin(), mats.materials.end(), scene->mMaterials);
  auto material_at = [&](unsigned f) -> unsigned {
    if (!materials) return 0;
    const int32_t k = mesh.triangle_materials[f];
    return k < 0 || static_cast<size_t>(k) >= mesh.materials.size() ? static_cast<unsigned>(mesh.materials.size()) : static_cast<unsigned>(k);
  };
  // The mesh's triangles, or with `parts` in an OBJ, each part's as a group named after it (the
  // OBJ writer shares the positions between groups, so the parts still meet without a crack). A
  // triangle goes to the part most of its vertices belong to (its first vertex's at a three-way
  // tie).
  std::vector<std::pair<std::string, std::vector<unsigned>>> groups;
  if (parts && format_id.rfind("obj", 0) == 0 && parts->labels.size() == n && !parts->names.empty()) {
    groups.resize(parts->names.size());
    for (size_t p = 0; p < groups.size(); ++p) groups[p].first = parts->names[p];
    for (unsigned f = 0; f < mesh.triangles.size(); ++f) {
      const glm::uvec3 t = mesh.triangles[f];
      const uint16_t a = parts->labels[t.x], b = parts->labels[t.y], c = parts->labels[t.z];
      const uint16_t p = (b == c && b != a) ? b : a;
      if (p < groups.size()) groups[p].second.push_back(f);
    }
    groups.erase(std::remove_if(groups.begin(), groups.end(), [](const auto& g) { return g.second.empty(); }), groups.end());
  } else {
    groups.emplace_back(object, std::vector<unsigned>(mesh.triangles.size()));
    std::iota(groups[0].second.begin(), groups[0].second.end(), 0u);
  }
  // An FBX keeps the file's objects apart, each its own node named as it was (a body and the axe
  // it holds, for an engine to attach and detach), when the mesh came with named pieces; so does
  // an OBJ without parts, each object an `o` (below), as Blender writes and reads them.
  std::vector<std::string> objects;  // per group, its object's name, where kept
  if ((fbx || obj) && groups.size() == 1) {
    std::vector<MeshObject> by = mesh_objects(mesh, object);
    if (!by.empty()) {
      groups.clear();
      for (MeshObject& o : by) objects.push_back(o.name), groups.emplace_back(o.name, std::move(o.triangles));
    }
  }
  // Each group split by material, in the materials' order.
  std::vector<unsigned> group_material(groups.size(), 0);
  if (materials) {
    std::vector<std::pair<std::string, std::vector<unsigned>>> split;
    std::vector<std::string> split_objects;
    group_material.clear();
    for (size_t g = 0; g < groups.size(); ++g) {
      std::vector<std::vector<unsigned>> by(mats.materials.size());
      for (unsigned f : groups[g].second) by[material_at(f)].push_back(f);
      for (unsigned k = 0; k < by.size(); ++k)
        if (!by[k].empty()) {
          split.emplace_back(groups[g].first, std::move(by[k])), group_material.push_back(k);
          if (!objects.empty()) split_objects.push_back(objects[g]);
        }
    }
    groups = std::move(split);
    objects = std::move(split_objects);
    // An FBX's meshes are objects an application lists: each named for its material too, but for
    // the file's own objects, which keep their names (an object of two materials is two meshes of
    // its name, which a reader takes for one object again).
    if (fbx && groups.size() > 1 && objects.empty())
      for (size_t g = 0; g < groups.size(); ++g) {
        aiString material;
        mats.materials[group_material[g]]->Get(AI_MATKEY_NAME, material);
        groups[g].first += "_" + std::string(material.C_Str());
      }
  }
  const unsigned M = static_cast<unsigned>(groups.size());
  scene->mNumMeshes = M;
  scene->mMeshes = new aiMesh*[M];
  if (objects.empty()) {
    mesh_node->mNumMeshes = M;
    mesh_node->mMeshes = new unsigned[M];
    for (unsigned g = 0; g < M; ++g) mesh_node->mMeshes[g] = g;
  } else {  // a node per object under the mesh's, each with its meshes
    std::vector<std::string> names;
    for (const auto& o : objects)
      if (std::find(names.begin(), names.end(), o) == names.end()) names.push_back(o);
    mesh_node->mNumChildren = static_cast<unsigned>(names.size());
    mesh_node->mChildren = new aiNode*[names.size()];
    for (size_t k = 0; k < names.size(); ++k) {
      aiNode* child = mesh_node->mChildren[k] = new aiNode(names[k]);
      child->mParent = mesh_node;
      std::vector<unsigned> own;
      for (unsigned g = 0; g < M; ++g)
        if (objects[g] == names[k]) own.push_back(g);
      child->mNumMeshes = static_cast<unsigned>(own.size());
      child->mMeshes = new unsigned[own.size()];
      std::copy(own.begin(), own.end(), child->mMeshes);
    }
  }
  std::vector<std::vector<unsigned>> used_of(M);  // per mesh, the mesh's vertices in it
  for (unsigned g = 0; g < M; ++g) {
    aiMesh* m = scene->mMeshes[g] = new aiMesh();
    m->mName = groups[g].first;
    m->mMaterialIndex = group_material[g];
    m->mPrimitiveTypes = aiPrimitiveType_TRIANGLE;
    // The group's vertices, in the mesh's order (all of them when there is one group).
    std::vector<unsigned>& used = used_of[g];
    std::vector<unsigned> local(n, UINT_MAX);
    if (M == 1) {
      used.resize(n);
      std::iota(used.begin(), used.end(), 0u);
    } else {
      for (unsigned f : groups[g].second)
        for (unsigned v : {mesh.triangles[f].x, mesh.triangles[f].y, mesh.triangles[f].z}) local[v] = 0;
      for (unsigned v = 0; v < n; ++v)
        if (local[v] == 0) used.push_back(v);
    }
    for (unsigned k = 0; k < used.size(); ++k) local[used[k]] = k;
    const unsigned u = static_cast<unsigned>(used.size());
    m->mNumVertices = u;
    m->mVertices = new aiVector3D[u];
    for (unsigned k = 0; k < u; ++k) {
      const glm::vec3 p = mesh.positions[used[k]];
      m->mVertices[k] = aiVector3D(p.x, p.y, p.z);
    }
    if (mesh.normals.size() == n) {
      m->mNormals = new aiVector3D[u];
      for (unsigned k = 0; k < u; ++k) m->mNormals[k] = aiVector3D(mesh.normals[used[k]].x, mesh.normals[used[k]].y, mesh.normals[used[k]].z);
    }
    // Files in these formats put the v origin at the bottom. A second set goes into an FBX only:
    // OBJ holds one, and Assimp's PLY writes it as properties `s1 t1` that readers pass over.
    int sets = 0;
    for (const auto* uvs : {&mesh.uvs, &mesh.uvs1}) {
      if (uvs->size() != n || (sets == 1 && !fbx)) break;  // a second set only after a first
      m->mTextureCoords[sets] = new aiVector3D[u];
      m->mNumUVComponents[sets] = 2;
      for (unsigned k = 0; k < u; ++k) m->mTextureCoords[sets][k] = aiVector3D((*uvs)[used[k]].x, 1.0f - (*uvs)[used[k]].y, 0);
      ++sets;
    }
    if (mesh.colors.size() == n) {  // OBJ's `v x y z r g b`, PLY's red green blue alpha, FBX's LayerElementColor
      m->mColors[0] = new aiColor4D[u];
      for (unsigned k = 0; k < u; ++k) {
        const glm::vec4 c = linear_to_srgb(mesh.colors[used[k]]);
        m->mColors[0][k] = aiColor4D(c.r, c.g, c.b, c.a);
      }
    }
    if (fbx && !mesh.morphs.empty()) {  // blend shapes: Assimp holds the places at full weight
      m->mNumAnimMeshes = static_cast<unsigned>(mesh.morphs.size());
      m->mAnimMeshes = new aiAnimMesh*[m->mNumAnimMeshes];
      for (unsigned k = 0; k < m->mNumAnimMeshes; ++k) {
        const MorphTarget& t = mesh.morphs[k];
        aiAnimMesh* a = m->mAnimMeshes[k] = new aiAnimMesh();
        a->mName = t.name;
        a->mWeight = t.weight;
        a->mNumVertices = u;
        a->mVertices = new aiVector3D[u];
        for (unsigned i = 0; i < u; ++i) {
          const glm::vec3 p = mesh.positions[used[i]] + t.positions[used[i]];
          a->mVertices[i] = aiVector3D(p.x, p.y, p.z);
        }
        // Normals always, unchanged if the shape has none: Assimp's FBX reader drops a shape
        // without them.
        if (m->mNormals) {
          a->mNormals = new aiVector3D[u];
          for (unsigned i = 0; i < u; ++i) {
            const glm::vec3 q = mesh.normals[used[i]] + (t.normals.size() == n ? t.normals[used[i]] : glm::vec3(0));
            a->mNormals[i] = aiVector3D(q.x, q.y, q.z);
          }
        }
      }
    }
    m->mNumFaces = static_cast<unsigned>(groups[g].second.size());
    m->mFaces = new aiFace[m->mNumFaces];
    for (unsigned i = 0; i < m->mNumFaces; ++i) {
      const glm::uvec3 t = mesh.triangles[groups[g].second[i]];
      m->mFaces[i].mNumIndices = 3;
      m->mFaces[i].mIndices = new unsigned[3]{local[t.x], local[t.y], local[t.z]};
    }
  }
  // Each mesh's bones: every joint, with the weights of the mesh's own vertices.
  for (unsigned g = 0; skinned && g < M; ++g) {
    const Skin& s = *mesh.skin;
    aiMesh* m = scene->mMeshes[g];
    std::vector<std::vector<aiVertexWeight>> weights(s.joint_count());
    for (unsigned k = 0; k < used_of[g].size(); ++k) {
      const unsigned v = used_of[g][k];
      const float share = s.four_share(v);  // of the eight, for a rig of eight influences
      for (int q = 0; q < 4; ++q)
        if (s.weights[v][q] > 0 && s.joints[v][q] < s.joint_count()) weights[s.joints[v][q]].emplace_back(k, s.weights[v][q] * share);
      for (int q = 0; s.eight() && q < 4; ++q)
        if (s.more_weights[v][q] > 0 && s.more_joints[v][q] < s.joint_count())
          weights[s.more_joints[v][q]].emplace_back(k, s.more_weights[v][q]);
    }
    m->mNumBones = static_cast<unsigned>(s.joint_count());
    m->mBones = new aiBone*[m->mNumBones];
    for (size_t j = 0; j < s.joint_count(); ++j) {
      aiBone* bone = m->mBones[j] = new aiBone();
      bone->mName.Set(s.joint_names[j]);
      bone->mOffsetMatrix = to_assimp(glm::inverse(s.rest_world[j]));
      bone->mNumWeights = static_cast<unsigned>(weights[j].size());
      bone->mWeights = new aiVertexWeight[std::max<size_t>(1, weights[j].size())];
      std::copy(weights[j].begin(), weights[j].end(), bone->mWeights);
    }
  }
  // The skin's animations, each joint's keys relative to its parent joint, as its node's
  // transform is (a blend shape's weights Assimp's FBX writer does not write), and when each ends.
  std::vector<int64_t> stops;
  if (skinned && !mesh.animations.empty()) {
    constexpr double kTicks = 1;  // Assimp 5.2's FBX writer takes a key's time in seconds, whatever the rate
    scene->mNumAnimations = static_cast<unsigned>(mesh.animations.size());
    scene->mAnimations = new aiAnimation*[scene->mNumAnimations];
    for (unsigned a = 0; a < scene->mNumAnimations; ++a) {
      const Animation& anim = mesh.animations[a];
      aiAnimation* out = scene->mAnimations[a] = new aiAnimation();
      out->mName.Set(anim.name);
      out->mTicksPerSecond = kTicks;
      out->mNumChannels = static_cast<unsigned>(anim.tracks.size());
      out->mChannels = new aiNodeAnim*[std::max<size_t>(1, anim.tracks.size())];
      double last = 0;
      for (unsigned c = 0; c < out->mNumChannels; ++c) {
        const JointTrack& t = anim.tracks[c];
        aiNodeAnim* ch = out->mChannels[c] = new aiNodeAnim();
        ch->mNodeName.Set(mesh.skin->joint_names.at(t.joint));
        auto keys = [&](auto*& to, unsigned& count, const std::vector<float>& times, const auto& values, auto&& value) {
          const std::vector<std::pair<double, size_t>> at = interpolated_keys(times, t.step);
          count = static_cast<unsigned>(at.size());
          to = new std::remove_reference_t<decltype(*to)>[std::max<size_t>(1, at.size())];
          for (unsigned k = 0; k < count; ++k)
            to[k].mTime = kTicks * at[k].first, to[k].mValue = value(values[at[k].second]), last = std::max(last, to[k].mTime);
        };
        // A root joint's keys without the scale the node above it holds.
        const float by = mesh.skin->parents.at(t.joint) < 0 ? joint_scale : 1.0f;
        auto vector = [by](glm::vec3 v) { return aiVector3D(v.x / by, v.y / by, v.z / by); };
        keys(ch->mPositionKeys, ch->mNumPositionKeys, t.translation_times, t.translations, vector);
        keys(ch->mRotationKeys, ch->mNumRotationKeys, t.rotation_times, t.rotations, [](glm::vec4 q) { return aiQuaternion(q.w, q.x, q.y, q.z); });
        keys(ch->mScalingKeys, ch->mNumScalingKeys, t.scale_times, t.scales, vector);
      }
      out->mDuration = last;
      const bool weighed = !anim.weights.times.empty();
      stops.push_back(fbx_time(std::max(last, weighed ? double(anim.weights.times.back()) : 0.0)));
    }
  }
  // The blend shapes' weight animations, which the FBX mending adds as each channel's
  // DeformPercent curve (held keys baked as the joints' are).
  std::vector<FbxShapeCurves> shape_curves;
  for (size_t a = 0; fbx && !mesh.morphs.empty() && a < mesh.animations.size(); ++a) {
    const MorphWeights& w = mesh.animations[a].weights;
    const size_t S = mesh.morphs.size();
    if (w.times.empty() || w.values.size() != w.times.size() * S) continue;
    FbxShapeCurves c{mesh.animations[a].name, fbx_time(w.times.back()), {}};
    const std::vector<std::pair<double, size_t>> at = interpolated_keys(w.times, w.step);
    for (size_t q = 0; q < S; ++q) {
      std::vector<int64_t> times;
      std::vector<float> percent;
      for (const auto& [time, k] : at) times.push_back(fbx_time(time)), percent.push_back(100 * w.values[k * S + q]);
      c.shapes.emplace_back(mesh.morphs[q].name, std::make_pair(std::move(times), std::move(percent)));
    }
    shape_curves.push_back(std::move(c));
  }
  Assimp::Exporter exporter;
  const std::string id = obj ? (materials ? "obj" : "objnomtl") : format_id;
  const aiExportDataBlob* blob = exporter.ExportToBlob(scene.get(), id);
  if (!blob) throw std::runtime_error("cannot encode " + id + ": " + exporter.GetErrorString());
  EncodedMesh out;
  out.bytes.assign(static_cast<const char*>(blob->data), blob->size);
  if (id == "fbx") out.bytes = mended_fbx(out.bytes, stops, shape_curves);
  if (id == "fbxa") out.bytes = mended_ascii_fbx(out.bytes, stops, shape_curves);
  if (materials && obj) {
    // The exporter names its .mtl after the blob it writes to; the OBJ names the file beside it.
    const std::string blob_name = "mtllib $blobfile.mtl", mtl = file_stem + ".mtl";
    const size_t at = out.bytes.find(blob_name);
    if (at == std::string::npos || !blob->next) throw std::logic_error("Assimp's OBJ exporter wrote no material library");
    out.bytes.replace(at, blob_name.size(), "mtllib " + mtl);
    std::string library(static_cast<const char*>(blob->next->data), blob->next->size);
    // Each material's statements the exporter does not write, at the end of its block.
    if (!mats.mtl_lines.empty()) {
      std::string with;
      const std::vector<std::string>* pending = nullptr;
      auto flush = [&] {
        if (pending)
          for (const auto& l : *pending) with += l + "\n";
        pending = nullptr;
      };
      for (size_t from = 0; from < library.size();) {
        const size_t end = std::min(library.find('\n', from), library.size());
        const std::string_view line(library.data() + from, end - from);
        if (line.rfind("newmtl ", 0) == 0) {
          flush();
          const auto it = mats.mtl_lines.find(std::string(line.substr(7)));
          if (it != mats.mtl_lines.end()) pending = &it->second;
        }
        if (line.empty()) flush();
        with.append(line);
        if (end < library.size()) with += '\n';
        from = end + 1;
      }
      flush();
      library = std::move(with);
    }
    out.beside.emplace_back(mtl, std::move(library));
  }
  // A part's (or object's) faces of each material are a mesh of their own, which the exporter starts
  // with the part's `g` again; one `g` per part, its materials' `usemtl` within it, is how OBJ files
  // usually split a group by material, and what importers splitting by group expect. The exporter
  // starts an object's meshes with a `g` of its name too: an OBJ's objects are `o`.
  if (obj) {
    std::string merged;
    merged.reserve(out.bytes.size());
    std::string group;
    for (size_t from = 0; from < out.bytes.size();) {
      const size_t end = std::min(out.bytes.find('\n', from), out.bytes.size());
      const std::string_view line(out.bytes.data() + from, end - from);
      const bool is_group = line.rfind("g ", 0) == 0;
      if (!is_group || line != group) {
        if (is_group && !objects.empty()) merged.append("o ").append(line.substr(2));
        else merged.append(line);
        if (end < out.bytes.size()) merged += '\n';
      }
      if (is_group) group = line;
      from = end + 1;
    }
    out.bytes = std::move(merged);
  }
  // An OBJ keeps the copyright notice as comments at its top.
  if (obj && !mesh.copyright.empty()) {
    std::string notice;
    for (size_t from = 0; from <= mesh.copyright.size();) {
      const size_t end = std::min(mesh.copyright.find('\n', from), mesh.copyright.size());
      std::string line = mesh.copyright.substr(from, end - from);
      if (!line.empty() && line.back() == '\r') line.pop_back();
      notice += line.empty() ? "#\n" : "# " + line + "\n";
      from = end + 1;
    }
    out.bytes = notice + out.bytes;
  }
  for (auto& texture : mats.textures) out.beside.push_back(std::move(texture));
  return out;
}

}  // namespace scaffold::detail
