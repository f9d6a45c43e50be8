// scaffold — mesh library. SPDX-License-Identifier: MIT
// The Mesh and Parts values that flow between nodes, in scaffold's canonical space: +Y up, the
// character facing +Z, so its left is +X. UVs follow glTF (origin top-left).
#pragma once

#include <algorithm>
#include <array>
#include <filesystem>
#include <cmath>
#include <functional>
#include <map>
#include <nlohmann/json_fwd.hpp>
#include <glm/glm.hpp>
#include <glm/gtc/type_precision.hpp>
#include <optional>
#include <string>
#include <vector>

#include "graph/value.h"
#include "nodes/anatomy/anatomy.h"

namespace scaffold {

// A joint's keys in a skeletal animation, each property (translation, rotation, scale, as glTF's
// channels) with its own times: its transform relative to its parent joint (a root joint's, to the
// mesh's space). A property without keys stays as it is at rest.
struct JointTrack {
  uint32_t joint = 0;
  std::vector<float> translation_times, rotation_times, scale_times;  // seconds, increasing
  std::vector<glm::vec3> translations, scales;
  std::vector<glm::vec4> rotations;  // unit quaternions, (x, y, z, w) as glTF stores them
  bool step = false;                 // each key held until the next (glTF's STEP), not interpolated
  bool operator==(const JointTrack&) const = default;
};
// An animation's keys of the blend shapes' weights (a face talking, blinking): per key, a weight
// for each of the mesh's blend shapes, in their order (glTF's `weights` channel).
struct MorphWeights {
  std::vector<float> times;   // seconds, increasing
  std::vector<float> values;  // times.size() x the mesh's blend shapes
  bool step = false;
  bool operator==(const MorphWeights&) const = default;
};
// A walk, an idle, a punch, a line of dialogue: the tracks of the joints it moves, and the weights
// of the blend shapes it keys.
struct Animation {
  std::string name;
  std::vector<JointTrack> tracks;
  MorphWeights weights;
  bool operator==(const Animation&) const = default;
};

// Where `time` falls among increasing key `times` (not empty): the keys before and after it and
// how far between them (0 to 1), held before the first key and after the last, and at the key
// before it when `step`.
struct KeySpan {
  size_t a = 0, b = 0;
  float f = 0;
};
KeySpan key_span(const std::vector<float>& times, float time, bool step);

// A curve read as linear keys (a glTF cubic spline, an FBX's cubic curve), span by span: how many
// even steps (1, 2, 4, ... up to `most`) a span needs for the lines between them to stay within
// `tolerance` of the curve at a quarter, half and three quarters of each step (the midpoint alone
// would pass an ease in and out, which meets its line there). `at(s, values)` puts the curve's
// values at s (0 to 1 along the span) into `values`, a std::vector<double>.
template <class Curve>
int steps_to_follow(Curve&& at, double tolerance, int most) {
  std::vector<double> a, b, x;
  int steps = 1;
  for (; steps < most; steps *= 2) {
    double worst = 0;
    for (int i = 0; i < steps && worst <= tolerance; ++i) {
      at(double(i) / steps, a), at(double(i + 1) / steps, b);
      for (const double f : {0.25, 0.5, 0.75}) {
        at((i + f) / steps, x);
        for (size_t c = 0; c < x.size(); ++c) worst = std::max(worst, std::abs((1 - f) * a[c] + f * b[c] - x[c]));
      }
    }
    if (worst <= tolerance) break;
  }
  return steps;
}
// The most steps (steps_to_follow) a span of a curve of `keys` keys may take: 256, fewer where
// that would give more than a million keys.
int most_steps(size_t keys);

// One channel of an animation's blend shape weights as a file keys it: at each of its times, a
// value for each of the shapes it names (`values`: times × shapes, key by key).
struct WeightChannel {
  std::vector<float> times, values;
  std::vector<int> shapes;  // indices into the mesh's blend shapes
  bool step = false;
};
struct MorphTarget;
// Several channels as one animation's weights: each channel sampled at all their times (held or
// linear as it is), a shape none keys at its weight at rest (`shapes`' weights); held if the
// first channel is.
MorphWeights merged_weights(const std::vector<WeightChannel>& channels, const std::vector<MorphTarget>& shapes);

// Makes keys read relative to the joint's parent node (in the file) relative to its parent joint
// instead: `between` is the parent node's transform relative to the parent joint (for a root
// joint, to the mesh's space) at rest, the nodes between them (an armature) being still. Its
// rotation, translation and scale (uniform: a unit conversion's) are applied.
void rebase_track(JointTrack& track, const glm::mat4& between);

// A skeleton and its per-vertex binding. Joint matrices are the rest pose in mesh space; the
// mesh's positions are the skin at that rest pose, so inverse bind matrices are their inverses.
struct Skin {
  std::vector<std::string> joint_names;
  std::vector<int> parents;          // -1 for a root
  std::vector<glm::mat4> rest_world; // joint-to-mesh-space at rest
  // Per vertex: up to four joints and weights summing to 1 (glTF's JOINTS_0/WEIGHTS_0): its
  // strongest, which is what the nodes that read a skin read.
  std::vector<glm::u16vec4> joints;
  std::vector<glm::vec4> weights;
  // A rig of up to eight influences a vertex (glTF's JOINTS_1/WEIGHTS_1, an FBX's fifth to
  // eighth bones): per vertex its fifth to eighth strongest, each weight its share of all eight,
  // so that the four above weigh 1 minus their sum between them (more_share). Empty where no
  // vertex has more than four. Kept so that a character goes out as finely skinned as it came in.
  std::vector<glm::u16vec4> more_joints;
  std::vector<glm::vec4> more_weights;
  // Per joint, its custom properties (glTF extras: a bone's, as Blender exports them, which a
  // game's pipeline reads: a physics shape, a socket's name), as JSON; "" for none; empty when no
  // joint has any. Read and written by the glTF reader and writer alone, never looked into.
  std::vector<std::string> joint_extras;
  size_t joint_count() const { return joint_names.size(); }
  bool eight() const { return !more_weights.empty(); }
  // What vertex v's four strongest weigh of all eight: 1 less its more_weights.
  float four_share(size_t v) const {
    return eight() ? 1.0f - (more_weights[v].x + more_weights[v].y + more_weights[v].z + more_weights[v].w) : 1.0f;
  }
};

// A texture as its file holds it: PNG, JPEG, WebP or KTX2 bytes, undecoded (LoadMesh converts another
// format to PNG), and how its UVs are placed on
// the image (glTF's KHR_texture_transform: a tiling detail map, an atlas's cell): a texel is
// looked up at offset + rotate(rotation) * (scale * uv), as that extension gives it.
struct Texture {
  std::string bytes;  // empty: none
  std::string mime;   // "image/png", "image/jpeg", "image/webp" or "image/ktx2" (image_mime's)
  glm::vec2 offset{0}, scale{1};
  float rotation = 0;  // radians
  int uv_set = 0;      // the texture coordinates it is looked up with: 0 (Mesh::uvs) or 1 (uvs1), glTF's texCoord
  // How it is sampled, as glTF's sampler holds it: magFilter, minFilter (9728 NEAREST, 9729
  // LINEAR, and the mipmapped minifications), wrapS, wrapT (33071 CLAMP_TO_EDGE, 33648
  // MIRRORED_REPEAT); 0 where the file says nothing (filtering the reader's choice, wrapping
  // REPEAT). A pixel-art texture's NEAREST, an atlas's or a decal's CLAMP_TO_EDGE.
  int mag_filter = 0, min_filter = 0, wrap_s = 0, wrap_t = 0;
  bool transformed() const { return offset != glm::vec2(0) || scale != glm::vec2(1) || rotation != 0; }
  bool sampled_by_default() const { return mag_filter == 0 && min_filter == 0 && wrap_s == 0 && wrap_t == 0; }
  // The UV at which a point with `uv` (of its set) looks up this texture.
  glm::vec2 place(glm::vec2 uv) const;
  bool operator==(const Texture&) const = default;
};

// A surface's look, as glTF's metallic-roughness material holds it: enough for a character to
// come out of scaffold looking as it went in.
struct Material {
  std::string name;
  glm::vec4 base_color{1.0f};  // linear RGBA
  Texture base_texture;        // its colour, times base_color
  // The rest of glTF's metallic-roughness material, kept from a glTF file for a glTF file (a
  // game character's normal map, its metal and roughness, its glow, its cut-out hair); the normal
  // map and the glow (emissive colour and texture) also from and for FBX and OBJ. A material from
  // another format is not metallic and fully rough.
  float metallic = 0, roughness = 1;
  Texture metallic_roughness, normal, occlusion, emissive;
  float normal_scale = 1, occlusion_strength = 1;
  glm::vec3 emissive_factor{0};
  std::string alpha_mode = "OPAQUE";  // glTF's: "OPAQUE", "MASK" or "BLEND" (other formats: BLEND if translucent)
  float alpha_cutoff = 0.5f;
  bool double_sided = false;
  // A glTF material's other extensions (KHR_materials_clearcoat, _sheen, _specular, _ior,
  // _emissive_strength, ...), by name, each as its JSON: scaffold does not read them, but keeps
  // them for a glTF file, so that a material comes out as it went in. The textures they name are
  // `extension_textures`: in this JSON, each texture's "index" is its place there, not the file's.
  // (An extension naming a texture that is not kept, as in a format scaffold does not hold or on a
  // third set of texture coordinates, is not kept, and LoadMesh says so.)
  std::map<std::string, std::string> gltf_extensions;
  std::vector<Texture> extension_textures;
  // A glTF material's `extras` (its custom properties, as Blender writes them), as JSON; empty:
  // none. Kept for a glTF file, unread.
  std::string gltf_extras;
  // The glow's strength (KHR_materials_emissive_strength's emissiveStrength, which multiplies
  // emissive_factor beyond 1), or 1 where the material has none.
  float emissive_strength() const;
  // Sets the glow from a colour of any brightness (an FBX's or an .mtl's): the factor glTF holds,
  // brightest channel at most 1, and the rest as KHR_materials_emissive_strength.
  void set_glow(glm::vec3 colour);
  // Every texture, in a fixed order (for the cache and the checks).
  std::array<const Texture*, 5> maps() const { return {&base_texture, &metallic_roughness, &normal, &occlusion, &emissive}; }
  std::array<Texture*, 5> maps() { return {&base_texture, &metallic_roughness, &normal, &occlusion, &emissive}; }
  // maps(), then extension_textures.
  std::vector<const Texture*> textures() const;
  std::vector<Texture*> textures();
  bool operator==(const Material&) const = default;
};

// Each texture reference in a glTF extension's JSON (a textureInfo: an object with an integer
// "index", anywhere in it), in document order, for `each` to read or change.
void for_each_texture_reference(nlohmann::json& extension, const std::function<void(nlohmann::json& info)>& each);

// "image/png", "image/jpeg", "image/webp" or "image/ktx2", by the bytes' own signature; "" for
// anything else (glTF holds PNG and JPEG, WebP through EXT_texture_webp and KTX2 through
// KHR_texture_basisu, which glTF-Transform, gltfpack and engines' pipelines write).
std::string image_mime(const std::string& bytes);
// The file extension for an image of `mime` (image_mime's): ".png", ".jpg", ".webp" or ".ktx2".
std::string image_extension(const std::string& mime);
// Whether the readers of OBJ and FBX (Blender, Maya, engines' importers) read an image of `mime`
// beside the file: not KTX2, whose Basis Universal texels only glTF's readers transcode.
inline bool read_beside_obj_and_fbx(const std::string& mime) { return mime != "image/ktx2"; }
// Adds a file a mesh load read or looked for to `side_files` (load_mesh's), absolute, once each,
// unless it is the mesh file `mesh_path` itself.
void note_side_file(std::vector<std::string>& side_files, const std::string& file, const std::string& mesh_path = "");
// `relative` under `folder` as the disk spells it: each part of the path that is not there as
// written is matched against its folder's entries ignoring (ASCII) case; empty if some part
// matches none. A character made on Windows, where names are read so, names
// "Textures\\Skin.PNG" where, copied to Linux, its folder holds textures/skin.png; Blender's
// importers find it the same way (bpy_extras.image_utils.load_image, ncase_cmp). Of entries that
// differ only in case, the first in order.
std::filesystem::path on_disk_ignoring_case(std::filesystem::path folder, const std::filesystem::path& relative);
// The bytes of a file a mesh file names (`relative` to the mesh's folder; Windows exporters'
// backslashes allowed, and its case where the exact name is not there, on_disk_ignoring_case);
// "" if it is missing. `looked_at`, if given, gets the file's path, found or not (a cache watches
// it), and the file read under another case.
std::string file_beside(const std::string& mesh_path, std::string relative, std::vector<std::string>* looked_at = nullptr);
// The same for a texture; "" if it is missing. Named by a path that is not there (the absolute
// path of the machine that made it), the file of its name beside the mesh. Its bytes may be in a
// format glTF does not hold (image_mime ""), which load_mesh converts (texture_as_png).
std::string texture_beside(const std::string& mesh_path, std::string relative, std::vector<std::string>* looked_at = nullptr);
// A texture's bytes in a format glTF does not hold (a game's .tga or .dds, a .bmp, a .tif, a .gif),
// as PNG: decoded by OpenImageIO, by the bytes' own signature (Targa, which has none, where no
// other matches), its alpha kept where it has one. The same bytes give the same PNG. Throws
// std::runtime_error where no reader takes them.
std::string texture_as_png(const std::string& bytes);

// A blend shape (glTF's morph target, FBX's blend shape channel): a face's smile, a blink, a
// corrective shape. Per vertex, how far it moves at full weight.
struct MorphTarget {
  std::string name;
  std::vector<glm::vec3> positions;  // per vertex, the offset at weight 1
  std::vector<glm::vec3> normals;    // per vertex, the normal's offset at weight 1, or empty
  float weight = 0;                  // its weight at rest (glTF's mesh.weights)
  bool operator==(const MorphTarget&) const = default;
};

struct Mesh : graph::Value {
  static constexpr std::string_view kTypeName = "Mesh";
  std::vector<glm::vec3> positions;
  std::vector<glm::vec3> normals;     // per vertex, unit length (empty: not computed yet)
  std::vector<glm::vec2> uvs;         // per vertex, or empty
  // Per vertex, a second set of texture coordinates (glTF's TEXCOORD_1: a lightmap's, an
  // occlusion or mask map's), or empty.
  std::vector<glm::vec2> uvs1;
  // Per vertex, linear RGBA (glTF's COLOR_0), or empty. Multiplies the material's colour, as in
  // glTF; painted masks and tints a game's shaders read.
  std::vector<glm::vec4> colors;
  std::vector<glm::uvec3> triangles;
  std::vector<uint32_t> components;   // per vertex: which source mesh / connected piece it came from
  // Per component, the name of the file's node it came from (as a DCC names its objects), or
  // its mesh's where the node has none; empty where the format names none (OBJ, PLY).
  std::vector<std::string> component_names;
  // Per component, the glTF `extras` (custom properties, as Blender exports an object's and its
  // mesh data's) of its node and of its mesh, as JSON, "" where there are none (a mesh's blend
  // shape names and part list are scaffold's own, read as such); empty where no component has any.
  struct ComponentExtras {
    std::string node, mesh;
    bool operator==(const ComponentExtras&) const = default;
  };
  std::vector<ComponentExtras> component_extras;
  std::optional<Skin> skin;
  std::string source;                 // the file it was loaded from, for messages
  // How many metres one unit of the positions is, as the file said: an FBX's UnitScaleFactor over
  // 100 (0.01 for one in centimetres, as Maya and Mixamo write them); 1 for glTF, whose unit is the
  // metre, and for the formats that name none. The writers declare it (an FBX's UnitScaleFactor, a
  // .glb's scale on its root node), so that a character keeps its size in the application reading
  // it; the positions stay in the file's units.
  double metres_per_unit = 1;
  // The file's copyright and licence notice (glTF's asset.copyright; a Collada file's, an FBX's,
  // as Assimp reads it), which a licensed character must keep; "" for none.
  std::string copyright;
  std::vector<Material> materials;
  std::vector<int32_t> triangle_materials;  // per triangle, its material or -1 (none); empty: none at all
  std::vector<MorphTarget> morphs;          // blend shapes, in the file's order
  std::vector<Animation> animations;        // the file's animations of the skin's joints and the blend shapes' weights

