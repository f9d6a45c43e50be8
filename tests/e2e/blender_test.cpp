// scaffold — end-to-end tests. SPDX-License-Identifier: MIT
// What SaveMesh writes as FBX, read by Blender's own importer (Debian's Blender 3.4, which
// .ci/setup installs), as a TD takes a reshaped character into Blender: its objects and size, its
// armature and weights, its shape keys, and its animation playing as scaffold plays it.
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <filesystem>
#include <fstream>
#include <map>
#include <nlohmann/json.hpp>
#include <set>

#include "nodes/deform/rig.h"
#include "nodes/mesh/mesh_io.h"
#include "nodes/render/image_plugin.h"
#include "test_util.h"

namespace scaffold {
namespace {
using test::quote;

const std::string kModels = "/usr/share/assimp/models/";

// A mesh's height in metres (its extent along its +Y, in its file's unit).
double height(const Mesh& m) {
  float lo = 1e30f, hi = -1e30f;
  for (const auto& p : m.positions) lo = std::min(lo, p.y), hi = std::max(hi, p.y);
  return double(hi - lo) * m.metres_per_unit;
}

// Runs the graph `text` in `dir` (its outputs land there); fails the test if the run fails.
void run_graph(const test::TempDir& dir, const std::string& text) {
  const std::string g = dir.write("g.graph", text);
  const auto run = test::scaffold("run " + quote(g) + " --cache " + quote(dir.file("cache")));
  ASSERT_EQ(run.exit_code, 0) << run.err;
}

// Blender's reading of `file` (.fbx, .glb: tests/e2e/blender_import.py), with each bone's head at `times`.
nlohmann::json blender_reads(const std::string& file, const std::string& times = "") {
  const std::string out = file + ".blender.json";
  const auto r = test::run_command("blender -b --factory-startup --python " + quote(std::string(SCAFFOLD_SOURCE_DIR) + "/tests/e2e/blender_import.py") +
                                   " -- " + quote(file) + " " + quote(out) + " " + times);
  if (r.exit_code != 0 || !std::filesystem::exists(out)) {
    ADD_FAILURE() << "Blender did not run (.ci/setup installs it): " << r.err.substr(0, 2000);
    return nlohmann::json::object();
  }
  return nlohmann::json::parse(test::read(out));
}

// How far, at most, what Blender plays of a file (blender_reads at `times`) is from what scaffold
// plays of `mesh`, in metres: each bone's head from its joint, and the evaluated meshes' extent
// from the skinned mesh's (scaffold's +Y up is Blender's +Z, its +Z Blender's -Y).
struct Apart {
  double bones = 0, extent = 0;
};
Apart blender_apart(const Mesh& mesh, const nlohmann::json& b, const std::vector<std::string>& times) {
  Apart worst;
  const float unit = float(mesh.metres_per_unit);
  auto blender = [unit](glm::vec3 p) { return unit * glm::vec3(p.x, -p.z, p.y); };
  for (const std::string& t : times) {
    const auto pose = deform::pose_at(*mesh.skin, mesh.animations.at(0), std::stof(t));
    const auto& bones = b["poses"][t]["bones"];
    for (size_t j = 0; j < mesh.skin->joint_count(); ++j) {
      const std::string& name = mesh.skin->joint_names[j];
      if (!bones.contains(name)) {
        ADD_FAILURE() << "Blender has no bone " << name;
        return Apart{1e9, 1e9};
      }
      const glm::vec3 q(bones[name][0].get<float>(), bones[name][1].get<float>(), bones[name][2].get<float>());
      worst.bones = std::max(worst.bones, double(glm::length(blender(glm::vec3(pose[j][3])) - q)));
    }
    glm::vec3 lo(1e30f), hi(-1e30f);
    for (const glm::vec3& p : deform::skinned(mesh, pose)) lo = glm::min(lo, blender(p)), hi = glm::max(hi, blender(p));
    const auto& e = b["poses"][t]["extent"];
    for (int k = 0; k < 3; ++k)
      worst.extent = std::max({worst.extent, std::abs(double(lo[k]) - e[k].get<double>()), std::abs(double(hi[k]) - e[k + 3].get<double>())});
  }
  return worst;
}

void expect_blender_plays_bcn(const std::string& file);

TEST(Blender, ImportsAReshapedRiggedAnimatedCharactersFbxAndGlb) {
  // BCN_Epileptic.X reshaped to the posed sketch, as graphs/rigged.graph does it, saved as FBX
  // and as .glb.
  test::TempDir dir;
  const std::string src = std::string(SCAFFOLD_SOURCE_DIR) + "/graphs/";
  run_graph(dir, "format = 1\n"
                                             "mesh = LoadMesh(path = \"" + kModels + "X/BCN_Epileptic.X\")\n"
                                             "parts = Segment(mesh = mesh, anatomy = \"humanoid16\", method = \"skin\")\n"
                                             "hulls = Hull(mesh = mesh, parts = parts, samples = 64)\n"
                                             "source = FitVector(outlines = hulls)\n"
                                             "sketch = LoadSketch(path = \"" + src + "sketches/posed.svg\", anatomy = \"humanoid16\", fit = \"height\",\n"
                                             "                    target_mesh = mesh, target_parts = parts)\n"
                                             "target = FitVector(outlines = sketch)\n"
                                             "zones = ZoneRules(path = \"humanoid16\", anatomy = \"humanoid16\")\n"
                                             "warped = StWarp(mesh = mesh, parts = parts, source = source, target = target, zones = zones, outlines = sketch)\n"
                                             "SaveMesh(mesh = warped, path = \"rigged.fbx\")\n"
                                             "SaveMesh(mesh = warped, path = \"rigged.glb\")\n");
  if (HasFatalFailure()) return;
  for (const char* file : {"rigged.fbx", "rigged.glb"}) {
    SCOPED_TRACE(file);
    expect_blender_plays_bcn(dir.file(file));
  }
}

// What Blender's importer makes of BCN reshaped and saved as `file` (.fbx or .glb).
void expect_blender_plays_bcn(const std::string& file) {
  const auto b = blender_reads(file, "0.5 1.2 2.0");
  ASSERT_TRUE(b.value("imported", false)) << b.dump().substr(0, 500);
  // Its three objects, named as the file named them, on one armature of 54 bones, each vertex's
  // weights summing to 1, the rest pose the reshaped mesh (the armature moves nothing at rest).
  std::set<std::string> names;
  for (const auto& o : b["objects"]) {
    names.insert(o["name"].get<std::string>());
    EXPECT_GT(o["groups"].get<int>(), 0) << o["name"];
    EXPECT_NEAR(o["weight_sum"][0].get<double>(), 1.0, 1e-3) << o["name"];
    EXPECT_NEAR(o["weight_sum"][1].get<double>(), 1.0, 1e-3) << o["name"];
  }
  EXPECT_EQ(names, (std::set<std::string>{"Torso", "Head", "Legs"}));
  EXPECT_EQ(b["bones"], 54);
  EXPECT_LT(b["rest_moved"].get<double>(), 1e-4);
  ASSERT_EQ(b["actions"].size(), 1u);
  EXPECT_NE(b["actions"][0].get<std::string>().find("Epileptisch"), std::string::npos);
  // The animation: each bone's head where scaffold puts that joint at that moment (scaffold's +Y
  // up is Blender's +Z, its +Z Blender's -Y).
  const auto mesh = load_mesh(file);
  ASSERT_TRUE(mesh->skin);
  const Apart apart = blender_apart(*mesh, b, {"0.5", "1.2", "2.0"});
  EXPECT_LT(apart.bones, 1e-3) << "metres, the farthest a bone is from where scaffold puts its joint";
  EXPECT_LT(apart.extent, 1e-3) << "metres, the farthest the mesh's extent is from scaffold's";
}

TEST(Blender, ImportsShapeKeysMaterialsAndTheCharactersSize) {
  // Each written as FBX and as .glb, and each read by Blender's importer for it.
  test::TempDir dir;
  run_graph(dir, "format = 1\n"
                                             "cube = LoadMesh(path = \"" + kModels + "glTF2/glTF-Sample-Models/AnimatedMorphCube-glTF/AnimatedMorphCube.gltf\")\n"
                                             "human = LoadMesh(path = \"" + kModels + "Collada/human.zae\")\n"
                                             "cubes = LoadMesh(path = \"" + kModels + "FBX/cubes_nonames.fbx\")\n"
                                             "SaveMesh(mesh = cube, path = \"cube.fbx\")\n"
                                             "SaveMesh(mesh = cube, path = \"cube.glb\")\n"
                                             "SaveMesh(mesh = human, path = \"human.fbx\")\n"
                                             "SaveMesh(mesh = human, path = \"human.glb\")\n"
                                             "SaveMesh(mesh = cubes, path = \"cubes.glb\")\n");
  if (HasFatalFailure()) return;
  const auto cube = load_mesh(kModels + "glTF2/glTF-Sample-Models/AnimatedMorphCube-glTF/AnimatedMorphCube.gltf");
  const auto human = load_mesh(kModels + "Collada/human.zae");
  for (const char* ext : {".fbx", ".glb"}) {
    SCOPED_TRACE(ext);
    // The cube's two blend shapes are shape keys, each moving the vertices it moves in scaffold.
    const auto c = blender_reads(dir.file(std::string("cube") + ext), "0.5 1.0 2.0 3.3");
    ASSERT_TRUE(c.value("imported", false)) << c.dump().substr(0, 500);
    // And its animation of their weights (a face talking) plays as scaffold plays it.
    const MorphWeights& w = cube->animations.at(0).weights;
    const size_t S = cube->morphs.size();
    for (const char* t : {"0.5", "1.0", "2.0", "3.3"}) {
      const KeySpan at = key_span(w.times, std::stof(t), w.step);
      for (size_t k = 0; k < S; ++k) {
        const float want = (1 - at.f) * w.values[at.a * S + k] + at.f * w.values[at.b * S + k];
        ASSERT_TRUE(c["poses"][t]["shapes"].contains(cube->morphs[k].name)) << t << " s: " << c["poses"][t].dump();
        EXPECT_NEAR(c["poses"][t]["shapes"][cube->morphs[k].name].get<double>(), want, 1e-4) << cube->morphs[k].name << " at " << t << " s";
      }
    }
    ASSERT_EQ(c["objects"].size(), 1u);
    const auto& keys = c["objects"][0]["shape_keys"];
    ASSERT_EQ(keys.size(), cube->morphs.size());
    for (size_t k = 0; k < cube->morphs.size(); ++k) {
      EXPECT_EQ(keys[k]["name"], cube->morphs[k].name);
      size_t moved = 0;
      for (const auto& d : cube->morphs[k].positions) moved += glm::length(d) > 1e-6f;
      EXPECT_EQ(keys[k]["moved"].get<size_t>(), moved) << cube->morphs[k].name;
    }
    // human.zae: its two objects with their materials and the eyes' texture, 1.66 m tall as in
    // the file (metres), not 1.66 cm; in the .glb, under an empty named after the file.
    const auto h = blender_reads(dir.file(std::string("human") + ext));
    ASSERT_TRUE(h.value("imported", false)) << h.dump().substr(0, 500);
    std::set<std::string> names;
    for (const auto& o : h["objects"]) {
      names.insert(o["name"].get<std::string>());
      EXPECT_GE(o["materials"].get<int>(), 1) << o["name"];
    }
    EXPECT_EQ(names, std::set<std::string>(human->component_names.begin(), human->component_names.end()));
    if (std::string(ext) == ".glb") {
      EXPECT_EQ(h["empties"], nlohmann::json({"human"}));
    }
    EXPECT_GE(h["images"].get<int>(), 1);
    EXPECT_NEAR(h["extent"][5].get<double>() - h["extent"][2].get<double>(), height(*human), 1e-3);
  }
  // A character in centimetres (an FBX's UnitScaleFactor 1) is, in Blender, the size it was.
  const auto cm = load_mesh(kModels + "FBX/cubes_nonames.fbx");
  const auto m = blender_reads(dir.file("cubes.glb"));
  ASSERT_TRUE(m.value("imported", false)) << m.dump().substr(0, 500);
  EXPECT_NEAR(m["extent"][5].get<double>() - m["extent"][2].get<double>(), height(*cm), 1e-4) << "metres";
}

TEST(Blender, ACharacterBlenderExportsLoadsAtItsSizeWithItsRigAndAnimation) {
  // BCN_Epileptic.X through SaveMesh's FBX into Blender and out of Blender's own FBX exporter:
  // what LoadMesh reads of that is the character it was, in the file's centimetres, its rig and
  // its animation at every moment where they were.
  test::TempDir dir;
  const auto bcn = load_mesh(kModels + "X/BCN_Epileptic.X");
  const std::string ours = dir.file("bcn.fbx"), theirs = dir.file("bcn.blender.fbx");
  std::ofstream(ours, std::ios::binary) << encode_mesh(*bcn, nullptr, ours).bytes;
  const auto r = test::run_command("blender -b --factory-startup --python " + quote(std::string(SCAFFOLD_SOURCE_DIR) + "/tests/e2e/blender_export.py") +
                                   " -- " + quote(ours) + " " + quote(theirs));
  ASSERT_TRUE(std::filesystem::exists(theirs)) << "Blender did not run (.ci/setup installs it): " << r.err.substr(0, 2000);
  EXPECT_NE(test::read(theirs).find("Blender (stable FBX IO)"), std::string::npos);
  const auto back = load_mesh(theirs);
  EXPECT_DOUBLE_EQ(back->metres_per_unit, 0.01) << "Blender writes centimetres";
  ASSERT_EQ(back->vertex_count(), bcn->vertex_count());
  ASSERT_TRUE(back->skin);
  ASSERT_EQ(back->animations.size(), 1u);
  EXPECT_NEAR(height(*back), height(*bcn), 1e-4);
  std::map<std::string, size_t> joint;
  for (size_t j = 0; j < back->skin->joint_count(); ++j) joint[back->skin->joint_names[j]] = j;
  double worst = 0;
  for (float t : {0.0f, 0.5f, 1.25f, 2.0f}) {  // at Blender's frames, which its exporter keys
    const auto want = deform::pose_at(*bcn->skin, bcn->animations[0], t), got = deform::pose_at(*back->skin, back->animations[0], t);
    for (size_t j = 0; j < bcn->skin->joint_count(); ++j) {
      const auto it = joint.find(bcn->skin->joint_names[j]);
      ASSERT_NE(it, joint.end()) << bcn->skin->joint_names[j];
      worst = std::max(worst, double(glm::length(float(back->metres_per_unit) * glm::vec3(got[it->second][3]) - glm::vec3(want[j][3]))));
    }
  }
  EXPECT_LT(worst, 1e-4) << "metres, the farthest a joint is from where it was";
  // Blender's armature is scaled 100, in centimetres: SaveMesh's .glb of what LoadMesh read plays
  // in Blender as scaffold plays it.
  const std::string glb = dir.file("bcn.blender.glb");
  std::ofstream(glb, std::ios::binary) << encode_mesh(*back, nullptr, glb).bytes;
  const auto b = blender_reads(glb, "0.5 1.25");
  ASSERT_TRUE(b.value("imported", false)) << b.dump().substr(0, 500);
  const Apart apart = blender_apart(*back, b, {"0.5", "1.25"});
  EXPECT_LT(apart.bones, 1e-3) << "metres, the farthest a bone is from where scaffold puts its joint";
  EXPECT_LT(apart.extent, 1e-3) << "metres, the farthest the mesh's extent is from scaffold's";
}

TEST(Blender, AnFbxAnimationIsReadAsBlenderPlaysIt) {
  // A Blender FBX's chains of bones: every bone Blender makes of it (but the leaf bones Blender's
  // exporter adds at each chain's end) is a joint, Bone.001 too, which no vertex is weighted to
  // (Assimp makes no bone of it; LoadMesh takes it as a joint between two), and at each moment
  // every joint is where Blender's own importer puts its bone.
  const std::string file = kModels + "FBX/animation_with_skeleton.fbx";
  test::TempDir dir;
  const std::string copy = dir.file("chain.fbx");
  std::filesystem::copy_file(file, copy);
  const auto b = blender_reads(copy, "0.0 0.25 0.5 0.75");
  ASSERT_TRUE(b.value("imported", false)) << b.dump().substr(0, 500);
  const auto mesh = load_mesh(file);
  ASSERT_TRUE(mesh->skin);
  const auto& names = mesh->skin->joint_names;
  for (const auto& [bone, head] : b["poses"]["0.0"]["bones"].items())
    if (!bone.ends_with("_end")) {
      EXPECT_NE(std::find(names.begin(), names.end(), bone), names.end()) << bone;
    }
  const std::vector<std::string> times{"0.0", "0.25", "0.5", "0.75"};
  EXPECT_LT(blender_apart(*mesh, b, times).bones, 1e-3) << "metres, the farthest a bone is from where Blender puts it";
  // Its rest pose is not the pose it was bound in, and its armature is scaled 100, as Blender's
  // FBX exporter scales one in centimetres: written again as FBX and as .glb, it plays in Blender
  // as scaffold plays it, its bones and its mesh (before the writers took the scale off the bones,
  // Blender bent the chain's first half metres out of place at the clip's start).
  for (const char* ext : {".fbx", ".glb"}) {
    SCOPED_TRACE(ext);
    const std::string out = dir.file(std::string("ours") + ext);
    std::ofstream(out, std::ios::binary) << encode_mesh(*mesh, nullptr, out).bytes;
    const auto ours = blender_reads(out, "0.0 0.25 0.5 0.75");
    ASSERT_TRUE(ours.value("imported", false)) << ours.dump().substr(0, 500);
    const Apart apart = blender_apart(*mesh, ours, times);
    EXPECT_LT(apart.bones, 1e-3) << "metres, the farthest a bone is from where scaffold puts its joint";
    EXPECT_LT(apart.extent, 1e-3) << "metres, the farthest the mesh's extent is from scaffold's";
    // Its vertices bound to five or six bones are so in Blender too (the .glb's second set of
    // joints and weights read), and skinned by them as scaffold skins them (the extent above).
    int most = 0;
    for (const auto& o : ours["objects"]) most = std::max(most, o.value("influences", 0));
    EXPECT_EQ(most, 6);
  }
}

// A material's glow (a character's eyes), brighter than 1 as an .mtl's Ke or a glTF's strength may
// make it, is in Blender what it was: Debian 12's Assimp writes an FBX's glow as the old
// `Emissive`, which Blender's importer does not read, and SaveMesh adds the `EmissiveColor` and
// `EmissiveFactor` it reads.
TEST(Blender, AnFbxMaterialsGlowIsBlendersEmission) {
  test::TempDir dir;
  Mesh m;
  for (glm::vec3 p : {glm::vec3(0, 0, 0), glm::vec3(1, 0, 0), glm::vec3(0, 1, 0)}) m.positions.push_back(p);
  m.triangles.emplace_back(0, 1, 2);
  Material eyes;
  eyes.name = "eyes";
  eyes.set_glow(glm::vec3(2, 1, 0.5f));
  m.materials = {eyes};
  m.triangle_materials = {0};
  const std::string fbx = dir.file("eyes.fbx");
  dir.write("eyes.fbx", encode_mesh(m, nullptr, fbx).bytes);
  const nlohmann::json b = blender_reads(fbx);
  ASSERT_TRUE(b.contains("glows") && b["glows"].contains("eyes")) << b.dump().substr(0, 2000);
  const auto& glow = b["glows"]["eyes"];
  for (int k = 0; k < 3; ++k) EXPECT_NEAR(glow[k].get<double>(), (std::vector<double>{1, 0.5, 0.25})[k], 1e-4) << glow.dump();
  EXPECT_NEAR(glow[3].get<double>(), 2, 1e-4) << glow.dump();
}

TEST(Blender, AnObjsNormalMapAndTexturePlacementGoThroughBlenderAndBack) {
  // A TD's OBJ: a tiled colour texture (map_Kd -s 2 4 1 -o 0.25 0.5) and a normal map
  // (map_Bump -bm 1.5). Written by SaveMesh, Blender's importer reads them as its mapping node and
  // Normal Map node; exported by Blender, LoadMesh reads them back as they went in.
  test::TempDir dir;
  const std::string colour = render::encode_png({1, 0, 0, 0, 0, 1}, 2, 1), normal = render::encode_png({0.5f, 0.5f, 1, 0.6f, 0.4f, 1}, 2, 1);
  dir.write("skin.png", colour);
  dir.write("skin_n.png", normal);
  dir.write("quad.mtl", "newmtl skin\nKd 1 1 1\nmap_Kd -s 2 4 1 -o 0.25 0.5 skin.png\nmap_Bump -bm 1.5 skin_n.png\n");
  dir.write("quad.obj", "mtllib quad.mtl\nv 0 0 0\nv 1 0 0\nv 1 1 0\nv 0 1 0\nvt 0 0\nvt 1 0\nvt 1 1\nvt 0 1\nvn 0 0 1\n"
                        "usemtl skin\nf 1/1/1 2/2/1 3/3/1\nf 1/1/1 3/3/1 4/4/1\n");
  const auto m = load_mesh(dir.file("quad.obj"));
  const std::string ours = dir.file("ours.obj"), json = dir.file("blender.json"), theirs = dir.file("theirs.obj");
  const EncodedMesh e = encode_mesh(*m, nullptr, ours);
  for (const auto& [name, bytes] : e.beside) dir.write(name, bytes);
  dir.write("ours.obj", e.bytes);
  const auto r = test::run_command("blender -b --factory-startup --python " + quote(std::string(SCAFFOLD_SOURCE_DIR) + "/tests/e2e/blender_obj.py") +
                                   " -- " + quote(ours) + " " + quote(json) + " " + quote(theirs));
  ASSERT_TRUE(std::filesystem::exists(json) && std::filesystem::exists(theirs)) << "Blender did not run (.ci/setup installs it): " << r.err.substr(0, 2000);
  bool mapped = false;
  const nlohmann::json read = nlohmann::json::parse(test::read(json));
  for (const auto& [name, material] : read["materials"].items()) {
    if (material["mapping"].is_null()) continue;
    mapped = true;
    EXPECT_NEAR(material["mapping"]["location"][0].get<double>(), 0.25, 1e-6) << name;
    EXPECT_NEAR(material["mapping"]["location"][1].get<double>(), 0.5, 1e-6) << name;
    EXPECT_NEAR(material["mapping"]["scale"][0].get<double>(), 2, 1e-6) << name;
    EXPECT_NEAR(material["mapping"]["scale"][1].get<double>(), 4, 1e-6) << name;
    EXPECT_NEAR(material["normal_strength"].get<double>(), 1.5, 1e-6) << name;
  }
  EXPECT_TRUE(mapped) << test::read(json);
  const auto back = load_mesh(theirs);
  const Material* skin = nullptr;
  for (const auto& material : back->materials)
    if (material.base_texture.bytes == colour) skin = &material;
  ASSERT_NE(skin, nullptr) << test::read(dir.file("theirs.mtl"));
  EXPECT_EQ(skin->base_texture.scale, glm::vec2(2, 4));
  EXPECT_EQ(skin->base_texture.offset, glm::vec2(0.25f, -3.5f));
  EXPECT_EQ(skin->normal.bytes, normal);
  EXPECT_FLOAT_EQ(skin->normal_scale, 1.5f);
}

}  // namespace
}  // namespace scaffold