  size_t vertex_count() const { return positions.size(); }
  std::string_view type_name() const override { return kTypeName; }
  void serialize(graph::Writer& out) const override;
  static std::shared_ptr<const Mesh> deserialize(graph::Reader& in);
};

// Body parts on a mesh: per vertex a label and smooth per-part weights (sum 1), and the skeleton
// that produced them. Segment makes it; SaveMesh writes the labels as `_PART`.
struct Parts : graph::Value {
  static constexpr std::string_view kTypeName = "Parts";
  std::vector<std::string> names;          // the anatomy's part names
  std::vector<uint16_t> labels;            // per vertex, index into names
  // Per vertex, per part weights, dense (vertex-major: weights[v * names.size() + p]).
  std::vector<float> weights;
  // The skeleton used: joint positions and bones (joint pairs) with the part each drives.
  std::vector<glm::vec3> joint_positions;
  std::vector<std::string> joint_names;
  std::vector<glm::ivec2> bones;
  std::vector<int> bone_parts;
  // Per part, the parts between whose centres its anatomical direction runs (the anatomy's rule),
  // which Hull gives its outline so that FitVector keeps the part's axis along the body, as on the
  // sketch. The rule is kept, not the directions, so that they are found on whichever mesh the
  // parts label: on a deformed mesh, a raised arm's runs along the raised arm.
  std::vector<anatomy::Axis> axes;
  // Props (Segment's `props`): pieces a part holds, such as a dwarf's axe. Each is labelled with
  // the part that holds it, is left out of every part's outline, centre and fit, and is moved
  // rigidly by the deformers: turned as its part turns in the front view and carried by the
  // body vertices that grip it.
  struct Prop {
    std::string name;             // what chose it: its material's or its mesh's name
    uint16_t part = 0;            // the part holding it
    std::vector<uint32_t> grip;   // the body vertices nearest it, which it follows
    bool operator==(const Prop&) const = default;
  };
  std::vector<Prop> props;
  std::vector<uint16_t> prop_of;  // per vertex, its prop plus one, 0 on the body; empty: no props

  bool on_prop(size_t v) const { return !prop_of.empty() && prop_of[v] != 0; }
  std::string_view type_name() const override { return kTypeName; }
  void serialize(graph::Writer& out) const override;
  static std::shared_ptr<const Parts> deserialize(graph::Reader& in);
};

// Parts' props in a cache payload (Parts, and StWarp's binding): read back, each is checked to fit
// `parts` parts and `vertices` vertices, or graph::CorruptData is thrown.
void write_props(graph::Writer& w, const std::vector<Parts::Prop>& props, const std::vector<uint16_t>& prop_of);
void read_props(graph::Reader& r, size_t parts, size_t vertices, std::vector<Parts::Prop>& props, std::vector<uint16_t>& prop_of);

// The mean position of each part's labelled vertices ((0, 0, 0) for a part with none), and how
// many vertices each part has, if `counts` is given; props left out.
std::vector<glm::dvec3> part_centres(const Mesh& mesh, const Parts& parts, std::vector<size_t>* counts = nullptr);

// The file's objects a mesh came with, as the writers keep them apart (a node each in a .glb, an
// object each in an FBX): its named components, those of one name one object, in the order they
// first appear, each with its triangles (a triangle is its first vertex's object's) and its
// vertices (its components' and any other its triangles use, in the mesh's order). A component
// without a name is `unnamed`'s; an object of no triangles is left out. Empty when the mesh has
// fewer than two objects.
struct MeshObject {
  std::string name;
  std::vector<uint32_t> triangles, vertices;
  uint32_t component = 0;  // the first of the mesh's components that are this object
};
std::vector<MeshObject> mesh_objects(const Mesh& mesh, const std::string& unnamed);

// The uniform scale every joint of `skin` has at rest, or 1 when they differ or have none: a
// Blender armature's, written to FBX in centimetres, is 100. The writers move it off the joints
// onto the node above them (and the vertices into the joints' unscaled space), since Blender's
// importers drop a bone's scale at rest and then skin the mesh as though it had none: such a
// character's .glb played in Blender was misplaced by metres wherever its pose was not the rest.
double common_joint_scale(const Skin& skin);
// The skin's frames at rest without that scale, as the writers write the joints.
std::vector<glm::mat4> rest_without_scale(const Skin& skin, float scale);

// Checks a mesh's invariants (indices in range, finite coordinates, per-vertex arrays sized
// to the vertices, skin weights summing to 1, materials in range); throws std::runtime_error
// naming `source`.
void validate_mesh(const Mesh& mesh);

// Recomputes area-weighted vertex normals; a vertex on no face gets +Y.
void compute_normals(Mesh& mesh);

// The vertices at each place (positions exactly equal, -0 as 0: the copies a file makes of a vertex
// along its UV or material seams): per vertex its place, and per place its first vertex, places
// numbered in the order their first vertices come.
struct Places {
  std::vector<uint32_t> of, first;
};
Places places(const std::vector<glm::vec3>& positions);

// The vertices that share one normal: copies of a vertex at one position (a UV seam's, a
// material border's, which the file splits so that each copy has its own UVs) whose normals in
// `mesh` agree, as a DCC shades a surface smooth across its seams; copies whose normals differ
// (a hard edge) each keep their own. A vertex no other shares is a class of its own. Without
// normals, every copy at a position is of one class.
struct NormalClasses {
  std::vector<uint32_t> of;              // per vertex, its class
  std::vector<uint32_t> first, members;  // per class, its vertices: members[first[c] .. first[c + 1])
};
NormalClasses normal_classes(const Mesh& mesh);
// Area-weighted normals, each the sum over its class's vertices' triangles (`classes` of the
// mesh as it was before a deformation moved it): a deformed surface stays smooth across its seams
// where it was, where per copy each side of a seam would take its own side's triangles alone (on
// the heavy sketch's human.zae, copies 25 degrees apart at the median, up to 160).
void compute_normals(Mesh& mesh, const NormalClasses& classes);

// A vertex colour as the formats other than glTF hold it (sRGB-encoded, as painted; Blender's
// FBX, PLY and OBJ colours) as glTF's linear one, and back; alpha is linear in both. Out of 0 to 1,
// or NaN, clamped first (NaN as 1).
glm::vec4 srgb_to_linear(glm::vec4 c);
glm::vec4 linear_to_srgb(glm::vec4 c);
glm::vec4 clamp_colour(glm::vec4 c);

// A triangle of a file placed by a matrix that mirrors (its determinant negative: a node scaled
// -1 on an axis, a left shoe made from the right one) winds the other way once placed, and faces
// inward; glTF says so of a node's transform, and FBX and Collada files are made the same way.
// Its corners in the order that faces out again, where `mirrored`.
inline glm::uvec3 mirrored_winding(glm::uvec3 t, bool mirrored) { return mirrored ? glm::uvec3(t.x, t.z, t.y) : t; }

}  // namespace scaffold
