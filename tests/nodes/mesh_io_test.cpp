// scaffold — tests. SPDX-License-Identifier: MIT
// Mesh I/O over real files: round trips (a skinned one included), every written .glb through the
// Khronos validator, the axis conversion, and clear errors for bad files.
#include <gtest/gtest.h>
#include <glm/gtc/matrix_transform.hpp>
#include <glm/gtc/quaternion.hpp>
#include <nlohmann/json.hpp>
#include <thread>
#include <atomic>

#include <algorithm>
#include <bit>
#include <cmath>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <functional>
#include <map>
#include <sstream>
#include <set>
#include <tuple>

#include "graph/serialize.h"
#include "nodes/deform/morphs.h"
#include "nodes/deform/rig.h"
#include "nodes/mesh/fbx_curves.h"
#include "nodes/mesh/mesh_io.h"
#include "nodes/render/image_plugin.h"
#include "test_util.h"

namespace scaffold {
namespace {
namespace fs = std::filesystem;
using test::TempDir;

const std::string kModels = "/usr/share/assimp/models/";

// Runs the Khronos glTF validator; returns its error count (and prints its messages on failure: any
// error, or a warning other than those `allowed`).
int validator_errors(const std::string& path, const std::set<std::string>& allowed = {}) {
  auto r = test::run_command("node " + test::quote(SCAFFOLD_VALIDATOR) + " " + test::quote(path));
  if (r.out.empty()) {
    ADD_FAILURE() << "validator did not run: " << r.err;
    return -1;
  }
  auto j = nlohmann::json::parse(r.out.substr(0, r.out.find('\n')));
  bool unexpected = j["errors"].get<int>() != 0;
  for (const auto& message : j["messages"]) unexpected |= message.get<std::string>().rfind("warning ", 0) == 0 && !allowed.count(message.get<std::string>());
  if (unexpected) ADD_FAILURE() << r.out;
  return j["errors"].get<int>();
}

// A .glb's two chunks: its JSON and its binary buffer.
struct Glb {
  nlohmann::json json;
  std::string bin;
};
Glb read_glb(const std::string& path) {
  const std::string b = test::read(path);
  uint32_t len = 0, bin = 0;
  std::memcpy(&len, b.data() + 12, 4);
  Glb g{nlohmann::json::parse(b.substr(20, len)), {}};
  if (b.size() >= 28 + len) {
    std::memcpy(&bin, b.data() + 20 + len, 4);
    g.bin = b.substr(28 + len, bin);
  }
  return g;
}
nlohmann::json glb_json(const std::string& path) { return read_glb(path).json; }
// Writes `g` as a .glb, each chunk padded to four bytes as the container wants.
void write_glb(Glb g, const std::string& path) {
  g.json["buffers"][0]["byteLength"] = g.bin.size();
  std::string json = g.json.dump();
  json.append((4 - json.size() % 4) % 4, ' ');
  g.bin.append((4 - g.bin.size() % 4) % 4, '\0');
  auto u32 = [](uint32_t v) { return std::string(reinterpret_cast<const char*>(&v), 4); };
  const std::string out = "glTF" + u32(2) + u32(static_cast<uint32_t>(28 + json.size() + g.bin.size())) + u32(static_cast<uint32_t>(json.size())) +
                          "JSON" + json + u32(static_cast<uint32_t>(g.bin.size())) + std::string("BIN\0", 4) + g.bin;
  std::ofstream(path, std::ios::binary) << out;
}

Material material(const std::string& name, glm::vec4 colour, const std::string& image = "", const std::string& mime = "") {
  Material m;
  m.name = name, m.base_color = colour, m.base_texture.bytes = image, m.base_texture.mime = mime;
  return m;
}

// Debian's textured glTF box, its buffer and image copied into `dir`, as JSON for a test to alter
// and write beside them.
nlohmann::json box_gltf(const TempDir& dir) {
  const std::string box = kModels + "glTF2/BoxTextured-glTF/";
  for (const char* f : {"BoxTextured0.bin", "CesiumLogoFlat.png"}) fs::copy_file(box + f, dir.file(f));
  return nlohmann::json::parse(test::read(box + "BoxTextured.gltf"));
}

// Writes the mesh and what goes beside it (an OBJ's .mtl and textures), as SaveMesh does.
void save(const Mesh& m, const std::string& path, const Parts* parts = nullptr, FbxForm fbx = FbxForm::Binary) {
  const EncodedMesh e = encode_mesh(m, parts, path, {}, fbx);
  for (const auto& [name, bytes] : e.beside) std::ofstream(std::filesystem::path(path).parent_path() / name, std::ios::binary) << bytes;
  std::ofstream(path, std::ios::binary) << e.bytes;
}

TEST(MeshIO, SkinnedBCNEpilepticSurvivesGlbRoundTrip) {
  TempDir dir;
  auto m = load_mesh(kModels + "X/BCN_Epileptic.X");
  ASSERT_TRUE(m->skin);
  EXPECT_EQ(m->skin->joint_count(), 54u);
  EXPECT_EQ(m->vertex_count(), 3014u);
  // At rest it stands: +Y up, about 1.8 tall, wider (X) than deep (Z).
  glm::vec3 lo(1e9), hi(-1e9);
  for (const auto& p : m->positions) lo = glm::min(lo, p), hi = glm::max(hi, p);
  EXPECT_GT(hi.y - lo.y, 2.5f * (hi.z - lo.z));
  EXPECT_GT(hi.y - lo.y, hi.x - lo.x);

  const std::string glb = dir.file("bcn.glb");
  save(*m, glb);
  EXPECT_EQ(validator_errors(glb), 0);
  auto back = load_mesh(glb);
  ASSERT_TRUE(back->skin);
  ASSERT_EQ(back->skin->joint_count(), 54u);
  EXPECT_EQ(back->skin->joint_names, m->skin->joint_names);
  EXPECT_EQ(back->skin->parents, m->skin->parents);
  ASSERT_EQ(back->vertex_count(), m->vertex_count());
  ASSERT_EQ(back->triangles.size(), m->triangles.size());
  double worst_pos = 0, worst_w = 0;
  for (size_t v = 0; v < m->vertex_count(); ++v) {
    worst_pos = std::max<double>(worst_pos, glm::length(back->positions[v] - m->positions[v]));
    // Compare weights per joint, whatever slot order they come in.
    for (int k = 0; k < 4; ++k) {
      const float w = m->skin->weights[v][k];
      if (w <= 0) continue;
      float got = 0;
      for (int q = 0; q < 4; ++q)
        if (back->skin->joints[v][q] == m->skin->joints[v][k]) got += back->skin->weights[v][q];
      worst_w = std::max<double>(worst_w, std::abs(got - w));
    }
  }
  EXPECT_LT(worst_pos, 1e-4);
  EXPECT_LT(worst_w, 1e-5);
  for (size_t j = 0; j < 54; ++j)
    EXPECT_LT(glm::length(glm::vec3(back->skin->rest_world[j][3] - m->skin->rest_world[j][3])), 1e-4) << m->skin->joint_names[j];
}

TEST(MeshIO, AGltfRigOfEightInfluencesGoesThroughWhole) {
  // A game rig of more than four influences a vertex (JOINTS_1 and WEIGHTS_1 beside the first set,
  // as engines' exporters write them): BCN_Epileptic's .glb with each vertex's own weights moved
  // into the second set and, where none of them is under 0.01, four weak ones (0.0001 each, on
  // other joints) in the first. Each vertex's four strongest, whichever set holds them, are the
  // ones the nodes read, their sum one: its own joints at their weights, not the first set's. All
  // eight are kept, and written again as two sets (validator clean) that read back the same; a
  // third set is more than a vertex keeps, and the load says so.
  TempDir dir;
  const auto m = load_mesh(kModels + "X/BCN_Epileptic.X");
  save(*m, dir.file("bcn.glb"));
  Glb g = read_glb(dir.file("bcn.glb"));
  auto add = [&](const std::string& bytes, int component, const char* type, size_t count) {
    g.bin.append((4 - g.bin.size() % 4) % 4, '\0');
    g.json["bufferViews"].push_back({{"buffer", 0}, {"byteOffset", g.bin.size()}, {"byteLength", bytes.size()}});
    g.bin += bytes;
    g.json["accessors"].push_back({{"bufferView", g.json["bufferViews"].size() - 1}, {"componentType", component}, {"count", count}, {"type", type}});
    return g.json["accessors"].size() - 1;
  };
  auto data = [&](int accessor) {
    const auto& a = g.json["accessors"][accessor];
    const auto& view = g.json["bufferViews"][a["bufferView"].get<int>()];
    return g.bin.substr(view.value("byteOffset", size_t(0)) + a.value("byteOffset", size_t(0)), view["byteLength"].get<size_t>());
  };
  size_t eights = 0;  // vertices given eight influences
  for (auto& mesh : g.json["meshes"])
    for (auto& prim : mesh["primitives"]) {
      auto& at = prim["attributes"];
      ASSERT_EQ(g.json["accessors"][at["JOINTS_0"].get<int>()]["componentType"], 5123);  // scaffold writes them unsigned short
      ASSERT_EQ(g.json["accessors"][at["WEIGHTS_0"].get<int>()]["componentType"], 5126);
      const size_t count = g.json["accessors"][at["WEIGHTS_0"].get<int>()]["count"];
      const std::string joints = data(at["JOINTS_0"]), weights = data(at["WEIGHTS_0"]);
      std::vector<float> strong(4 * count), weak(4 * count, 0.0f);
      std::memcpy(strong.data(), weights.data(), 16 * count);
      for (size_t v = 0; v < count; ++v)
        if (std::all_of(&strong[4 * v], &strong[4 * v] + 4, [](float w) { return w == 0 || w > 0.01f; }))
          std::fill(&weak[4 * v], &weak[4 * v] + 4, 1e-4f), ++eights;
      std::vector<uint16_t> own(4 * count), other(4 * count);
      std::memcpy(own.data(), joints.data(), 8 * count);
      for (size_t v = 0; v < count; ++v)
        for (int k = 0; k < 4; ++k) {  // four joints none of the vertex's own
          uint16_t j = static_cast<uint16_t>(k);
          while (std::find(&own[4 * v], &own[4 * v] + 4, j) != &own[4 * v] + 4 ||
                 std::find(&other[4 * v], &other[4 * v] + k, j) != &other[4 * v] + k)
            ++j;
          other[4 * v + k] = j;
        }
      auto bytes = [](const auto& values) { return std::string(reinterpret_cast<const char*>(values.data()), values.size() * sizeof(values[0])); };
      at["JOINTS_1"] = add(joints, 5123, "VEC4", count);
      at["WEIGHTS_1"] = add(bytes(strong), 5126, "VEC4", count);
      at["JOINTS_0"] = add(bytes(other), 5123, "VEC4", count);
      at["WEIGHTS_0"] = add(bytes(weak), 5126, "VEC4", count);
    }
  ASSERT_GT(eights, 100u);
  write_glb(g, dir.file("eight.glb"));
  std::vector<std::string> not_kept;
  const auto eight = load_mesh(dir.file("eight.glb"), {}, nullptr, &not_kept);
  EXPECT_TRUE(not_kept.empty()) << not_kept[0];
  const auto back = load_mesh(dir.file("bcn.glb"));
  ASSERT_TRUE(eight->skin && back->skin);
  ASSERT_EQ(eight->vertex_count(), back->vertex_count());
  double worst_w = 0, worst_pos = 0;
  for (size_t v = 0; v < back->vertex_count(); ++v) {
    worst_pos = std::max<double>(worst_pos, glm::length(eight->positions[v] - back->positions[v]));
    for (int k = 0; k < 4; ++k) {
      if (back->skin->weights[v][k] <= 0) continue;
      float got = 0;
      for (int q = 0; q < 4; ++q)
        if (eight->skin->joints[v][q] == back->skin->joints[v][k]) got += eight->skin->weights[v][q];
      worst_w = std::max<double>(worst_w, std::abs(got - back->skin->weights[v][k]));
    }
  }
  EXPECT_LT(worst_w, 5e-4);
  EXPECT_LT(worst_pos, 1e-3);
  // Each vertex's eight influences, each its share of all of them.
  auto all_eight = [](const Skin& s, size_t v) {
    std::map<int, float> out;
    for (int k = 0; k < 4; ++k) {
      if (s.weights[v][k] > 0) out[s.joints[v][k]] += s.weights[v][k] * s.four_share(v);
      if (s.eight() && s.more_weights[v][k] > 0) out[s.more_joints[v][k]] += s.more_weights[v][k];
    }
    return out;
  };
  ASSERT_TRUE(eight->skin->eight());
  size_t whole = 0;  // vertices given eight whose eight are all kept: own joints and four weak ones
  for (size_t v = 0; v < eight->vertex_count(); ++v) {
    const auto got = all_eight(*eight->skin, v);
    size_t weak = 0;
    for (auto [joint, w] : got) weak += std::abs(w - 1e-4f / (1 + 4e-4f)) < 1e-6f;
    whole += weak == 4;
  }
  EXPECT_EQ(whole, eights);
  // Written again: two sets, read back the same, and posed the same by all eight.
  save(*eight, dir.file("again.glb"));
  EXPECT_EQ(validator_errors(dir.file("again.glb")), 0);
  EXPECT_TRUE(glb_json(dir.file("again.glb"))["meshes"][0]["primitives"][0]["attributes"].contains("WEIGHTS_1"));
  const auto again = load_mesh(dir.file("again.glb"));
  ASSERT_TRUE(again->skin && again->skin->eight());
  for (size_t v = 0; v < eight->vertex_count(); ++v) {
    const auto want = all_eight(*eight->skin, v), got = all_eight(*again->skin, v);
    ASSERT_EQ(got.size(), want.size()) << v;
    for (auto [joint, w] : want) ASSERT_NEAR(got.count(joint) ? got.at(joint) : -1, w, 1e-6f) << v;
  }
  ASSERT_FALSE(eight->animations.empty());
  const auto pose = deform::pose_at(*eight->skin, eight->animations[0], 1.2f);
  const auto a = deform::skinned(*eight, pose), b = deform::skinned(*again, deform::pose_at(*again->skin, again->animations[0], 1.2f));
  for (size_t v = 0; v < a.size(); ++v) ASSERT_LT(glm::length(a[v] - b[v]), 1e-4f) << v;
  // And through an FBX, by name: Assimp reads back each vertex's eight as bones' weights.
  save(*eight, dir.file("eight.fbx"));
  const auto fbx = load_mesh(dir.file("eight.fbx"));
  ASSERT_TRUE(fbx->skin);
  EXPECT_TRUE(fbx->skin->eight());
  // Debian's FBX/animation_with_skeleton.fbx binds 2,883 of its 4,224 corners to five or six
  // bones (1,515 of its vertices, those at one place joined): they keep them all, through a .glb
  // too.
  const auto chain = load_mesh(kModels + "FBX/animation_with_skeleton.fbx");
  ASSERT_TRUE(chain->skin && chain->skin->eight());
  auto beyond_four = [](const Mesh& m) {
    size_t n = 0;
    for (const auto& w : m.skin->more_weights) n += w.x > 0;
    return n;
  };
  EXPECT_EQ(beyond_four(*chain), 1515u);
  save(*chain, dir.file("chain.glb"));
  EXPECT_EQ(validator_errors(dir.file("chain.glb")), 0);
  const auto chain_back = load_mesh(dir.file("chain.glb"));
  ASSERT_TRUE(chain_back->skin);
  EXPECT_EQ(beyond_four(*chain_back), 1515u);
  for (size_t v = 0; v < chain->vertex_count(); ++v) {
    const auto want = all_eight(*chain->skin, v), got = all_eight(*chain_back->skin, v);
    ASSERT_EQ(got.size(), want.size()) << v;
    for (auto [joint, w] : want) ASSERT_NEAR(got.count(joint) ? got.at(joint) : -1, w, 1e-6f) << v;
  }
  // A third set: a vertex keeps its eight strongest, and the load says what it left out.
  for (auto& mesh : g.json["meshes"])
    for (auto& prim : mesh["primitives"]) {
      auto& at = prim["attributes"];
      at["JOINTS_2"] = at["JOINTS_0"], at["WEIGHTS_2"] = at["WEIGHTS_0"];
    }
  write_glb(g, dir.file("twelve.glb"));
  not_kept.clear();
  load_mesh(dir.file("twelve.glb"), {}, nullptr, &not_kept);
  EXPECT_EQ(not_kept, std::vector<std::string>{"skin weights beyond eight a vertex (JOINTS_2, WEIGHTS_2 and on): each vertex keeps its "
                                               "eight strongest, their sum made one again"});
}

TEST(MeshIO, BCNEpilepticsAnimationGoesIntoTheGlbAndTurnsWithTheAxes) {
  // The artist's animation of BCN_Epileptic.X (3.3 s on its 54 joints) is read, written to the .glb
  // (validator clean) and read back with the same keys; read in other axes, it plays turned with
  // the mesh.
  TempDir dir;
  auto m = load_mesh(kModels + "X/BCN_Epileptic.X");
  ASSERT_TRUE(m->skin);
  ASSERT_EQ(m->animations.size(), 1u);
  const Animation& anim = m->animations[0];
  EXPECT_EQ(anim.name, "Epileptisch");
  EXPECT_EQ(anim.tracks.size(), 54u);
  float end = 0;
  size_t rotations = 0;
  for (const auto& t : anim.tracks) {
    rotations += t.rotations.size();
    if (!t.rotation_times.empty()) end = std::max(end, t.rotation_times.back());
  }
  EXPECT_NEAR(end, 3.3f, 1e-4f) << "15,840 ticks at 4,800 a second";
  EXPECT_GT(rotations, 1000u);
  const std::string glb = dir.file("bcn.glb");
  save(*m, glb);
  EXPECT_EQ(validator_errors(glb), 0);
  auto back = load_mesh(glb);
  ASSERT_TRUE(back->skin);
  ASSERT_EQ(back->animations.size(), 1u);
  const Animation& again = back->animations[0];
  EXPECT_EQ(again.name, anim.name);
  ASSERT_EQ(again.tracks.size(), anim.tracks.size());
  for (size_t k = 0; k < anim.tracks.size(); ++k) {
    const JointTrack &a = anim.tracks[k], &b = again.tracks[k];
    ASSERT_EQ(b.joint, a.joint);
    ASSERT_EQ(b.rotation_times, a.rotation_times) << m->skin->joint_names[a.joint];
    for (size_t i = 0; i < a.rotations.size(); ++i) ASSERT_LT(glm::length(b.rotations[i] - glm::normalize(a.rotations[i])), 1e-6f);
    ASSERT_EQ(b.translations.size(), a.translations.size());
    for (size_t i = 0; i < a.translations.size(); ++i) ASSERT_LT(glm::length(b.translations[i] - a.translations[i]), 1e-5f);
  }
  // A key that is not a number is refused at load, the file named, not carried into a .glb an
  // engine chokes on.
  Mesh broken = *m;
  broken.animations[0].tracks[3].rotations[0].x = std::nanf("");
  save(broken, dir.file("broken.glb"));
  try {
    load_mesh(dir.file("broken.glb"));
    ADD_FAILURE() << "a NaN key was loaded";
  } catch (const std::runtime_error& e) {
    EXPECT_NE(std::string(e.what()).find(dir.file("broken.glb") + ": animation 'Epileptisch' has a key that is not a finite number"), std::string::npos)
        << e.what();
  }
  // Nor is a rotation key of almost no length, which no normalising turns into a rotation (found
  // by fuzzing: read, its .glb was written with a NaN key).
  Glb tiny = read_glb(glb);
  nlohmann::json channel;
  for (const auto& c : tiny.json["animations"][0]["channels"])
    if (channel.is_null() && c["target"]["path"] == "rotation") channel = c;
  ASSERT_FALSE(channel.is_null());
  const auto& output = tiny.json["accessors"][tiny.json["animations"][0]["samplers"][channel["sampler"].get<int>()]["output"].get<int>()];
  const size_t at = tiny.json["bufferViews"][output["bufferView"].get<int>()].value("byteOffset", 0) + output.value("byteOffset", 0);
  const float no_turn[4] = {0, 0, 0, 1e-45f};
  std::memcpy(tiny.bin.data() + at, no_turn, sizeof no_turn);
  write_glb(tiny, dir.file("tiny.glb"));
  const std::string refused = test::error_of([&] { load_mesh(dir.file("tiny.glb")); });
  EXPECT_EQ(refused.rfind(dir.file("tiny.glb") + ": animation 'Epileptisch' has a rotation key of length 1.4013e-45, which is no turn (joint ", 0), 0u)
      << refused;
  // Read Z-up, each moment of it is the same pose turned: the file's +y is scaffold's -z.
  auto turned = load_mesh(kModels + "X/BCN_Epileptic.X", LoadOptions{"+z", "-y"});
  const glm::mat3 c = axis_conversion("+z", "-y");
  for (float time : {0.5f, 1.7f, 3.0f}) {
    const auto a = deform::skinned(*m, deform::pose_at(*m->skin, anim, time));
    const auto b = deform::skinned(*turned, deform::pose_at(*turned->skin, turned->animations[0], time));
    for (size_t v = 0; v < a.size(); ++v) ASSERT_LT(glm::length(c * a[v] - b[v]), 1e-4f) << "at " << time << " s, vertex " << v;
  }
}

TEST(MeshIO, AnAnimatedRootAboveTheJointsIsAJointAndCarriesTheCharacter) {
  // A game rig's root bone, weighted to no vertex, carries the character's travel: Testwuson.X's
  // Root, above its two spine chains, bobs up and down through the run cycle. Its keys were
  // dropped (and said to be), and the bison ran without its bounce. Now it is the joint both
  // chains hang from; the whole body rises and falls with it, in the .glb too.
  TempDir dir;
  auto m = load_mesh(kModels + "X/Testwuson.X");
  ASSERT_TRUE(m->skin);
  const Skin& skin = *m->skin;
  auto joint = [&](const std::string& name) {
    const auto it = std::find(skin.joint_names.begin(), skin.joint_names.end(), name);
    return it == skin.joint_names.end() ? -1 : static_cast<int>(it - skin.joint_names.begin());
  };
  const int root = joint("Root");
  ASSERT_GE(root, 0);
  EXPECT_EQ(skin.parents[root], -1);
  EXPECT_EQ(skin.parents[joint("Spine_Back01")], root);
  EXPECT_EQ(skin.parents[joint("Spine_Front01")], root);
  const auto run_at = std::find_if(m->animations.begin(), m->animations.end(), [](const Animation& a) { return a.name == "Wuson_Run"; });
  ASSERT_NE(run_at, m->animations.end());
  const Animation& run = *run_at;
  const auto track = std::find_if(run.tracks.begin(), run.tracks.end(), [&](const JointTrack& t) { return int(t.joint) == root; });
  ASSERT_NE(track, run.tracks.end());
  EXPECT_EQ(track->translations.size(), 30u);
  // Between two moments the root turns not (one rotation key), so every vertex moves by as much
  // as the root does at least: the body's mean moves with it, and it moves.
  auto mean = [](const std::vector<glm::vec3>& p) {
    glm::dvec3 sum(0);
    for (const auto& q : p) sum += glm::dvec3(q);
    return sum / double(p.size());
  };
  const float t0 = track->translation_times[0], t1 = track->translation_times[6];
  const auto pose0 = deform::pose_at(skin, run, t0), pose1 = deform::pose_at(skin, run, t1);
  const glm::dvec3 root_moved = glm::dvec3(pose1[root][3] - pose0[root][3]);
  ASSERT_GT(glm::length(root_moved), 0.005);
  EXPECT_EQ(glm::dmat3(pose1[root]), glm::dmat3(pose0[root]));
  // The legs and the tail swing about it too, so the mean follows it only roughly; the rest of
  // the body (the head, the spine) more closely.
  const glm::dvec3 body_moved = mean(deform::skinned(*m, pose1)) - mean(deform::skinned(*m, pose0));
  EXPECT_GT(glm::dot(body_moved, root_moved), 0.5 * glm::dot(root_moved, root_moved)) << root_moved.y << " " << body_moved.y;
  // Written to a .glb (validator clean) and to an FBX and read back, it plays the same.
  save(*m, dir.file("wuson.glb"));
  EXPECT_EQ(validator_errors(dir.file("wuson.glb")), 0);
  save(*m, dir.file("wuson.fbx"));
  for (const char* file : {"wuson.glb", "wuson.fbx"}) {
    const auto back = load_mesh(dir.file(file));
    ASSERT_TRUE(back->skin) << file;
    const auto again = std::find_if(back->animations.begin(), back->animations.end(), [](const Animation& a) { return a.name == "Wuson_Run"; });
    ASSERT_NE(again, back->animations.end()) << file;
    // Each joint, by name (an FBX holds a mesh per material, so its vertices come back in another
    // order), where it was at each moment.
    for (float time : {t0, t1, 0.7f}) {
      const auto a = deform::pose_at(skin, run, time), b = deform::pose_at(*back->skin, *again, time);
      for (size_t j = 0; j < back->skin->joint_count(); ++j) {
        const int was = joint(back->skin->joint_names[j]);
        ASSERT_GE(was, 0) << file << ": " << back->skin->joint_names[j];
        ASSERT_LT(glm::length(glm::vec3(a[was][3]) - glm::vec3(b[j][3])), 1e-4f) << file << " at " << time << " s, " << skin.joint_names[was];
      }
    }
  }
}

TEST(MeshIO, AGltfNodeAnimatedAboveTheSkinsJointsIsAJoint) {
  // A glTF's skin need not list the node its skeleton hangs from, and an exporter keys a rig's
  // travel there (Blender's armature object): BCN_Epileptic's .glb with its skeleton hung from a
  // new node "Mover" that an animation carries half a unit up in a second. Mover becomes the
  // joint the skeleton's root hangs from, and the whole body rises with it. A node that is no
  // joint's nor any mesh's, keyed to hold still, loses nothing; keyed to move, it is said.
  TempDir dir;
  const auto m = load_mesh(kModels + "X/BCN_Epileptic.X");
  save(*m, dir.file("bcn.glb"));
  Glb g = read_glb(dir.file("bcn.glb"));
  auto& nodes = g.json["nodes"];
  std::set<int> joints;
  for (const auto& j : g.json["skins"][0]["joints"]) joints.insert(j.get<int>());
  // The node scaffold writes above the joints ("skeleton") gets Mover between it and them.
  auto& roots = g.json["scenes"][0]["nodes"];
  int skeleton = -1;
  for (const auto& r : roots)
    if (nodes[r.get<int>()].contains("children") && joints.count(nodes[r.get<int>()]["children"][0].get<int>())) skeleton = r.get<int>();
  ASSERT_GE(skeleton, 0);
  const int mover = static_cast<int>(nodes.size()), prop = mover + 1;
  nodes.push_back({{"name", "Mover"}, {"children", nodes[skeleton]["children"]}});
  nodes.push_back({{"name", "Prop"}});
  nodes[skeleton]["children"] = {mover};
  roots.push_back(prop);
  auto append = [&](const std::vector<float>& data, size_t count, const char* type) {
    const size_t offset = g.bin.size();
    g.bin.append(reinterpret_cast<const char*>(data.data()), 4 * data.size());
    g.json["bufferViews"].push_back({{"buffer", 0}, {"byteOffset", offset}, {"byteLength", 4 * data.size()}});
    nlohmann::json a = {{"bufferView", g.json["bufferViews"].size() - 1}, {"componentType", 5126}, {"count", count}, {"type", type}};
    if (std::string(type) == "SCALAR") a["min"] = {data.front()}, a["max"] = {data.back()};
    g.json["accessors"].push_back(a);
    return g.json["accessors"].size() - 1;
  };
  const size_t times = append({0, 1}, 2, "SCALAR");
  const size_t up = append({0, 0, 0, 0, 0.5f, 0}, 2, "VEC3"), still = append({1, 2, 3, 1, 2, 3}, 2, "VEC3");
  auto travel = [&](int prop_keys) {
    nlohmann::json anim = {{"name", "Travel"}, {"samplers", nlohmann::json::array()}, {"channels", nlohmann::json::array()}};
    anim["samplers"].push_back({{"input", times}, {"output", up}});
    anim["samplers"].push_back({{"input", times}, {"output", prop_keys}});
    anim["channels"].push_back({{"sampler", 0}, {"target", {{"node", mover}, {"path", "translation"}}}});
    anim["channels"].push_back({{"sampler", 1}, {"target", {{"node", prop}, {"path", "translation"}}}});
    return anim;
  };
  g.json["animations"] = nlohmann::json::array({travel(static_cast<int>(still))});
  write_glb(g, dir.file("mover.glb"));
  std::vector<std::string> not_kept;
  const auto moved = load_mesh(dir.file("mover.glb"), {}, nullptr, &not_kept);
  EXPECT_TRUE(not_kept.empty()) << not_kept[0];
  ASSERT_TRUE(moved->skin);
  const Skin& skin = *moved->skin;
  const auto at = std::find(skin.joint_names.begin(), skin.joint_names.end(), "Mover");
  ASSERT_NE(at, skin.joint_names.end());
  const int j = static_cast<int>(at - skin.joint_names.begin());
  EXPECT_EQ(skin.parents[j], -1);
  EXPECT_EQ(std::count(skin.parents.begin(), skin.parents.end(), -1), 1) << "the skeleton's root hangs from it";
  ASSERT_EQ(moved->animations.size(), 1u);
  const auto a = deform::skinned(*moved, deform::pose_at(skin, moved->animations[0], 0));
  const auto b = deform::skinned(*moved, deform::pose_at(skin, moved->animations[0], 1));
  for (size_t v = 0; v < a.size(); ++v) {
    ASSERT_LT(glm::length(a[v] - moved->positions[v]), 1e-3f) << v;
    ASSERT_LT(glm::length(b[v] - a[v] - glm::vec3(0, 0.5f, 0)), 1e-3f) << v;
  }
  // Written again (validator clean), it plays the same.
  save(*moved, dir.file("again.glb"));
  EXPECT_EQ(validator_errors(dir.file("again.glb")), 0);
  const auto again = load_mesh(dir.file("again.glb"));
  const auto c = deform::skinned(*again, deform::pose_at(*again->skin, again->animations[0], 1));
  for (size_t v = 0; v < b.size(); ++v) ASSERT_LT(glm::length(c[v] - b[v]), 1e-4f) << v;
  // The prop keyed to move: not kept, and said.
  g.json["animations"] = nlohmann::json::array({travel(static_cast<int>(up))});
  write_glb(g, dir.file("prop.glb"));
  not_kept.clear();
  load_mesh(dir.file("prop.glb"), {}, nullptr, &not_kept);
  EXPECT_EQ(not_kept, std::vector<std::string>{"animation 'Travel': 1 channel of nodes that are neither the skin's joints nor meshes with morph targets"});
}

TEST(MeshIO, AGltfCubicSplinePlaysAsItsCurve) {
  // An exporter's cubic spline (glTF's CUBICSPLINE: a tangent either side of each key) plays along
  // its curve, not along straight lines through its keys: BCN_Epileptic's .glb with every joint's
  // rotation keyed on a spline through every sixth of its keys, easing in and out of each (its
  // tangents zero), and its root's translation wiggling between them (tangents alternating in
  // sign). Each joint, between keys, is where the curve puts it.
  TempDir dir;
  const auto m = load_mesh(kModels + "X/BCN_Epileptic.X");
  save(*m, dir.file("bcn.glb"));
  Glb g = read_glb(dir.file("bcn.glb"));
  const auto& nodes = g.json["nodes"];
  std::map<std::string, int> joint;
  for (size_t j = 0; j < m->skin->joint_count(); ++j) joint[m->skin->joint_names[j]] = static_cast<int>(j);
  auto floats = [&](int accessor) {
    const auto& a = g.json["accessors"][accessor];
    const auto& v = g.json["bufferViews"][a["bufferView"].get<int>()];
    const size_t n = a["count"].get<size_t>() * (a["type"] == "SCALAR" ? 1 : a["type"] == "VEC3" ? 3 : 4);
    std::vector<float> out(n);
    std::memcpy(out.data(), g.bin.data() + v.value("byteOffset", 0) + a.value("byteOffset", 0), 4 * n);
    return out;
  };
  auto append = [&](const std::vector<float>& data, size_t count, const char* type) {
    const size_t offset = g.bin.size();
    g.bin.append(reinterpret_cast<const char*>(data.data()), 4 * data.size());
    g.json["bufferViews"].push_back({{"buffer", 0}, {"byteOffset", offset}, {"byteLength", 4 * data.size()}});
    g.json["accessors"].push_back({{"bufferView", g.json["bufferViews"].size() - 1}, {"componentType", 5126}, {"count", count}, {"type", type}});
    return g.json["accessors"].size() - 1;
  };
  const glm::vec3 wiggle(0.6f, -0.4f, 0.5f);  // units a second
  // The curve sampled finely, and straight lines through its keys, as scaffold's own tracks (the
  // channels of joints below the root are relative to their parent joint in the file as here).
  Mesh curve = *m, lines = *m;
  size_t splines = 0;
  for (auto& ch : g.json["animations"][0]["channels"]) {
    const int node = ch["target"]["node"];
    const std::string path = ch["target"]["path"];
    if (!joint.count(nodes[node].value("name", "")) || (path != "translation" && path != "rotation")) continue;
    auto& sampler = g.json["animations"][0]["samplers"][ch["sampler"].get<int>()];
    const std::vector<float> all_times = floats(sampler["input"]), all = floats(sampler["output"]);
    const size_t width = path == "rotation" ? 4 : 3;
    if (all_times.size() < 13) continue;
    std::vector<float> times, values, triples;
    for (size_t k = 0; k < all_times.size(); k += 6) {
      times.push_back(all_times[k]);
      values.insert(values.end(), all.begin() + static_cast<std::ptrdiff_t>(k * width), all.begin() + static_cast<std::ptrdiff_t>((k + 1) * width));
    }
    const size_t keys = times.size();
    // Each rotation on the same side as the one before, as an exporter keys a spline through them.
    for (size_t k = 1; k < keys && width == 4; ++k) {
      float dot = 0;
      for (size_t c = 0; c < 4; ++c) dot += values[k * 4 + c] * values[(k - 1) * 4 + c];
      if (dot < 0)
        for (size_t c = 0; c < 4; ++c) values[k * 4 + c] = -values[k * 4 + c];
    }
    auto tangent = [&](size_t k, size_t c) { return path == "rotation" ? 0.0f : (k % 2 ? -1.0f : 1.0f) * wiggle[static_cast<int>(c)]; };
    for (size_t k = 0; k < keys; ++k)
      for (int part = 0; part < 3; ++part)
        for (size_t c = 0; c < width; ++c) triples.push_back(part == 1 ? values[k * width + c] : tangent(k, c));
    sampler["input"] = append(times, keys, "SCALAR");
    sampler["output"] = append(triples, 3 * keys, width == 4 ? "VEC4" : "VEC3");
    sampler["interpolation"] = "CUBICSPLINE";
    ++splines;
    // The curve, 256 steps a span, by the glTF specification's Hermite form.
    std::vector<float> fine_times;
    std::vector<glm::vec4> fine, coarse;
    for (size_t k = 0; k < keys; ++k) {
      glm::vec4 v(0);
      for (size_t c = 0; c < width; ++c) v[static_cast<int>(c)] = values[k * width + c];
      coarse.push_back(v);
    }
    for (size_t k = 0; k + 1 < keys; ++k)
      for (int i = 0; i < (k + 2 == keys ? 257 : 256); ++i) {
        const float s = i / 256.0f, dt = times[k + 1] - times[k];
        glm::vec4 v(0);
        for (size_t c = 0; c < width; ++c)
          v[static_cast<int>(c)] = (2 * s * s * s - 3 * s * s + 1) * values[k * width + c] + (s * s * s - 2 * s * s + s) * dt * tangent(k, c) +
                                   (-2 * s * s * s + 3 * s * s) * values[(k + 1) * width + c] + (s * s * s - s * s) * dt * tangent(k + 1, c);
        fine_times.push_back(times[k] + s * dt);
        fine.push_back(width == 4 ? glm::normalize(v) : v);
      }
    for (auto [mesh, t, v] : {std::tuple{&curve, &fine_times, &fine}, std::tuple{&lines, &times, &coarse}}) {
      JointTrack* track = nullptr;
      for (auto& x : mesh->animations[0].tracks)
        if (x.joint == static_cast<uint32_t>(joint.at(nodes[node]["name"]))) track = &x;
      ASSERT_TRUE(track);
      if (path == "rotation") {
        track->rotation_times = *t, track->rotations = *v;
      } else {
        track->translation_times = *t;
        track->translations.clear();
        for (const auto& x : *v) track->translations.emplace_back(x);
      }
    }
  }
  ASSERT_GT(splines, 15u);
  write_glb(g, dir.file("spline.glb"));
  const auto back = load_mesh(dir.file("spline.glb"));
  ASSERT_EQ(back->animations.size(), 1u);
  ASSERT_EQ(back->skin->joint_names, m->skin->joint_names);
  float height = 0, worst = 0, straight = 0;  // from the curve: scaffold's playback, and the lines
  float low = 1e9f, high = -1e9f;
  for (const auto& p : m->positions) low = std::min(low, p.y), high = std::max(high, p.y);
  height = high - low;
  for (float time = 0.013f; time < 3.3f; time += 0.037f) {
    const auto want = deform::pose_at(*curve.skin, curve.animations[0], time);
    const auto got = deform::pose_at(*back->skin, back->animations[0], time);
    const auto line = deform::pose_at(*lines.skin, lines.animations[0], time);
    for (size_t j = 0; j < want.size(); ++j) {
      worst = std::max(worst, glm::length(glm::vec3(got[j][3]) - glm::vec3(want[j][3])));
      straight = std::max(straight, glm::length(glm::vec3(line[j][3]) - glm::vec3(want[j][3])));
    }
  }
  EXPECT_LT(worst, 1e-4f * height) << "of " << height;
  EXPECT_GT(straight, 1e-2f * height);  // the lines are far from the curve: the test can tell
  // Written out, it plays the same: the .glb's keys are linear, along the curve.
  save(*back, dir.file("again.glb"));
  EXPECT_EQ(validator_errors(dir.file("again.glb")), 0);
  const auto again = load_mesh(dir.file("again.glb"));
  for (float time : {0.4f, 1.37f, 2.9f}) {
    const auto a = deform::pose_at(*back->skin, back->animations[0], time), b = deform::pose_at(*again->skin, again->animations[0], time);
    for (size_t j = 0; j < a.size(); ++j) EXPECT_LT(glm::length(glm::vec3(a[j][3]) - glm::vec3(b[j][3])), 1e-5f * height);
  }
}

TEST(MeshIO, SkinnedBCNEpilepticSurvivesFbxRoundTrip) {
  // What a game team imports into an engine: the rig, its hierarchy and weights, in the FBX.
  TempDir dir;
  auto m = load_mesh(kModels + "X/BCN_Epileptic.X");
  // A second material on the upper body, so that the FBX holds a mesh per material, each with its
  // own vertices' weights.
  ASSERT_EQ(m->materials.size(), 1u);
  m->materials.push_back(material("upper", glm::vec4(0.8f, 0.2f, 0.2f, 1)));
  float top = -1e9f, bottom = 1e9f;
  for (const auto& p : m->positions) top = std::max(top, p.y), bottom = std::min(bottom, p.y);
  for (size_t i = 0; i < m->triangles.size(); ++i)
    if (m->positions[m->triangles[i].x].y > bottom + 0.7f * (top - bottom)) m->triangle_materials[i] = 1;
  const auto upper = std::count(m->triangle_materials.begin(), m->triangle_materials.end(), 1);
  ASSERT_GT(upper, 100);
  const std::string fbx = dir.file("bcn.fbx");
  save(*m, fbx);
  auto back = load_mesh(fbx);
  ASSERT_EQ(back->materials.size(), 2u);
  EXPECT_EQ(std::count(back->triangle_materials.begin(), back->triangle_materials.end(), 1), upper);
  EXPECT_EQ(back->materials[1].base_color, m->materials[1].base_color);
  ASSERT_TRUE(back->skin);
  ASSERT_EQ(back->skin->joint_count(), m->skin->joint_count());
  std::map<std::string, int> index;
  for (size_t j = 0; j < m->skin->joint_count(); ++j) index[m->skin->joint_names[j]] = static_cast<int>(j);
  for (size_t j = 0; j < back->skin->joint_count(); ++j) {
    const std::string& name = back->skin->joint_names[j];
    ASSERT_TRUE(index.count(name)) << name;
    const int o = index[name];
    EXPECT_LT(glm::length(glm::vec3(back->skin->rest_world[j][3] - m->skin->rest_world[o][3])), 1e-4) << name;
    const int parent = back->skin->parents[j];
    EXPECT_EQ(parent < 0 ? std::string() : back->skin->joint_names[parent],
              m->skin->parents[o] < 0 ? std::string() : m->skin->joint_names[m->skin->parents[o]]) << name;
  }
  // Each vertex read back is one of the originals, where it was, with its weights (the reader
  // numbers them otherwise; where two originals share a place, as along a seam, either will do).
  auto weight_of = [](const Skin& s, size_t v, const std::string& joint) {
    float w = 0;
    for (int q = 0; q < 4; ++q)
      if (s.weights[v][q] > 0 && s.joint_names[s.joints[v][q]] == joint) w += s.weights[v][q];
    return w;
  };
  size_t matched = 0;
  for (size_t v = 0; v < back->vertex_count(); ++v) {
    bool same = false;
    for (size_t o = 0; o < m->vertex_count() && !same; ++o) {
      if (glm::length(back->positions[v] - m->positions[o]) > 1e-4f) continue;
      same = true;
      for (const auto& name : m->skin->joint_names)
        same = same && std::abs(weight_of(*back->skin, v, name) - weight_of(*m->skin, o, name)) < 1e-4f;
    }
    matched += same;
  }
  EXPECT_EQ(matched, back->vertex_count());
  EXPECT_EQ(back->triangles.size(), m->triangles.size());
  // Its three objects stay three, named as they were.
  std::set<std::string> objects(back->component_names.begin(), back->component_names.end());
  EXPECT_EQ(objects, (std::set<std::string>{"Torso", "Head", "Legs"}));
}

TEST(MeshIO, HumanZaeLoadsBothMeshesAndRoundTrips) {
  // Both meshes, and their materials: a TD's character, reshaped, must come out of scaffold
  // looking as it went in, its colours and its textures embedded in the .glb.
  TempDir dir;
  auto m = load_mesh(kModels + "Collada/human.zae");
  EXPECT_EQ(m->vertex_count(), 15593u);
  EXPECT_EQ(m->triangles.size(), 28796u);
  uint32_t comps = 0;
  for (auto c : m->components) comps = std::max(comps, c + 1);
  EXPECT_GE(comps, 2u);  // body plus the eyes
  // Each named as the file names its node, which Segment's props can choose.
  EXPECT_EQ(m->component_names, (std::vector<std::string>{"human-baseObject", "human-highpolyeyesObject"}));
  for (const auto& n : m->normals) ASSERT_NEAR(glm::length(n), 1.0f, 1e-3f);
  ASSERT_EQ(m->materials.size(), 2u);
  EXPECT_EQ(m->materials[0].name, "DefaultSkin");
  EXPECT_NEAR(m->materials[0].base_color.r, 0.59f, 0.01f);
  EXPECT_NEAR(m->materials[0].base_color.g, 0.44f, 0.01f);
  EXPECT_TRUE(m->materials[0].base_texture.bytes.empty());
  EXPECT_EQ(m->materials[1].base_texture.mime, "image/png");  // the eyes' texture, embedded in the .zae
  EXPECT_EQ(m->materials[1].base_texture.bytes.size(), 610817u);
  ASSERT_EQ(m->triangle_materials.size(), m->triangles.size());
  EXPECT_EQ(std::count(m->triangle_materials.begin(), m->triangle_materials.end(), 1), 2040);
  for (const char* ext : {".glb", ".gltf"}) {
    const std::string out = dir.file(std::string("human") + ext);
    save(*m, out);
    if (std::string(ext) == ".glb") {
      EXPECT_EQ(validator_errors(out), 0);
    }
    auto back = load_mesh(out);
    EXPECT_EQ(back->vertex_count(), m->vertex_count()) << ext << ": one primitive per material, the vertices shared";
    EXPECT_EQ(back->triangles, m->triangles) << ext;
    EXPECT_EQ(back->uvs.size(), m->uvs.size()) << ext;
    EXPECT_EQ(back->materials, m->materials) << ext;
    EXPECT_EQ(back->triangle_materials, m->triangle_materials) << ext;
  }
  // The object is named after the file, as an application that imports several shows them; the
  // file's two objects, body and eyes, are its children, named as they were.
  const auto human = glb_json(dir.file("human.glb"));
  EXPECT_EQ(human["nodes"][0]["name"], "human");
  EXPECT_EQ(human["nodes"][0]["children"], nlohmann::json({1, 2}));
  EXPECT_EQ(human["nodes"][1]["name"], "human-baseObject");
  EXPECT_EQ(human["meshes"][1]["name"], "human-highpolyeyesObject");
  EXPECT_EQ(load_mesh(dir.file("human.glb"))->component_names, m->component_names);
  // An OBJ keeps them as its objects (`o`), as Blender writes and reads them, and reads back so.
  save(*m, dir.file("hero one.obj"));
  const std::string obj = test::read(dir.file("hero one.obj"));
  EXPECT_NE(obj.find("\no human-baseObject\n"), std::string::npos);
  EXPECT_NE(obj.find("\no human-highpolyeyesObject\n"), std::string::npos);
  const auto objects = load_mesh(dir.file("hero one.obj"));
  EXPECT_EQ(objects->component_names, (std::vector<std::string>{"", "human-baseObject", "human-highpolyeyesObject"}));
  std::vector<size_t> by_object(3, 0), by_original(2, 0);
  for (const auto& t : objects->triangles) ++by_object[objects->components[t.x]];
  for (const auto& t : m->triangles) ++by_original[m->components[t.x]];
  EXPECT_EQ(by_object, (std::vector<size_t>{0, by_original[0], by_original[1]}));
  // The cache keeps the materials too.
  const auto cached = test::through_cache(*m);
  EXPECT_EQ(cached->materials, m->materials);
  EXPECT_EQ(cached->component_names, m->component_names);
  // A glTF's nodes name its components the same way.
  auto engine = load_mesh(kModels + "glTF2/2CylinderEngine-glTF-Binary/2CylinderEngine.glb");
  uint32_t pieces = 0;
  for (auto c : engine->components) pieces = std::max(pieces, c + 1);
  ASSERT_EQ(engine->component_names.size(), pieces);
  EXPECT_EQ(engine->component_names[0], "body");
  EXPECT_EQ(engine->component_names[2], "Lifter_123-923_0_Parts_1");
}

TEST(MeshIO, AGltfMaterialKeepsItsNormalMapMetalGlowAndAlpha) {
  // What a game character's glTF materials hold beyond a colour: its normal, metal-roughness and
  // emissive maps, their factors, its alpha mode. Khronos's clear-coat test scene has them all.
  TempDir dir;
  const std::string folder = kModels + "glTF2/ClearCoat-glTF/";
  auto m = load_mesh(folder + "ClearCoatTest.gltf");
  auto named = [&](const Mesh& mesh, const std::string& name) -> const Material& {
    for (const auto& mat : mesh.materials)
      if (mat.name == name) return mat;
    throw std::runtime_error("no material " + name);
  };
  EXPECT_EQ(named(*m, "BaseNorm_Base").normal.bytes, test::read(folder + "RibsNormal.png"));
  EXPECT_EQ(named(*m, "SharedNorm_Coating").normal.bytes, test::read(folder + "RibsNormal.png"));
  EXPECT_EQ(named(*m, "CoatNorm_Coating").normal.bytes, test::read(folder + "PlasticWrap_normals.jpg"));
  EXPECT_EQ(named(*m, "CoatNorm_Coating").normal.mime, "image/jpeg");
  EXPECT_EQ(named(*m, "RoughVariations_Coating").metallic_roughness.bytes, test::read(folder + "RoughnessStripes.png"));
  EXPECT_EQ(named(*m, "RoughVariations_Coating").roughness, 1.0f);  // glTF's default, as the file leaves it
  EXPECT_NEAR(named(*m, "Simple_Base").roughness, 0.44f, 1e-6f);
  EXPECT_EQ(named(*m, "Simple_Base").metallic, 0.0f);
  EXPECT_EQ(named(*m, "LabelMaterial").emissive.bytes, test::read(folder + "ClearCoatLabels.png"));
  EXPECT_EQ(named(*m, "LabelMaterial").emissive_factor, glm::vec3(1));
  EXPECT_EQ(named(*m, "Partial_Coating").alpha_mode, "BLEND");  // though its colour is opaque
  EXPECT_EQ(named(*m, "Simple_Base").alpha_mode, "OPAQUE");
  // Cut-out hair and two-sided cloth.
  for (auto& mat : m->materials)
    if (mat.name == "Simple_Coating") mat.alpha_mode = "MASK", mat.alpha_cutoff = 0.3f, mat.double_sided = true;

  const std::string glb = dir.file("coat.glb");
  save(*m, glb);
  // The validator's only warnings: a normal-mapped primitive without tangents, which a reader
  // generates (MikkTSpace, the space normal maps are baked in) for the surface as reshaped.
  auto r = test::run_command("node " + test::quote(SCAFFOLD_VALIDATOR) + " " + test::quote(glb));
  const auto report = nlohmann::json::parse(r.out.substr(0, r.out.find('\n')));
  EXPECT_EQ(report["errors"].get<int>(), 0) << r.out;
  for (const auto& message : report["messages"])
    EXPECT_NE(message.get<std::string>().find("MESH_PRIMITIVE_GENERATED_TANGENT_SPACE"), std::string::npos) << message;
  // Each image once, though several materials share it (RibsNormal.png is five materials' normal
  // map, and a clear coat's).
  EXPECT_EQ(glb_json(glb)["images"].size(), 6u);
  // A clear coat goes through as it came, with the textures it names (AClearCoatsTexturesGoThrough...).
  const auto materials = glb_json(glb)["materials"];
  auto written = [&](const std::string& name) {
    for (const auto& mat : materials)
      if (mat["name"] == name) return mat.value("extensions", nlohmann::json::object());
    return nlohmann::json();
  };
  EXPECT_EQ(written("Simple_Coated"), nlohmann::json::parse(R"({"KHR_materials_clearcoat": {"clearcoatFactor": 1, "clearcoatRoughnessFactor": 0.03}})"));
  EXPECT_EQ(written("Partial_Coated")["KHR_materials_clearcoat"]["clearcoatFactor"], 1);
  EXPECT_TRUE(written("Partial_Coated")["KHR_materials_clearcoat"].contains("clearcoatTexture"));
  EXPECT_EQ(written("Simple_Base"), nlohmann::json::object());
  const auto used = glb_json(glb)["extensionsUsed"];
  EXPECT_NE(std::find(used.begin(), used.end(), "KHR_materials_clearcoat"), used.end()) << used;
  auto back = load_mesh(glb);
  EXPECT_EQ(back->materials, m->materials);
  EXPECT_EQ(named(*back, "Simple_Coating").alpha_mode, "MASK");
  // And the cache keeps them.
  EXPECT_EQ(test::through_cache(*m)->materials, m->materials);
  // A material from elsewhere (Collada's colour) is written not metallic, fully rough.
  const std::string human = dir.file("human.glb");
  save(*load_mesh(kModels + "Collada/human.zae"), human);
  const auto j = glb_json(human)["materials"][0]["pbrMetallicRoughness"];
  EXPECT_EQ(j["metallicFactor"].get<double>(), 0.0) << j;
  EXPECT_EQ(j.value("roughnessFactor", 1.0), 1.0) << j;
}

// A second set of texture coordinates (a lightmap's, a mask's) and the textures looked up with it:
// Khronos's BoxTexcoords puts its metal-roughness map on TEXCOORD_1.
TEST(MeshIO, ASecondSetOfTextureCoordinatesGoesThroughWithTheTexturesOnIt) {
  TempDir dir;
  auto m = load_mesh(kModels + "glTF2/BoxTexcoords-glTF/boxTexcoords.gltf");
  ASSERT_EQ(m->uvs1.size(), m->vertex_count());
  EXPECT_NE(m->uvs1, m->uvs);
  ASSERT_EQ(m->materials.size(), 1u);
  EXPECT_EQ(m->materials[0].base_texture.uv_set, 0);
  EXPECT_EQ(m->materials[0].metallic_roughness.uv_set, 1);
  EXPECT_FALSE(m->materials[0].metallic_roughness.bytes.empty());
  std::vector<std::string> not_kept;
  load_mesh(kModels + "glTF2/BoxTexcoords-glTF/boxTexcoords.gltf", {}, nullptr, &not_kept);
  EXPECT_EQ(not_kept, std::vector<std::string>{});
  const std::string glb = dir.file("box.glb");
  save(*m, glb);
  EXPECT_EQ(validator_errors(glb), 0);
  EXPECT_EQ(glb_json(glb)["materials"][0]["pbrMetallicRoughness"]["metallicRoughnessTexture"]["texCoord"], 1);
  auto back = load_mesh(glb);
  EXPECT_EQ(back->uvs1, m->uvs1);
  EXPECT_EQ(back->materials, m->materials);
  const auto cached = test::through_cache(*m);
  EXPECT_EQ(cached->uvs1, m->uvs1);
  EXPECT_EQ(cached->materials, m->materials);
  // An FBX holds the second set too (to float rounding of its bottom-up v).
  const std::string fbx = dir.file("box.fbx");
  save(*m, fbx);
  auto from_fbx = load_mesh(fbx);
  ASSERT_EQ(from_fbx->uvs1.size(), m->vertex_count());
  for (size_t v = 0; v < m->vertex_count(); ++v) ASSERT_LT(glm::length(from_fbx->uvs1[v] - m->uvs1[v]), 1e-6f) << v;
}

TEST(MeshIO, ANormalMapGoesIntoAnFbxAndBesideAnObj) {
  // Game engines take FBX: a normal map read from glTF is an FBX's NormalMap, its file beside it,
  // and reads back; an OBJ's .mtl names it as `map_bump`, as Blender and Maya read normal maps.
  TempDir dir;
  const std::string folder = kModels + "glTF2/ClearCoat-glTF/";
  const auto m = load_mesh(folder + "ClearCoatTest.gltf");
  const std::string fbx = dir.file("coat.fbx"), obj = dir.file("coat.obj");
  save(*m, fbx);
  save(*m, obj);
  const auto back = load_mesh(fbx);
  ASSERT_EQ(back->materials.size(), m->materials.size());
  size_t normal_mapped = 0;
  for (size_t k = 0; k < m->materials.size(); ++k) {
    EXPECT_EQ(back->materials[k].normal, m->materials[k].normal) << m->materials[k].name;
    normal_mapped += !m->materials[k].normal.bytes.empty();
  }
  EXPECT_EQ(normal_mapped, 6u);
  // Its objects are the file's, named as its nodes name them, for an engine to take apart (in
  // the ASCII form too, as a text a TD diffs shows them).
  const std::string ascii = encode_mesh(*m, nullptr, fbx, {}, FbxForm::Ascii).bytes;
  EXPECT_NE(ascii.find("\"Model::R2_BaseLayerSample\", \"Mesh\""), std::string::npos);
  auto sorted = [](std::vector<std::string> v) {
    std::sort(v.begin(), v.end());
    return v;
  };
  EXPECT_EQ(sorted(back->component_names), sorted(m->component_names));
  const std::string mtl = test::read(dir.file("coat.mtl"));
  EXPECT_NE(mtl.find("newmtl BaseNorm_Base\n"), std::string::npos) << mtl;
  // With its strength, which Blender reads as 0 where -bm is missing.
  EXPECT_NE(mtl.find("map_bump -bm 1 coat_BaseNorm_Base_normal.png\n"), std::string::npos) << mtl;
  EXPECT_EQ(test::read(dir.file("coat_BaseNorm_Base_normal.png")), test::read(folder + "RibsNormal.png"));
  EXPECT_EQ(test::read(dir.file("coat_CoatNorm_Coating_normal.jpg")), test::read(folder + "PlasticWrap_normals.jpg"));
  // The OBJ reads back with its normal maps (they were dropped: only map_Kd was read), each on
  // the material whose usemtl its faces have.
  const auto from_obj = load_mesh(obj);
  std::set<std::string> normals_back, normals_in;
  for (const auto& material : from_obj->materials)
    if (!material.normal.bytes.empty()) normals_back.insert(material.normal.bytes);
  for (const auto& material : m->materials)
    if (!material.normal.bytes.empty()) normals_in.insert(material.normal.bytes);
  EXPECT_FALSE(normals_back.empty());
  EXPECT_EQ(normals_back, normals_in);
}

TEST(MeshIO, AnObjsBumpMapIsItsNormalMapAndAHeightMapIsSaid) {
  // Blender writes a normal map as `map_Bump -bm 1.5 file`: the material's normal map, its
  // strength the normal scale. A grey bump map is heights, which glTF has no place for: said.
  TempDir dir;
  dir.write("base.png", render::encode_png({1, 0.5f, 0.2f}, 1, 1));
  dir.write("normal.png", render::encode_png({0.5f, 0.5f, 1, 0.6f, 0.4f, 1}, 2, 1));
  dir.write("height.png", render::encode_png({0.2f, 0.2f, 0.2f, 0.7f, 0.7f, 0.7f}, 2, 1));
  dir.write("q.mtl", "newmtl skin\nKd 1 1 1\nmap_Kd base.png\nmap_Bump -bm 1.5 normal.png\n"
                     "newmtl rock\nKd 0.5 0.5 0.5\nbump height.png\n");
  dir.write("q.obj", "mtllib q.mtl\nv 0 0 0\nv 1 0 0\nv 1 1 0\nv 0 1 0\nvt 0 0\nvt 1 0\nvt 1 1\nvt 0 1\n"
                     "usemtl skin\nf 1/1 2/2 3/3\nusemtl rock\nf 1/1 3/3 4/4\n");
  std::vector<std::string> not_kept;
  const auto m = load_mesh(dir.file("q.obj"), {}, nullptr, &not_kept);
  const Material* skin = nullptr;
  for (const auto& material : m->materials)
    if (!material.base_texture.bytes.empty()) skin = &material;
  ASSERT_NE(skin, nullptr);
  EXPECT_EQ(skin->normal.bytes, test::read(dir.file("normal.png")));
  EXPECT_EQ(skin->normal.mime, "image/png");
  EXPECT_FLOAT_EQ(skin->normal_scale, 1.5f);
  ASSERT_EQ(not_kept.size(), 1u);
  EXPECT_EQ(not_kept[0], "the bump map 'height.png', a height map (grey), which glTF has no place for");
  // Into a .glb as its normalTexture, with its scale.
  save(*m, dir.file("q.glb"));
  const nlohmann::json j = glb_json(dir.file("q.glb"));
  bool found = false;
  for (const auto& material : j["materials"])
    if (material.contains("normalTexture")) {
      found = true;
      EXPECT_FLOAT_EQ(material["normalTexture"]["scale"].get<float>(), 1.5f);
    }
  EXPECT_TRUE(found) << j["materials"].dump();
}

TEST(MeshIO, TexturesBesideTheMeshFileAreEmbedded) {
  TempDir dir;
  // Textures in files beside the mesh (IQM's JPEGs) are read and embedded; a textured material with
  // no colour of its own is white, not black.
  auto fixit = load_mesh(kModels + "IQM/mrfixit.iqm");
  ASSERT_EQ(fixit->materials.size(), 2u);
  for (const auto& mat : fixit->materials) {
    EXPECT_EQ(mat.base_texture.mime, "image/jpeg") << mat.name;
    EXPECT_EQ(mat.base_texture.bytes, test::read(kModels + "IQM/" + mat.name)) << mat.name;
    EXPECT_EQ(mat.base_color, glm::vec4(1)) << mat.name;
  }
  // OBJ: the .mtl's colour textures (map_Kd, here written ".\\SpiderTex.jpg"), on the materials
  // that name them.
  auto spider = load_mesh(kModels + "OBJ/spider.obj");
  ASSERT_EQ(spider->materials.size(), 4u);
  const std::map<std::string, std::string> spider_texture{
      {"HLeibTex", "SpiderTex.jpg"}, {"Skin", "wal67ar_small.jpg"}, {"BeinTex", "drkwood2.jpg"}, {"Augentex", "engineflare1.jpg"}};
  for (const auto& mat : spider->materials) {
    ASSERT_TRUE(spider_texture.count(mat.name)) << mat.name;
    EXPECT_EQ(mat.base_texture.bytes, test::read(kModels + "OBJ/" + spider_texture.at(mat.name))) << mat.name;
  }
  EXPECT_EQ(std::count(spider->triangle_materials.begin(), spider->triangle_materials.end(), -1), 0);
  const std::string spider_glb = dir.file("spider.glb");
  save(*spider, spider_glb);
  EXPECT_EQ(validator_errors(spider_glb), 0);
  // A face without texture coordinates beside faces with them: OpenMesh leaves its corners' UVs
  // unset (NaN), which made a .glb the validator refused; they are 0.
  const std::string mixed = dir.file("regr01.glb");
  save(*load_mesh(kModels + "OBJ/regr01.obj"), mixed);
  EXPECT_EQ(validator_errors(mixed), 0);
}

TEST(MeshIO, ATargaBmpOrDdsTextureIsKeptAsPng) {
  // Game assets name .tga and .bmp textures, which glTF does not hold: they are read and kept as
  // PNG, their alpha too, so that they go into the .glb and beside an OBJ. (They were left out
  // without a word.) Debian's duck.dae names duckCM.tga, its only texture.
  TempDir dir;
  std::vector<std::string> not_kept;
  const auto duck = load_mesh(kModels + "Collada/duck.dae", {}, nullptr, &not_kept);
  EXPECT_EQ(not_kept, (std::vector<std::string>{"1 camera ('camera1')", "1 light ('directionalLight1')"})) << "the texture is kept";
  ASSERT_EQ(duck->materials.size(), 1u);
  const Texture& skin = duck->materials[0].base_texture;
  ASSERT_EQ(skin.mime, "image/png");
  const render::Image png = render::decode_image(skin.bytes, ".png");
  const render::Image tga = render::decode_image(test::read(kModels + "Collada/duckCM.tga"), ".tga");
  ASSERT_EQ(png.width, 512);
  ASSERT_EQ(png.height, 512);
  ASSERT_EQ(png.channels, 3);  // its alpha is all opaque: none
  ASSERT_EQ(tga.width * tga.height * tga.channels, png.width * png.height * png.channels);
  float worst = 0;
  for (size_t i = 0; i < png.pixels.size(); ++i) worst = std::max(worst, std::abs(png.pixels[i] - tga.pixels[i]));
  EXPECT_LT(worst, 0.5f / 255);  // the same 8-bit texels
  save(*duck, dir.file("duck.glb"));
  EXPECT_EQ(validator_errors(dir.file("duck.glb")), 0);
  EXPECT_EQ(load_mesh(dir.file("duck.glb"))->materials[0].base_texture.bytes, skin.bytes);

  // kwxport_test_vcolors.dae's three Targa textures are on its only set of texture coordinates,
  // which the file calls set 1 and Assimp gives as the second: they go on the set there is, and
  // the .glb is valid (it bound them to a TEXCOORD_1 it did not have).
  const auto boxes = load_mesh(kModels + "Collada/kwxport_test_vcolors.dae");
  ASSERT_EQ(boxes->materials.size(), 3u);
  for (const auto& m : boxes->materials) {
    EXPECT_EQ(m.base_texture.mime, "image/png") << m.name;
    EXPECT_EQ(m.base_texture.uv_set, 0) << m.name;
  }
  save(*boxes, dir.file("boxes.glb"));
  EXPECT_EQ(validator_errors(dir.file("boxes.glb")), 0);

  // An OBJ whose .mtl names a 2 x 1 Targa with alpha (a red texel opaque, a blue one half clear)
  // and a texture no reader takes: the first kept as RGBA PNG, the second left out and said.
  std::string targa(18, '\0');
  targa[2] = 2, targa[12] = 2, targa[14] = 1, targa[16] = 32, targa[17] = 8 | 0x20;  // true colour, 2 x 1, 32 bits, top left
  targa += std::string("\x00\x00\xff\xff\xff\x00\x00\x80", 8);                          // BGRA: red, blue at half
  dir.write("skin.tga", targa);
  // A 2 x 1 Windows bitmap, 24 bits: green, then white (rows bottom up, padded to 4 bytes).
  std::string bmp = "BM";
  auto u32 = [](uint32_t v) { return std::string{char(v), char(v >> 8), char(v >> 16), char(v >> 24)}; };
  bmp += u32(14 + 40 + 8) + u32(0) + u32(14 + 40) + u32(40) + u32(2) + u32(1) + std::string("\x01\x00\x18\x00", 4) + u32(0) + u32(8) +
         u32(2835) + u32(2835) + u32(0) + u32(0);
  bmp += std::string("\x00\xff\x00\xff\xff\xff\x00\x00", 8);
  dir.write("paint.bmp", bmp);
  // A 2 x 1 DirectDraw surface, uncompressed 32-bit: grey, then yellow.
  std::string dds = "DDS " + u32(124) + u32(0x100F) + u32(1) + u32(2) + u32(8) + u32(0) + u32(0) + std::string(44, '\0');
  dds += u32(32) + u32(0x41) + u32(0) + u32(32) + u32(0x00ff0000) + u32(0x0000ff00) + u32(0x000000ff) + u32(0xff000000);
  dds += u32(0x1000) + u32(0) + u32(0) + u32(0) + u32(0) + std::string("\x80\x80\x80\xff\x00\xff\xff\xff", 8);
  dir.write("metal.dds", dds);
  dir.write("cloth.pcx", "not a picture of any kind");
  dir.write("quad.mtl",
            "newmtl skin\nmap_Kd skin.tga\nnewmtl cloth\nmap_Kd cloth.pcx\nnewmtl paint\nmap_Kd paint.bmp\nnewmtl metal\nmap_Kd metal.dds\n");
  dir.write("quad.obj",
            "mtllib quad.mtl\nv 0 0 0\nv 1 0 0\nv 1 1 0\nv 0 1 0\nv 2 0 0\nv 2 1 0\nvt 0 0\nvt 1 0\nvt 1 1\nvt 0 1\n"
            "usemtl skin\nf 1/1 2/2 3/3\nusemtl cloth\nf 1/1 3/3 4/4\nusemtl paint\nf 2/1 5/2 3/3\nusemtl metal\nf 5/1 6/2 3/3\n");
  not_kept.clear();
  const auto quad = load_mesh(dir.file("quad.obj"), {}, nullptr, &not_kept);
  const Texture *with_alpha = nullptr, *painted = nullptr, *metal = nullptr;
  std::string textured;
  for (const auto& m : quad->materials) {
    if (m.name == "skin") with_alpha = &m.base_texture, textured = m.name;
    if (m.name == "paint") painted = &m.base_texture;
    if (m.name == "metal") metal = &m.base_texture;
  }
  ASSERT_NE(with_alpha, nullptr);
  ASSERT_NE(painted, nullptr);
  ASSERT_NE(metal, nullptr);
  EXPECT_EQ(painted->mime, "image/png");
  const render::Image rgb = render::decode_image(painted->bytes, ".png");
  ASSERT_EQ(rgb.channels, 3);
  EXPECT_EQ(rgb.pixels, (std::vector<float>{0, 1, 0, 1, 1, 1}));
  ASSERT_EQ(metal->mime, "image/png");  // OpenImageIO reads a DDS only from a file: through a temporary one
  const render::Image grey_yellow = render::decode_image(metal->bytes, ".png");
  EXPECT_EQ(grey_yellow.pixels, (std::vector<float>{128 / 255.0f, 128 / 255.0f, 128 / 255.0f, 1, 1, 0}));
  EXPECT_EQ(with_alpha->mime, "image/png");
  const render::Image rgba = render::decode_image(with_alpha->bytes, ".png");
  ASSERT_EQ(rgba.channels, 4);
  EXPECT_EQ(rgba.pixels, (std::vector<float>{1, 0, 0, 1, 0, 0, 1, 128 / 255.0f}));
  ASSERT_EQ(not_kept.size(), 1u);
  EXPECT_NE(not_kept[0].find("a texture of material"), std::string::npos) << not_kept[0];
  EXPECT_NE(not_kept[0].find("which no reader could read"), std::string::npos) << not_kept[0];
  save(*quad, dir.file("again.obj"));
  EXPECT_EQ(test::read(dir.file("again_skin.png")), with_alpha->bytes) << textured;  // named for its material

  // A damaged header that claims 2 x 1.7 billion pixels (found by fuzzing: the allocation failed
  // and the read wrote through a null pointer) is a texture left out, and said.
  std::string huge = dds.substr(0, 12) + u32(0x68000001) + dds.substr(16);
  dir.write("huge.dds", huge);
  dir.write("huge.mtl", "newmtl huge\nmap_Kd huge.dds\n");
  dir.write("huge.obj", "mtllib huge.mtl\nv 0 0 0\nv 1 0 0\nv 1 1 0\nvt 0 0\nvt 1 0\nvt 1 1\nusemtl huge\nf 1/1 2/2 3/3\n");
  not_kept.clear();
  EXPECT_TRUE(load_mesh(dir.file("huge.obj"), {}, nullptr, &not_kept)->materials[0].base_texture.bytes.empty());
  ASSERT_EQ(not_kept.size(), 1u);
  EXPECT_NE(not_kept[0].find("a texture of material 'huge', which no reader could read"), std::string::npos) << not_kept[0];
}

TEST(MeshIO, AnObjsTextureOptionsAndPathsFromAnotherMachineAreRead) {
  // What exporters write after map_Kd: options before the file (Blender's `-s` for a scaled
  // mapping, `-bm` on bump maps), the file named by the path it had on the artist's machine, or
  // not there at all. (The options were read as part of the file name, and the texture was lost,
  // as was one named by a Windows path, without a word.)
  TempDir dir;
  const std::string png = render::encode_png({1, 0, 0, 0, 0, 1}, 2, 1);
  dir.write("skin.png", png);
  dir.write("cloth map.png", png);
  dir.write("quad.mtl",
            "newmtl skin\nmap_Kd -blendu on -s 2 4 1 -o 0.25 0.5 -mm 0 1 -bm 1.0 C:\\Users\\art\\hero\\skin.png\n"
            "newmtl cloth\nmap_Kd cloth map.png\nnewmtl lost\nmap_Kd -clamp on lost.png\n");
  dir.write("quad.obj",
            "mtllib quad.mtl\nv 0 0 0\nv 1 0 0\nv 1 1 0\nv 0 1 0\nv 2 0 0\nvt 0 0\nvt 1 0\nvt 1 1\nvt 0 1\n"
            "usemtl skin\nf 1/1 2/2 3/3\nusemtl cloth\nf 1/1 3/3 4/4\nusemtl lost\nf 2/1 5/2 3/3\n");
  std::vector<std::string> not_kept;
  const auto m = load_mesh(dir.file("quad.obj"), {}, nullptr, &not_kept);
  std::map<std::string, const Texture*> by_name;
  for (const auto& material : m->materials) by_name[material.name] = &material.base_texture;
  ASSERT_EQ(by_name.size(), 3u);
  ASSERT_TRUE(by_name.count("skin") && by_name.count("cloth") && by_name.count("lost"));
  EXPECT_EQ(by_name["skin"]->bytes, png);
  EXPECT_EQ(by_name["cloth"]->bytes, png);
  EXPECT_TRUE(by_name["lost"]->bytes.empty());
  // OBJ's (u, v) looks up (0.25 + 2u, 0.5 + 4v), v up: in scaffold's frame, v down, the offset's v
  // is 1 - 4 - 0.5.
  EXPECT_EQ(by_name["skin"]->scale, glm::vec2(2, 4));
  EXPECT_EQ(by_name["skin"]->offset, glm::vec2(0.25f, -3.5f));
  const glm::vec2 obj_uv(0.1f, 0.2f), looked_up(0.25f + 2 * obj_uv.x, 0.5f + 4 * obj_uv.y);
  EXPECT_LT(glm::length(by_name["skin"]->place({obj_uv.x, 1 - obj_uv.y}) - glm::vec2(looked_up.x, 1 - looked_up.y)), 1e-6f);
  EXPECT_FALSE(by_name["cloth"]->transformed());
  ASSERT_EQ(not_kept.size(), 1u);
  EXPECT_EQ(not_kept[0], "the texture 'lost.png' (map_Kd), which is not beside the mesh");
  // Written to an OBJ, the placement goes into the .mtl as -o and -s, and reads back the same.
  save(*m, dir.file("again.obj"));
  const std::string mtl = test::read(dir.file("again.mtl"));
  EXPECT_NE(mtl.find("map_Kd -o 0.25 0.5 -s 2 4 again_skin.png"), std::string::npos) << mtl;
  bool found = false;
  const auto again = load_mesh(dir.file("again.obj"));
  for (const auto& material : again->materials)
    if (material.base_texture.bytes == png && material.base_texture.transformed()) {
      found = true;
      EXPECT_EQ(material.base_texture.scale, glm::vec2(2, 4));
      EXPECT_EQ(material.base_texture.offset, glm::vec2(0.25f, -3.5f));
    }
  EXPECT_TRUE(found) << mtl;
  // The same through Assimp's readers: Debian's spider.fbx names its textures by the folder they
  // had when it was made, D:\projects\assimp_int\test\models\OBJ\, and LoadMesh says so.
  not_kept.clear();
  load_mesh(kModels + "FBX/spider.fbx", {}, nullptr, &not_kept);
  ASSERT_FALSE(not_kept.empty());
  EXPECT_EQ(not_kept[0].rfind("the texture 'D:\\projects\\assimp_int\\test\\models\\OBJ\\", 0), 0u) << not_kept[0];
  // And a .gltf copied without its image.
  const std::string box = kModels + "glTF2/BoxTextured-glTF/";
  dir.write("box.gltf", test::read(box + "BoxTextured.gltf"));
  dir.write("BoxTextured0.bin", test::read(box + "BoxTextured0.bin"));
  not_kept.clear();
  EXPECT_TRUE(load_mesh(dir.file("box.gltf"), {}, nullptr, &not_kept)->materials[0].base_texture.bytes.empty());
  EXPECT_EQ(not_kept, std::vector<std::string>{"the image 'CesiumLogoFlat.png', which is not beside the mesh"});
}

TEST(MeshIO, AFileNamedInAnotherCaseIsFoundAsWindowsWouldFindIt) {
  // A character made on Windows names its files as Windows reads them, ignoring case; copied to
  // Linux, its folder spells them otherwise. Each is found, as Blender's importers find it, and
  // the cache watches the file read.
  TempDir dir;
  const std::string png = render::encode_png({1, 0, 0, 0, 0, 1}, 2, 1);
  fs::create_directories(dir.file("textures"));
  dir.write("textures/skin.png", png);
  dir.write("Quad.MTL", "newmtl skin\nmap_Kd Textures\\Skin.PNG\n");
  dir.write("quad.obj", "mtllib quad.mtl\nv 0 0 0\nv 1 0 0\nv 1 1 0\nvt 0 0\nvt 1 0\nvt 1 1\nusemtl skin\nf 1/1 2/2 3/3\n");
  std::vector<std::string> side, not_kept;
  auto m = load_mesh(dir.file("quad.obj"), {}, &side, &not_kept);
  ASSERT_EQ(m->materials.size(), 1u);
  EXPECT_EQ(m->materials[0].base_texture.bytes, png);
  EXPECT_TRUE(not_kept.empty()) << not_kept[0];
  auto watched = [&](const std::string& file) {
    return std::find(side.begin(), side.end(), fs::absolute(dir.file(file)).lexically_normal().string()) != side.end();
  };
  EXPECT_TRUE(watched("Quad.MTL") && watched("textures/skin.png"));
  // A library not there in any case is said to be missing (it was dropped without a word).
  fs::remove(dir.file("Quad.MTL"));
  not_kept.clear();
  EXPECT_TRUE(load_mesh(dir.file("quad.obj"), {}, nullptr, &not_kept)->materials.empty());
  EXPECT_EQ(not_kept, std::vector<std::string>{"the materials of 'quad.mtl', which is not beside the mesh"});
  // The same through Assimp's readers: a Collada file naming its image in another case.
  const std::string dae = test::read(kModels + "Collada/duck.dae");
  ASSERT_NE(dae.find("duckCM.tga"), std::string::npos);
  dir.write("duck.dae", dae);
  dir.write("DUCKCM.TGA", test::read(kModels + "Collada/duckCM.tga"));
  not_kept.clear();
  m = load_mesh(dir.file("duck.dae"), {}, nullptr, &not_kept);
  ASSERT_EQ(m->materials.size(), 1u);
  EXPECT_FALSE(m->materials[0].base_texture.bytes.empty());
  for (const auto& what : not_kept) EXPECT_EQ(what.find("not beside"), std::string::npos) << what;
  // Debian's Collada/earthCylindrical.DAE names its texture from the root of a Windows drive and
  // in another case, \\..\\LWO\\LWO2\\MappingModes\\EarthCylindric.jpg: it is found from the
  // mesh's folder. Its material's transparency of 0, as 3ds Max writes one with none, is opaque,
  // as Blender reads it (the globe came out invisible).
  not_kept.clear();
  m = load_mesh(kModels + "Collada/earthCylindrical.DAE", {}, nullptr, &not_kept);
  EXPECT_TRUE(not_kept.empty()) << not_kept[0];
  ASSERT_EQ(m->materials.size(), 1u);
  EXPECT_EQ(m->materials[0].base_texture.bytes, test::read(kModels + "LWO/LWO2/MappingModes/earthCylindric.jpg"));
  EXPECT_EQ(m->materials[0].base_color.a, 1.0f);
  EXPECT_EQ(m->materials[0].alpha_mode, "OPAQUE");
  // And a .gltf whose buffer and image are spelled otherwise on the disk.
  const std::string box = kModels + "glTF2/BoxTextured-glTF/";
  dir.write("box.gltf", test::read(box + "BoxTextured.gltf"));
  dir.write("boxtextured0.BIN", test::read(box + "BoxTextured0.bin"));
  dir.write("cesiumlogoflat.png", test::read(box + "CesiumLogoFlat.png"));
  not_kept.clear(), side.clear();
  m = load_mesh(dir.file("box.gltf"), {}, &side, &not_kept);
  EXPECT_EQ(m->materials[0].base_texture.bytes, test::read(box + "CesiumLogoFlat.png"));
  EXPECT_TRUE(not_kept.empty()) << not_kept[0];
  EXPECT_TRUE(watched("cesiumlogoflat.png") && watched("boxtextured0.BIN"));
  // A name that matches nothing in any case is still missing.
  fs::remove(dir.file("cesiumlogoflat.png"));
  not_kept.clear();
  EXPECT_TRUE(load_mesh(dir.file("box.gltf"), {}, nullptr, &not_kept)->materials[0].base_texture.bytes.empty());
  EXPECT_EQ(not_kept, std::vector<std::string>{"the image 'CesiumLogoFlat.png', which is not beside the mesh"});
}

TEST(MeshIO, ATextureProjectedOntoTheSurfaceGetsItsUVs) {
  // LightWave and 3ds Max map a texture by projection (planar, cylindrical, spherical), with no
  // UVs in the file: Debian's LWO/LWO2/MappingModes globes came out black, every vertex at UV
  // (0, 0), one dark texel. Assimp's projection now gives them UVs, as those programs show them.
  for (const char* name : {"earth_cylindrical_y.lwo", "earth_planar_z.lwo", "earth_spherical_x.lwo"}) {
    const auto m = load_mesh(kModels + "LWO/LWO2/MappingModes/" + name);
    ASSERT_EQ(m->uvs.size(), m->vertex_count()) << name;
    glm::vec2 low(1e9f), high(-1e9f);
    for (const auto& uv : m->uvs) low = glm::min(low, uv), high = glm::max(high, uv);
    EXPECT_GT(high.x - low.x, 0.5f) << name;
    EXPECT_GT(high.y - low.y, 0.5f) << name;
    ASSERT_FALSE(m->materials.empty());
    EXPECT_FALSE(m->materials[0].base_texture.bytes.empty()) << name;
  }
}

TEST(MeshIO, ATexturesSamplingGoesThroughTheGlb) {
  // How a texture is sampled (glTF's sampler: a pixel-art texture's NEAREST, an atlas's
  // CLAMP_TO_EDGE) was dropped, and every texture came out repeating and filtered as the reader
  // chose. Khronos's textured box mirrors its texture across and clamps it up and down; it goes
  // through the cache and the .glb as it came (validator clean); a texture sampled by default
  // writes no sampler.
  TempDir dir;
  const auto box = load_mesh(kModels + "glTF2/BoxTextured-glTF/BoxTextured.gltf");
  ASSERT_EQ(box->materials.size(), 1u);
  const Texture& t = box->materials[0].base_texture;
  EXPECT_EQ(std::vector<int>({t.mag_filter, t.min_filter, t.wrap_s, t.wrap_t}), std::vector<int>({9729, 9986, 33648, 33071}));
  EXPECT_EQ(test::through_cache(*box)->materials, box->materials);
  save(*box, dir.file("box.glb"));
  EXPECT_EQ(validator_errors(dir.file("box.glb")), 0);
  const auto j = glb_json(dir.file("box.glb"));
  ASSERT_EQ(j["samplers"].size(), 1u);
  EXPECT_EQ(j["samplers"][0], nlohmann::json({{"magFilter", 9729}, {"minFilter", 9986}, {"wrapS", 33648}, {"wrapT", 33071}}));
  EXPECT_EQ(j["textures"][0]["sampler"], 0);
  EXPECT_EQ(load_mesh(dir.file("box.glb"))->materials, box->materials);
  // The same image sampled two ways: one image, two textures.
  Mesh two = *box;
  two.materials.push_back(two.materials[0]);
  two.materials[1].name = "repeating";
  Texture& plain = two.materials[1].base_texture;
  plain.mag_filter = plain.min_filter = plain.wrap_s = plain.wrap_t = 0;
  for (size_t k = 0; k < two.triangle_materials.size(); k += 2) two.triangle_materials[k] = 1;
  save(two, dir.file("two.glb"));
  EXPECT_EQ(validator_errors(dir.file("two.glb")), 0);
  const auto j2 = glb_json(dir.file("two.glb"));
  EXPECT_EQ(j2["images"].size(), 1u);
  ASSERT_EQ(j2["textures"].size(), 2u);
  EXPECT_EQ(j2["samplers"].size(), 1u);
  EXPECT_EQ(j2["textures"][0].contains("sampler") + j2["textures"][1].contains("sampler"), 1);
  // Through Assimp's readers: Debian's Collada duck with its texture clamped across and mirrored
  // up and down, as Maya's and 3ds Max's Collada exporters write it.
  std::string dae = test::read(kModels + "Collada/duck.dae");
  const std::string texture = "<texture texture=\"file2-sampler\" texcoord=\"TEX0\"/>";
  ASSERT_NE(dae.find(texture), std::string::npos);
  dae.replace(dae.find(texture), texture.size(),
              "<texture texture=\"file2-sampler\" texcoord=\"TEX0\"><extra><technique profile=\"MAYA\"><wrapU>0</wrapU>"
              "<mirrorV>1</mirrorV></technique></extra></texture>");
  dir.write("duck.dae", dae);
  dir.write("duckCM.tga", test::read(kModels + "Collada/duckCM.tga"));
  const auto duck = load_mesh(dir.file("duck.dae"));
  ASSERT_EQ(duck->materials.size(), 1u);
  EXPECT_EQ(duck->materials[0].base_texture.wrap_s, 33071);
  EXPECT_EQ(duck->materials[0].base_texture.wrap_t, 33648);
  EXPECT_EQ(load_mesh(kModels + "Collada/duck.dae")->materials[0].base_texture.wrap_s, 0) << "repeating, as the file says nothing";
}

TEST(MeshIO, AFilesCopyrightNoticeGoesWithTheMesh) {
  // A licensed character carries its notice: Debian's Collada duck, "Copyright 2006 Sony Computer
  // Entertainment Inc. Licensed under the SCEA Shared Source License...". It was dropped; now it
  // goes through the cache into a .glb's asset.copyright (validator clean, and read back) and to
  // the top of an OBJ as comments.
  TempDir dir;
  const auto duck = load_mesh(kModels + "Collada/duck.dae");
  EXPECT_EQ(duck->copyright.rfind("Copyright 2006 Sony Computer Entertainment Inc.\nLicensed under the SCEA Shared Source License", 0), 0u)
      << duck->copyright;
  EXPECT_EQ(test::through_cache(*duck)->copyright, duck->copyright);
  save(*duck, dir.file("duck.glb"));
  EXPECT_EQ(validator_errors(dir.file("duck.glb")), 0);
  EXPECT_EQ(glb_json(dir.file("duck.glb"))["asset"]["copyright"], duck->copyright);
  EXPECT_EQ(load_mesh(dir.file("duck.glb"))->copyright, duck->copyright);
  save(*duck, dir.file("duck.obj"));
  const std::string obj = test::read(dir.file("duck.obj"));
  EXPECT_EQ(obj.rfind("# Copyright 2006 Sony Computer Entertainment Inc.\n# Licensed under the SCEA Shared Source License", 0), 0u) << obj.substr(0, 300);
  EXPECT_EQ(load_mesh(dir.file("duck.obj"))->triangles.size(), duck->triangles.size()) << "the comments read past";
  EXPECT_TRUE(load_mesh(kModels + "Collada/human.zae")->copyright.empty());
}

TEST(MeshIO, AWebPTextureGoesThroughTheGlbAndBesideAnObj) {
  // glTF-Transform and engines' pipelines write a character's textures as WebP (EXT_texture_webp):
  // the textured box with its image a WebP (tests/data/checker.webp, 4 x 4), read, written to a
  // .glb (validator clean, the extension required since there is no fallback) and beside an OBJ,
  // and read back, the same bytes; the renderer decodes it. With a PNG fallback beside it, the
  // fallback is what is kept.
  TempDir dir;
  const std::string webp = test::read(std::string(SCAFFOLD_SOURCE_DIR) + "/tests/data/checker.webp");
  save(*load_mesh(kModels + "glTF2/BoxTextured-glTF-Binary/BoxTextured.glb"), dir.file("box.glb"));
  const Glb box = read_glb(dir.file("box.glb"));
  ASSERT_EQ(box.json["images"].size(), 1u);
  auto with_webp = [&](bool fallback) {
    Glb g = box;
    g.bin.append((4 - g.bin.size() % 4) % 4, '\0');
    g.json["bufferViews"].push_back({{"buffer", 0}, {"byteOffset", g.bin.size()}, {"byteLength", webp.size()}});
    g.bin += webp;
    g.json["images"].push_back({{"bufferView", g.json["bufferViews"].size() - 1}, {"mimeType", "image/webp"}});
    auto& texture = g.json["textures"][0];
    if (!fallback) texture.erase("source");
    texture["extensions"]["EXT_texture_webp"]["source"] = 1;
    g.json["extensionsUsed"].push_back("EXT_texture_webp");
    if (!fallback) g.json["extensionsRequired"].push_back("EXT_texture_webp");
    const std::string path = dir.file(fallback ? "both.glb" : "webp.glb");
    write_glb(g, path);
    return path;
  };
  std::vector<std::string> not_kept;
  const auto m = load_mesh(with_webp(false), {}, nullptr, &not_kept);
  EXPECT_TRUE(not_kept.empty()) << not_kept.front();
  ASSERT_EQ(m->materials.size(), 1u);
  EXPECT_EQ(m->materials[0].base_texture.mime, "image/webp");
  EXPECT_EQ(m->materials[0].base_texture.bytes, webp);
  save(*m, dir.file("again.glb"));
  EXPECT_EQ(validator_errors(dir.file("again.glb")), 0);
  const nlohmann::json j = glb_json(dir.file("again.glb"));
  EXPECT_EQ(j["extensionsRequired"], nlohmann::json::array({"EXT_texture_webp"}));
  EXPECT_FALSE(j["textures"][0].contains("source"));
  EXPECT_EQ(j["images"][j["textures"][0]["extensions"]["EXT_texture_webp"]["source"].get<int>()]["mimeType"], "image/webp");
  EXPECT_EQ(load_mesh(dir.file("again.glb"))->materials[0].base_texture.bytes, webp);
  save(*m, dir.file("box.obj"));
  EXPECT_EQ(test::read(dir.file("box_" + m->materials[0].name + ".webp")), webp);
  EXPECT_EQ(load_mesh(dir.file("box.obj"))->materials[0].base_texture.bytes, webp);
  const render::Image image = render::decode_image(webp, image_extension("image/webp"));
  ASSERT_EQ(image.width, 4);
  ASSERT_EQ(image.height, 4);
  EXPECT_NEAR(image.pixels[0], 220 / 255.0f, 0.01f);  // the first square red, the next blue
  EXPECT_NEAR(image.pixels[2 * image.channels + 2], 200 / 255.0f, 0.01f);
  // A WebP beside a PNG fallback: the fallback, which every reader reads.
  EXPECT_EQ(load_mesh(with_webp(true))->materials[0].base_texture.mime, "image/png");
}

TEST(MeshIO, AKtx2TextureGoesThroughTheGlbAndIsLeftOutOfAnObj) {
  // A game's shipped characters have their textures in KTX2 (Basis Universal, KHR_texture_basisu),
  // as gltfpack -tc and glTF-Transform write them: tests/data/ktx2_quad.glb (make_ktx2.py), its
  // one texture KTX2 with no fallback. Read, written to a .glb with the extension required, and
  // read back, the same bytes; the validator, which does not know the extension, passes it but for
  // not recognising the image. An OBJ leaves it out (no OBJ reader reads KTX2): no file beside it,
  // no map in the .mtl. With a PNG fallback beside it, the fallback is what is kept.
  TempDir dir;
  const std::string data = std::string(SCAFFOLD_SOURCE_DIR) + "/tests/data/";
  const std::string ktx2 = test::read(data + "checker.ktx2");
  std::vector<std::string> not_kept;
  const auto m = load_mesh(data + "ktx2_quad.glb", {}, nullptr, &not_kept);
  EXPECT_TRUE(not_kept.empty()) << not_kept.front();
  ASSERT_EQ(m->materials.size(), 1u);
  EXPECT_EQ(m->materials[0].base_texture.mime, "image/ktx2");
  EXPECT_EQ(m->materials[0].base_texture.bytes, ktx2);
  save(*m, dir.file("again.glb"));
  EXPECT_EQ(validator_errors(dir.file("again.glb"), {"warning VALUE_NOT_IN_LIST: Invalid value 'image/ktx2'. Valid values are ('image/jpeg', "
                                                     "'image/png'). (/images/0/mimeType)",
                                                     "warning IMAGE_UNRECOGNIZED_FORMAT: Image format not recognized. (/images/0)"}),
            0);
  const Glb again = read_glb(dir.file("again.glb"));
  EXPECT_EQ(again.json["extensionsRequired"], nlohmann::json::array({"KHR_texture_basisu"}));
  EXPECT_FALSE(again.json["textures"][0].contains("source"));
  EXPECT_EQ(again.json["images"][again.json["textures"][0]["extensions"]["KHR_texture_basisu"]["source"].get<int>()]["mimeType"], "image/ktx2");
  EXPECT_EQ(load_mesh(dir.file("again.glb"))->materials[0].base_texture.bytes, ktx2);
  save(*m, dir.file("quad.obj"));
  EXPECT_FALSE(fs::exists(dir.file("quad_skin.ktx2")));
  EXPECT_EQ(test::read(dir.file("quad.mtl")).find("map_Kd"), std::string::npos) << test::read(dir.file("quad.mtl"));
  EXPECT_TRUE(load_mesh(dir.file("quad.obj"))->materials[0].base_texture.bytes.empty());
  // With a PNG fallback (the texture's own source) beside the KTX2: the fallback.
  Glb both = read_glb(data + "ktx2_quad.glb");
  const std::string png = render::encode_png(std::vector<float>(4 * 4 * 3, 0.5f), 4, 4, 3);
  both.bin.append((4 - both.bin.size() % 4) % 4, '\0');
  both.json["bufferViews"].push_back({{"buffer", 0}, {"byteOffset", both.bin.size()}, {"byteLength", png.size()}});
  both.bin += png;
  both.json["images"].push_back({{"bufferView", both.json["bufferViews"].size() - 1}, {"mimeType", "image/png"}});
  both.json["textures"][0]["source"] = 1;
  both.json.erase("extensionsRequired");
  write_glb(both, dir.file("both.glb"));
  EXPECT_EQ(load_mesh(dir.file("both.glb"))->materials[0].base_texture.bytes, png);
}

TEST(MeshIO, CustomPropertiesGoThroughTheGlbWithTheirObjectsAndMaterials) {
  // Custom properties, as Blender exports them (glTF's `extras`): an object's node's and mesh's, a
  // material's and a joint's are kept, through the cache and into the .glb (the mesh's beside
  // scaffold's own part list); an empty's, which a Mesh has no place for, are said.
  TempDir dir;
  save(*load_mesh(kModels + "glTF2/BoxTextured-glTF-Binary/BoxTextured.glb"), dir.file("box.glb"));
  Glb g = read_glb(dir.file("box.glb"));
  const nlohmann::json extras = {{"surface", "painted metal"}, {"lod", 2}};
  g.json["materials"][0]["extras"] = extras;
  g.json["nodes"][0]["extras"] = {{"collider", true}};
  g.json["meshes"][0]["extras"] = {{"exported_from", "max"}};
  write_glb(g, dir.file("custom.glb"));
  std::vector<std::string> not_kept;
  const auto m = load_mesh(dir.file("custom.glb"), {}, nullptr, &not_kept);
  EXPECT_TRUE(not_kept.empty()) << not_kept.front();
  ASSERT_EQ(m->materials.size(), 1u);
  EXPECT_EQ(nlohmann::json::parse(m->materials[0].gltf_extras), extras);
  ASSERT_EQ(m->component_extras.size(), 1u);
  EXPECT_EQ(nlohmann::json::parse(m->component_extras[0].node), nlohmann::json({{"collider", true}}));
  EXPECT_EQ(nlohmann::json::parse(m->component_extras[0].mesh), nlohmann::json({{"exported_from", "max"}}));
  const auto cached = test::through_cache(*m);
  EXPECT_EQ(cached->materials, m->materials);
  EXPECT_EQ(cached->component_extras, m->component_extras);
  Parts parts;
  parts.names = {"body"};
  parts.labels.assign(m->vertex_count(), 0);
  save(*m, dir.file("again.glb"), &parts);
  EXPECT_EQ(validator_errors(dir.file("again.glb")), 0);
  const auto j = glb_json(dir.file("again.glb"));
  EXPECT_EQ(j["materials"][0]["extras"], extras);
  EXPECT_EQ(j["nodes"][0]["extras"], nlohmann::json({{"collider", true}}));
  EXPECT_EQ(j["meshes"][0]["extras"], nlohmann::json({{"exported_from", "max"}, {"parts", {"body"}}}));
  not_kept.clear();
  const auto again = load_mesh(dir.file("again.glb"), {}, nullptr, &not_kept);
  EXPECT_TRUE(not_kept.empty()) << not_kept.front();
  EXPECT_EQ(again->component_extras, m->component_extras);
  // A joint's (a bone's, as Blender exports its custom properties; a game reads a socket's name or
  // a physics shape there) are kept with the skin and written back on the joint's node. The node
  // scaffold writes above the joints is an empty: its custom properties are said.
  save(*load_mesh(kModels + "X/BCN_Epileptic.X"), dir.file("bcn.glb"));
  Glb bcn = read_glb(dir.file("bcn.glb"));
  const int bone = bcn.json["skins"][0]["joints"][5];
  const std::string bone_name = bcn.json["nodes"][bone]["name"];
  bcn.json["nodes"][bone]["extras"] = {{"socket", "hand_prop"}, {"twist", 0.5}};
  for (auto& node : bcn.json["nodes"])
    if (node.value("name", "") == "skeleton") node["extras"] = {{"exporter", "scaffold"}};
  write_glb(bcn, dir.file("bone.glb"));
  not_kept.clear();
  const auto rigged = load_mesh(dir.file("bone.glb"), {}, nullptr, &not_kept);
  EXPECT_EQ(not_kept, std::vector<std::string>{"custom properties (glTF extras) of 1 node that holds no mesh and is no joint (an empty)"});
  ASSERT_TRUE(rigged->skin);
  const Skin& skin = *rigged->skin;
  ASSERT_EQ(skin.joint_extras.size(), skin.joint_count());
  const size_t at = std::find(skin.joint_names.begin(), skin.joint_names.end(), bone_name) - skin.joint_names.begin();
  ASSERT_LT(at, skin.joint_count());
  EXPECT_EQ(nlohmann::json::parse(skin.joint_extras[at]), nlohmann::json({{"socket", "hand_prop"}, {"twist", 0.5}}));
  EXPECT_EQ(std::count(skin.joint_extras.begin(), skin.joint_extras.end(), ""), static_cast<long>(skin.joint_count() - 1));
  EXPECT_EQ(test::through_cache(*rigged)->skin->joint_extras, skin.joint_extras);
  save(*rigged, dir.file("bone_again.glb"));
  EXPECT_EQ(validator_errors(dir.file("bone_again.glb")), 0);
  const auto written = glb_json(dir.file("bone_again.glb"));
  size_t with = 0;
  for (const auto& node : written["nodes"])
    if (node.contains("extras")) {
      ++with;
      EXPECT_EQ(node["name"], bone_name);
      EXPECT_EQ(node["extras"], nlohmann::json({{"socket", "hand_prop"}, {"twist", 0.5}}));
    }
  EXPECT_EQ(with, 1u);
}

TEST(MeshIO, VertexColoursGoThroughEveryFormatThatHoldsThem) {
  // A game character's painted masks and tints are its vertex colours: read from a Collada file,
  // and written to and read back from every format that holds them, in glTF's linear light, as
  // the formats other than glTF hold them sRGB-encoded.
  TempDir dir;
  auto painted = load_mesh(kModels + "Collada/kwxport_test_vcolors.dae");
  ASSERT_EQ(painted->colors.size(), painted->vertex_count());
  for (size_t v = 0; v < painted->vertex_count(); ++v) {
    // kwxport's box is white, its bottom front edge red and its top back edge green.
    const glm::vec3 p = painted->positions[v];
    const glm::vec4 want = p.y < 0 && p.z > 0 ? glm::vec4(1, 0, 0, 1) : p.y > 0 && p.z < 0 ? glm::vec4(0, 1, 0, 1) : glm::vec4(1);
    EXPECT_EQ(painted->colors[v], want) << "vertex " << v;
  }
  EXPECT_TRUE(load_mesh(kModels + "Collada/human.zae")->colors.empty()) << "a mesh without colours gets none";

  // A tetrahedron, each corner its own colour and its own place (so that a format's own vertex
  // order cannot hide a colour moved to another corner).
  Mesh m;
  m.source = "tetra";
  m.positions = {{0, 0, 0}, {1, 0, 0}, {0, 1, 0}, {0, 0, 1}};
  m.triangles = {{0, 2, 1}, {0, 1, 3}, {0, 3, 2}, {1, 2, 3}};
  m.colors = {{0.2f, 0.5f, 0.8f, 0.6f}, {1, 0, 0, 1}, {0.05f, 0.9f, 0.3f, 1}, {0.5f, 0.5f, 0.5f, 0.25f}};
  compute_normals(m);
  for (const char* ext : {".glb", ".gltf", ".obj", ".ply", ".fbx"}) {
    const std::string out = dir.file(std::string("tetra") + ext);
    save(m, out);
    if (std::string(ext) == ".glb") {
      EXPECT_EQ(validator_errors(out), 0);
    }
    auto back = load_mesh(out);
    ASSERT_EQ(back->colors.size(), back->vertex_count()) << ext;
    const bool alpha = std::string(ext) != ".obj";  // OBJ's `v x y z r g b` has none: opaque
    const float within = std::string(ext) == ".ply" ? 0.01f : 1e-5f;  // PLY's are bytes
    for (size_t v = 0; v < back->vertex_count(); ++v) {
      const auto k = std::find(m.positions.begin(), m.positions.end(), back->positions[v]) - m.positions.begin();
      ASSERT_LT(k, 4) << ext;
      for (int c = 0; c < 3; ++c) EXPECT_NEAR(back->colors[v][c], m.colors[k][c], within) << ext << " corner " << k;
      EXPECT_NEAR(back->colors[v].a, alpha ? m.colors[k].a : 1.0f, within) << ext << " corner " << k;
    }
  }
  // The OBJ holds them sRGB-encoded, as painted: linear 0.2 is 0.4845.
  const std::string obj = test::read(dir.file("tetra.obj"));
  EXPECT_NE(obj.find("v 0 0 0 0.484"), std::string::npos) << obj.substr(0, 300);
  // STL holds none; the cache keeps them.
  save(m, dir.file("tetra.stl"));
  EXPECT_TRUE(load_mesh(dir.file("tetra.stl"))->colors.empty());
  EXPECT_EQ(test::through_cache(m)->colors, m.colors);
  // A colour out of 0 to 1 in a payload is corrupt, not drawn.
  Mesh bad = m;
  bad.colors[2].g = 1.5f;
  EXPECT_THROW(validate_mesh(bad), std::runtime_error);
}

TEST(MeshIO, BlendShapesGoThroughGltfAndFbx) {
  // A face's smile and blink are its blend shapes: read from Khronos's morphing cube, named and
  // weighted as a glTF names them, and written to and read back from .glb and .fbx; the cache
  // keeps them, and LoadMesh's axes turn them with the mesh.
  TempDir dir;
  const std::string cube_file = kModels + "glTF2/glTF-Sample-Models/AnimatedMorphCube-glTF/AnimatedMorphCube.gltf";
  auto cube = load_mesh(cube_file);
  ASSERT_EQ(cube->morphs.size(), 2u);
  EXPECT_EQ(cube->morphs[0].name, "target_0") << "the file names none";
  size_t moved = 0;
  for (const auto& d : cube->morphs[0].positions) moved += d != glm::vec3(0);
  EXPECT_EQ(moved, 12u) << "the cube's top face's corners, three copies each for its three faces' normals";
  EXPECT_EQ(cube->morphs[1].normals.size(), cube->vertex_count());
  Mesh m = *cube;
  m.morphs[0].name = "smile", m.morphs[1].name = "blink", m.morphs[0].weight = 0.25f;
  save(m, dir.file("cube.glb"));
  EXPECT_EQ(validator_errors(dir.file("cube.glb")), 0);
  EXPECT_EQ(glb_json(dir.file("cube.glb"))["meshes"][0]["extras"]["targetNames"], nlohmann::json({"smile", "blink"}));
  auto glb = load_mesh(dir.file("cube.glb"));
  EXPECT_EQ(glb->morphs, m.morphs);
  save(m, dir.file("cube.fbx"));
  auto fbx = load_mesh(dir.file("cube.fbx"));
  ASSERT_EQ(fbx->morphs.size(), 2u);
  EXPECT_EQ(fbx->morphs[0].name, "smile");
  EXPECT_EQ(fbx->morphs[1].name, "blink");
  for (size_t v = 0; v < fbx->vertex_count(); ++v) {
    // The FBX's vertices in its own order: each matched by place and normal.
    size_t k = 0;
    while (k < m.vertex_count() && (glm::length(m.positions[k] - fbx->positions[v]) > 1e-5f || glm::dot(m.normals[k], fbx->normals[v]) < 0.99f)) ++k;
    ASSERT_LT(k, m.vertex_count()) << "vertex " << v;
    for (int t = 0; t < 2; ++t) EXPECT_LT(glm::length(fbx->morphs[t].positions[v] - m.morphs[t].positions[k]), 1e-5f) << t << " at " << v;
  }
  EXPECT_EQ(test::through_cache(m)->morphs, m.morphs);
  // Read Z-up, the offsets turn with the vertices: the file's +y is scaffold's -z.
  auto turned = load_mesh(cube_file, LoadOptions{"+z", "-y"});
  for (size_t v = 0; v < cube->vertex_count(); ++v) {
    const glm::vec3 d = cube->morphs[0].positions[v], e = turned->morphs[0].positions[v];
    ASSERT_EQ(e, glm::vec3(d.x, d.z, -d.y)) << "vertex " << v;
  }
}

// A binary FBX's nodes, as Blender's importer reads them: each node's end offset, and after the
// children of a node that has any, the 25 zero bytes that end them. Returns each node's name and
// whether its children were so ended; fails the test on a node that is not well formed.
std::vector<std::pair<std::string, bool>> fbx_nodes(const std::string& f) {
  std::vector<std::pair<std::string, bool>> out;
  EXPECT_EQ(f.compare(0, 20, "Kaydara FBX Binary  "), 0);
  uint32_t version = 0;
  std::memcpy(&version, f.data() + 23, 4);
  EXPECT_EQ(version, 7500u);
  auto u64 = [&](size_t at) {
    uint64_t v = 0;
    if (at + 8 <= f.size()) std::memcpy(&v, f.data() + at, 8);
    return v;
  };
  const std::string record(25, '\0');
  std::function<size_t(size_t)> node = [&](size_t at) -> size_t {
    const uint64_t end = u64(at), length = u64(at + 16);
    const size_t name = static_cast<unsigned char>(f[at + 24]);
    size_t next = at + 25 + name + length;
    const size_t me = out.size();
    out.emplace_back(f.substr(at + 25, name), false);
    bool children = false;
    while (next < end && f.compare(next, 25, record) != 0) next = node(next), children = true;
    if (next < end) out[me].second = true, next += 25;
    EXPECT_EQ(next, end) << out[me].first << " at " << at;
    if (children) {
      EXPECT_TRUE(out[me].second) << out[me].first << "'s children are not ended";
    }
    return end;
  };
  size_t at = 27;
  while (at < f.size() && u64(at) != 0) at = node(at);
  EXPECT_EQ(f.compare(at, 25, record), 0) << "the top level is not ended";
  return out;
}

TEST(MeshIO, AJointOrientPlaysWhereMayaPutsIt) {
  // Maya writes a joint's orient as its FBX PreRotation, between its translation and its keyed
  // rotation: local = T * PreRotation * R * S. A rig from Maya has one on most joints; Assimp
  // reads it as helper nodes above the joint, while the joint's keys already hold it, which would
  // turn the joint by it twice as it plays. BCN_Epileptic's FBX with a PreRotation given to the
  // left clavicle, whose arm hangs from it: every joint, at every moment, is where T * P * R * S
  // puts it, and no helper becomes a joint. The same for a rotation pivot p (T * p * R * -p * S)
  // and a post-rotation Q (T * R * Q^-1 * S), which Max and MotionBuilder write.
  TempDir dir;
  const auto m = load_mesh(kModels + "X/BCN_Epileptic.X");
  const std::string fbx = encode_mesh(*m, nullptr, dir.file("bcn.fbx"), {}, FbxForm::Ascii).bytes;
  const Skin& s = *m->skin;
  size_t clavicle = 0;
  for (size_t j = 0; j < s.joint_count(); ++j)
    if (s.joint_names[j] == "B_Clavicle_Left") clavicle = j;
  ASSERT_GE(s.parents[clavicle], 0);
  auto below = [&](size_t j) {  // the clavicle or a joint under it
    for (int k = static_cast<int>(j); k >= 0; k = s.parents[k])
      if (static_cast<size_t>(k) == clavicle) return true;
    return false;
  };
  const glm::mat4 turn = glm::rotate(glm::mat4(1), glm::radians(30.0f), glm::vec3(1, 0, 0));
  const glm::vec3 pivot(0.05f, -0.03f, 0.02f);
  // Each case: the clavicle's properties, and its local frame from the one without them (T, and
  // its rotation and scale R * S, the scale from the lengths of the columns).
  using Local = std::function<glm::mat4(glm::vec3 t, glm::mat4 r, glm::mat4 s)>;
  const std::vector<std::tuple<std::string, std::string, Local>> cases = {
      {"PreRotation", "P: \"PreRotation\", \"Vector3D\", \"Vector\", \"\", 30, 0, 0",
       [&](glm::vec3 t, glm::mat4 r, glm::mat4 sc) { return glm::translate(glm::mat4(1), t) * turn * r * sc; }},
      {"RotationPivot", "P: \"RotationPivot\", \"Vector3D\", \"Vector\", \"\", 0.05, -0.03, 0.02",
       [&](glm::vec3 t, glm::mat4 r, glm::mat4 sc) {
         return glm::translate(glm::mat4(1), t + pivot) * r * glm::translate(glm::mat4(1), -pivot) * sc;
       }},
      {"PostRotation", "P: \"PostRotation\", \"Vector3D\", \"Vector\", \"\", 30, 0, 0",
       [&](glm::vec3 t, glm::mat4 r, glm::mat4 sc) { return glm::translate(glm::mat4(1), t) * r * glm::inverse(turn) * sc; }},
  };
  for (const auto& [name, property, frame] : cases) {
    std::string text = fbx;
    const size_t model = text.find("\"Model::B_Clavicle_Left\"");
    ASSERT_NE(model, std::string::npos);
    const size_t props = text.find("Properties70:  {\n", model);
    ASSERT_NE(props, std::string::npos);
    text.insert(props + std::strlen("Properties70:  {\n"), "\t\t\t" + property + "\n");
    const std::string path = dir.file(name + ".fbx");
    std::ofstream(path, std::ios::binary) << text;
    const auto back = load_mesh(path);
    ASSERT_TRUE(back->skin);
    ASSERT_EQ(back->skin->joint_count(), s.joint_count()) << name;
    ASSERT_EQ(back->animations.size(), 1u);
    std::map<std::string, size_t> joint;
    for (size_t j = 0; j < back->skin->joint_count(); ++j) {
      EXPECT_EQ(back->skin->joint_names[j].find("$AssimpFbx$"), std::string::npos) << back->skin->joint_names[j];
      joint[back->skin->joint_names[j]] = j;
    }
    size_t moved = 0;
    for (float time : {0.0f, 0.5f, 1.2f, 2.0f, 3.1f}) {
      const auto want = deform::pose_at(s, m->animations[0], time), got = deform::pose_at(*back->skin, back->animations[0], time);
      // The clavicle's local frame as the property makes it; what hangs from it carried along.
      const glm::mat4 local = glm::inverse(want[s.parents[clavicle]]) * want[clavicle];
      const glm::vec3 scale(glm::length(glm::vec3(local[0])), glm::length(glm::vec3(local[1])), glm::length(glm::vec3(local[2])));
      const glm::mat4 sc = glm::scale(glm::mat4(1), scale), r = glm::mat4(glm::mat3(local)) * glm::inverse(sc);
      const glm::mat4 carry = want[s.parents[clavicle]] * frame(glm::vec3(local[3]), r, sc) * glm::inverse(want[clavicle]);
      for (size_t j = 0; j < s.joint_count(); ++j) {
        const glm::vec3 expected = below(j) ? glm::vec3(carry * want[j][3]) : glm::vec3(want[j][3]);
        const auto it = joint.find(s.joint_names[j]);
        ASSERT_NE(it, joint.end()) << s.joint_names[j];
        const glm::vec3 at(got[it->second][3]);
        EXPECT_LT(glm::length(at - expected), 1e-4f) << name << ": " << s.joint_names[j] << " at " << time << " s";
        moved += glm::length(expected - glm::vec3(want[j][3])) > 0.01f;
      }
    }
    EXPECT_GT(moved, 20u) << name;  // the property moves the arm: the test can tell
  }
}

TEST(MeshIO, AnFbxCubicCurvePlaysAsItsCurve) {
  // A Maya or Max animation not baked to a key a frame keeps its keys' tangents: the curve between
  // keys is a cubic, which Assimp would play as straight lines. BCN_Epileptic's FBX, binary and
  // ASCII, with its left clavicle's rotation curves thinned to every eighth key and made cubic
  // (slopes from the keys either side, a few weighted): between keys, the clavicle turns as the
  // curves say, evaluated here by the FBX Bezier form.
  TempDir dir;
  const auto m = load_mesh(kModels + "X/BCN_Epileptic.X");
  const std::string ascii = encode_mesh(*m, nullptr, dir.file("a.fbx"), {}, FbxForm::Ascii).bytes;
  const std::string binary = encode_mesh(*m, nullptr, dir.file("b.fbx")).bytes;
  // The clavicle's rotation curves, by the connections: model -> curve node "Lcl Rotation" -> curves.
  const size_t named = ascii.find("\"Model::B_Clavicle_Left\"");
  ASSERT_NE(named, std::string::npos);
  const long long model = std::stoll(ascii.substr(ascii.rfind("Model: ", named) + 7));
  std::map<int64_t, int> axis_of;  // curve id -> 0, 1, 2 for d|X, d|Y, d|Z
  {
    const std::string tail = ", " + std::to_string(model) + ", \"Lcl Rotation\"";
    const size_t at = ascii.find(tail);
    ASSERT_NE(at, std::string::npos);
    const size_t line = ascii.rfind("C: \"OP\", ", at);
    const std::string node = ascii.substr(line + 9, at - line - 9);
    for (int k = 0; k < 3; ++k) {
      const std::string link = ", " + node + ", \"d|" + std::string(1, "XYZ"[k]) + "\"";
      const size_t l = ascii.find(link);
      ASSERT_NE(l, std::string::npos);
      const size_t start = ascii.rfind("C: \"OP\", ", l) + 9;
      axis_of[std::stoll(ascii.substr(start, l - start))] = k;
    }
  }
  // Thinned and made cubic; the curves kept, to evaluate.
  std::map<int, FbxCurve> cubic;
  auto thin = [&](FbxCurve& c) {
    const auto it = axis_of.find(c.id);
    if (it == axis_of.end()) return false;
    FbxCurve t;
    t.id = c.id;
    for (size_t k = 0; k < c.times.size(); k += 8) t.times.push_back(c.times[k]), t.values.push_back(c.values[k]);
    const size_t n = t.times.size();
    for (size_t k = 0; k < n; ++k) {
      // Each key's slope from the keys either side of it (Catmull-Rom), in degrees a second.
      auto slope = [&](size_t at) {
        const size_t a = at > 0 ? at - 1 : at, b = at + 1 < n ? at + 1 : at;
        return (t.values[b] - t.values[a]) / (double(t.times[b] - t.times[a]) / 46186158000.0);
      };
      const double right = slope(k), left = k + 1 < n ? slope(k + 1) : 0;
      const bool weighted = k % 3 == 1;  // a right weight of 0.2, a next left one of 0.5
      t.flags.push_back(0x8 | 0x400 | (weighted ? 0x03000000 : 0));
      t.data.push_back(static_cast<float>(right)), t.data.push_back(static_cast<float>(left));
      t.data.push_back(std::bit_cast<float>(weighted ? (uint32_t(5000) << 16 | 2000u) : (uint32_t(3333) << 16 | 3333u)));
      t.data.push_back(0);
      t.refcount.push_back(1);
    }
    cubic[it->second] = t;
    c = t;
    return true;
  };
  // The FBX Bezier form, independently: handles a weight's share of the span along the slopes.
  auto evaluate = [](const FbxCurve& c, int64_t time) {
    size_t k = 0;
    while (k + 2 < c.times.size() && c.times[k + 1] <= time) ++k;
    const double dt = double(c.times[k + 1] - c.times[k]) / 46186158000.0, s = double(time - c.times[k]) / double(c.times[k + 1] - c.times[k]);
    const uint32_t bits = std::bit_cast<uint32_t>(c.data[4 * k + 2]);
    const bool weighted = c.flags[k] & 0x03000000;
    const double wr = weighted ? (bits & 0xffff) / 9999.0 : 1.0 / 3, wl = weighted ? (bits >> 16) / 9999.0 : 1.0 / 3;
    const double p0 = c.values[k], p3 = c.values[k + 1], p1 = p0 + wr * dt * c.data[4 * k], p2 = p3 - wl * dt * c.data[4 * k + 1];
    auto b = [](double a0, double a1, double a2, double a3, double u) {
      return (1 - u) * (1 - u) * (1 - u) * a0 + 3 * (1 - u) * (1 - u) * u * a1 + 3 * (1 - u) * u * u * a2 + u * u * u * a3;
    };
    double lo = 0, hi = 1;
    for (int i = 0; i < 60; ++i) (b(0, wr, 1 - wl, 1, (lo + hi) / 2) < s ? lo : hi) = (lo + hi) / 2;
    return b(p0, p1, p2, p3, (lo + hi) / 2);
  };
  for (const auto& [form, bytes] : {std::pair{"ascii", ascii}, std::pair{"binary", binary}}) {
    cubic.clear();
    const auto edited = edited_fbx_curves(bytes, thin);
    ASSERT_TRUE(edited) << form;
    ASSERT_EQ(cubic.size(), 3u) << form;
    const std::string path = dir.file(std::string(form) + "_cubic.fbx");
    std::ofstream(path, std::ios::binary) << *edited;
    const auto back = load_mesh(path);
    ASSERT_EQ(back->animations.size(), 1u);
    size_t j = 0;
    for (size_t k = 0; k < back->skin->joint_count(); ++k)
      if (back->skin->joint_names[k] == "B_Clavicle_Left") j = k;
    const int parent = back->skin->parents[j];
    ASSERT_GE(parent, 0);
    double worst = 0, straight = 0;
    const int64_t first = cubic[0].times.front(), last = cubic[0].times.back();
    for (int64_t time = first; time <= last; time += (last - first) / 97) {
      const auto pose = deform::pose_at(*back->skin, back->animations[0], static_cast<float>(time / 46186158000.0));
      const glm::quat got = glm::quat_cast(glm::mat3(glm::inverse(pose[parent]) * pose[j]));
      // FBX's XYZ order: about x first, then y, then z.
      glm::dvec3 angles, lines;
      for (int k = 0; k < 3; ++k) {
        angles[k] = glm::radians(evaluate(cubic[k], time));
        const FbxCurve& c = cubic[k];
        size_t i = 0;
        while (i + 2 < c.times.size() && c.times[i + 1] <= time) ++i;
        const double f = double(time - c.times[i]) / double(c.times[i + 1] - c.times[i]);
        lines[k] = glm::radians(c.values[i] + f * (c.values[i + 1] - c.values[i]));
      }
      auto turn = [](glm::dvec3 a) {
        return glm::quat(glm::angleAxis(a.z, glm::dvec3(0, 0, 1)) * glm::angleAxis(a.y, glm::dvec3(0, 1, 0)) * glm::angleAxis(a.x, glm::dvec3(1, 0, 0)));
      };
      auto apart = [](glm::quat a, glm::quat b) {  // the angle between, from the chord (acos loses small ones)
        const float chord = std::min(glm::length(glm::vec4(a.x - b.x, a.y - b.y, a.z - b.z, a.w - b.w)),
                                     glm::length(glm::vec4(a.x + b.x, a.y + b.y, a.z + b.z, a.w + b.w)));
        return glm::degrees(4.0 * std::asin(std::min(1.0, chord / 2.0)));
      };
      worst = std::max(worst, apart(got, turn(angles)));
      straight = std::max(straight, apart(turn(lines), turn(angles)));
    }
    EXPECT_LT(worst, 0.02) << form << ": degrees from the curve";
    EXPECT_GT(straight, 1.0) << form << ": the curve is far from lines through its keys: the test can tell";
  }
}

TEST(MeshIO, AnFbxCurvesHeldAndLinearKeysPlayAsKeyed) {
  // A stepped key (Maya's "stepped" tangent: held to the next key, or at the next key's value
  // when it says so) stays held; a curve that is linear already is left as it is.
  const int64_t second = 46186158000;
  FbxCurve held{1, {0, second, 2 * second}, {10, 20, 30}, {0x2, 0x2 | 0x100}, {0, 0, 0, 0, 0, 0, 0, 0}, {1, 2}};
  ASSERT_TRUE(linear_fbx_curve(held));
  auto at = [&](int64_t t) {  // played linearly, as Assimp plays the keys
    size_t k = 0;
    while (k + 2 < held.times.size() && held.times[k + 1] <= t) ++k;
    const double f = double(t - held.times[k]) / double(held.times[k + 1] - held.times[k]);
    return held.values[k] + f * (held.values[k + 1] - held.values[k]);
  };
  EXPECT_NEAR(at(second / 2), 10, 1e-4);
  EXPECT_NEAR(at(second - 2), 10, 1e-4);
  EXPECT_NEAR(at(second + second / 3), 30, 1e-4) << "held at the next key's value";
  EXPECT_NEAR(at(2 * second), 30, 1e-4);
  ASSERT_EQ(held.refcount, std::vector<int32_t>{static_cast<int32_t>(held.times.size())});
  FbxCurve linear{2, {0, second}, {0, 90}, {0x4}, {0, 0, 0, 0}, {2}};
  const FbxCurve before = linear;
  EXPECT_FALSE(linear_fbx_curve(linear));
  EXPECT_EQ(linear.times, before.times);
  EXPECT_EQ(linear.values, before.values);
}

// An FBX is a function of what goes into it, as a .glb is: Assimp stamps its header with the
// moment of writing, so that two runs of one graph wrote two different files (and the ASCII form,
// text a TD diffs, differed on every rerun). SaveMesh puts the stamp at the time the header's
// CreationTime already says.
TEST(MeshIO, AnFbxIsTheSameFileWhenEverItIsWritten) {
  auto cube = load_mesh(kModels + "glTF2/glTF-Sample-Models/AnimatedMorphCube-glTF/AnimatedMorphCube.gltf");
  const std::string binary = encode_mesh(*cube, nullptr, "cube.fbx").bytes;
  auto field = [&](const std::string& name) {
    const size_t at = binary.find(std::string(1, char(name.size())) + name + "I");
    int32_t v = -1;
    if (at != std::string::npos) std::memcpy(&v, binary.data() + at + 2 + name.size(), 4);
    return v;
  };
  EXPECT_EQ(field("Year"), 1970);
  EXPECT_EQ(field("Month"), 1);
  EXPECT_EQ(field("Day"), 1);
  EXPECT_EQ(field("Hour"), 10);
  EXPECT_EQ(field("Minute"), 0);
  EXPECT_EQ(field("Second"), 0);
  EXPECT_NE(binary.find("1970-01-01 10:00:00:000"), std::string::npos);  // its CreationTime, as Assimp wrote it
  const std::string ascii = encode_mesh(*cube, nullptr, "cube.fbx", {}, FbxForm::Ascii).bytes;
  EXPECT_NE(ascii.find("\tCreationTimeStamp:  {\n\t\tVersion: 1000\n\t\tYear: 1970\n\t\tMonth: 1\n\t\tDay: 1\n\t\tHour: 10\n"
                       "\t\tMinute: 0\n\t\tSecond: 0\n\t\tMillisecond: 0\n\t}"),
            std::string::npos)
      << ascii.substr(0, 400);
}

TEST(MeshIO, ABinaryFbxIsOneBlenderReads) {
  // Debian 12's Assimp writes binary FBX without the records that end a node's children (which
  // Blender refuses: "failed to read nested block sentinel") and names a blend shape's geometry as
  // of class "Blendshape" (where Blender asserts "Geometry"); what SaveMesh writes has both right.
  auto cube = load_mesh(kModels + "glTF2/glTF-Sample-Models/AnimatedMorphCube-glTF/AnimatedMorphCube.gltf");
  const std::string fbx = encode_mesh(*cube, nullptr, "cube.fbx").bytes;
  const auto nodes = fbx_nodes(fbx);
  size_t objects = 0, ended = 0;
  for (const auto& [name, closed] : nodes) objects += name == "Objects", ended += closed;
  EXPECT_EQ(objects, 1u);
  EXPECT_GT(ended, 40u);
  EXPECT_NE(fbx.find(std::string("target_0\0\1Geometry", 18)), std::string::npos);
  EXPECT_NE(fbx.find(std::string("cube\0\1Deformer", 14)), std::string::npos);
  EXPECT_EQ(fbx.find(std::string("\0\1Blendshape", 12)), std::string::npos);
  // The ASCII form names them so too.
  const std::string ascii = encode_mesh(*cube, nullptr, "cube.fbx", {}, FbxForm::Ascii).bytes;
  EXPECT_NE(ascii.find("\"Geometry::target_0\", \"Shape\""), std::string::npos);
  EXPECT_NE(ascii.find("\"Deformer::cube\", \"BlendShape\""), std::string::npos);
  EXPECT_EQ(ascii.find("Blendshape"), std::string::npos);
  // Its animation of the blend shapes' weights (a face talking) is written as each channel's
  // DeformPercent curve (Blender plays it: blender_test.cpp), and read back key for key; from the
  // ASCII form too.
  TempDir cubes;
  save(*cube, cubes.file("cube.fbx"));
  std::ofstream(cubes.file("cube.ascii.fbx"), std::ios::binary) << ascii;
  EXPECT_NE(ascii.find("\tAnimationCurve: "), std::string::npos);
  for (const char* file : {"cube.fbx", "cube.ascii.fbx"}) {
    SCOPED_TRACE(file);
    std::vector<std::string> not_kept;
    const auto back = load_mesh(cubes.file(file), {}, nullptr, &not_kept);
    EXPECT_EQ(not_kept, std::vector<std::string>{});
    ASSERT_EQ(back->animations.size(), 1u);
    EXPECT_EQ(back->animations[0].name, cube->animations[0].name);
    const MorphWeights &want = cube->animations[0].weights, &got = back->animations[0].weights;
    ASSERT_EQ(got.times.size(), want.times.size());
    ASSERT_EQ(got.values.size(), want.values.size());
    for (size_t k = 0; k < want.times.size(); ++k) ASSERT_NEAR(got.times[k], want.times[k], 1e-4f) << k;
    for (size_t k = 0; k < want.values.size(); ++k) ASSERT_NEAR(got.values[k], want.values[k], 1e-5f) << k;
  }
  // A skinned character's too, and it reads back.
  auto bcn = load_mesh(kModels + "X/BCN_Epileptic.X");
  TempDir dir;
  save(*bcn, dir.file("bcn.fbx"));
  fbx_nodes(test::read(dir.file("bcn.fbx")));
  EXPECT_EQ(load_mesh(dir.file("bcn.fbx"))->skin->joint_count(), bcn->skin->joint_count());
}

TEST(MeshIO, AnAnimationOfBlendShapeWeightsGoesThroughTheGlb) {
  // A face that talks is keyed in its blend shapes' weights: Khronos's morphing cube's 4.2 s of
  // them are read, written to the .glb (validator clean) and read back key for key, and the cube
  // at a moment of them is its blend shapes at those weights.
  TempDir dir;
  auto cube = load_mesh(kModels + "glTF2/glTF-Sample-Models/AnimatedMorphCube-glTF/AnimatedMorphCube.gltf");
  ASSERT_EQ(cube->animations.size(), 1u);
  const Animation& a = cube->animations[0];
  EXPECT_EQ(a.name, "Square");
  EXPECT_TRUE(a.tracks.empty()) << "it has no skin";
  ASSERT_EQ(a.weights.times.size(), 127u);
  ASSERT_EQ(a.weights.values.size(), 2 * 127u);
  EXPECT_NEAR(a.weights.times.back(), 4.2f, 1e-4f);
  save(*cube, dir.file("cube.glb"));
  EXPECT_EQ(validator_errors(dir.file("cube.glb")), 0);
  EXPECT_EQ(load_mesh(dir.file("cube.glb"))->animations, cube->animations);
  const size_t k = 40;
  const float w0 = a.weights.values[2 * k], w1 = a.weights.values[2 * k + 1];
  EXPECT_GT(w0 + w1, 0.1f);
  const auto at = deform::shaped(*cube, &a, a.weights.times[k]);
  for (size_t v = 0; v < cube->vertex_count(); ++v)
    ASSERT_LT(glm::length(at[v] - (cube->positions[v] + w0 * cube->morphs[0].positions[v] + w1 * cube->morphs[1].positions[v])), 1e-5f);
  // Keyed on a cubic spline (its tangents zero: easing in and out of every key), the weights
  // follow the curve between keys, not lines through them.
  Glb g = read_glb(dir.file("cube.glb"));
  auto& sampler = g.json["animations"][0]["samplers"][0];
  std::vector<float> triples;
  for (size_t i = 0; i < a.weights.times.size(); ++i)
    for (int part = 0; part < 3; ++part)
      for (int q = 0; q < 2; ++q) triples.push_back(part == 1 ? a.weights.values[2 * i + q] : 0.0f);
  g.json["bufferViews"].push_back({{"buffer", 0}, {"byteOffset", g.bin.size()}, {"byteLength", 4 * triples.size()}});
  g.bin.append(reinterpret_cast<const char*>(triples.data()), 4 * triples.size());
  g.json["accessors"].push_back({{"bufferView", g.json["bufferViews"].size() - 1}, {"componentType", 5126}, {"count", triples.size()},
                                 {"type", "SCALAR"}});
  sampler["output"] = g.json["accessors"].size() - 1;
  sampler["interpolation"] = "CUBICSPLINE";
  write_glb(g, dir.file("eased.glb"));
  const auto eased = load_mesh(dir.file("eased.glb"));
  ASSERT_EQ(eased->animations.size(), 1u);
  const MorphWeights& e = eased->animations[0].weights;
  float worst = 0, straight = 0;
  for (size_t i = 0; i + 1 < a.weights.times.size(); ++i)
    for (const float s : {0.25f, 0.5f, 0.8f}) {
      const float time = a.weights.times[i] + s * (a.weights.times[i + 1] - a.weights.times[i]), ease = s * s * (3 - 2 * s);
      const KeySpan at = key_span(e.times, time, e.step);
      for (int q = 0; q < 2; ++q) {
        const float v0 = a.weights.values[2 * i + q], v1 = a.weights.values[2 * i + 2 + q];
        const float got = (1 - at.f) * e.values[2 * at.a + q] + at.f * e.values[2 * at.b + q];
        worst = std::max(worst, std::abs(got - (v0 + ease * (v1 - v0))));
        straight = std::max(straight, std::abs(v0 + s * (v1 - v0) - (v0 + ease * (v1 - v0))));
      }
    }
  EXPECT_LT(worst, 1e-4f);
  EXPECT_GT(straight, 20 * 1e-4f);  // the curve is not the lines: the test can tell
}

TEST(MeshIO, SparseAccessorsAreRead) {
  // Blender (3.6 on) and glTF-Transform write a blend shape as a sparse accessor: only the
  // vertices it moves. The morphing cube written so (validator clean) reads back as it was; a
  // sparse accessor over a base keeps the base's other elements; one whose index is past its
  // elements is refused, naming the file.
  TempDir dir;
  auto cube = load_mesh(kModels + "glTF2/glTF-Sample-Models/AnimatedMorphCube-glTF/AnimatedMorphCube.gltf");
  save(*cube, dir.file("dense.glb"));
  Glb g = read_glb(dir.file("dense.glb"));
  auto& accessors = g.json["accessors"];
  // Where buffer view `v` starts in the buffer.
  auto view_at = [&](size_t v) { return g.json["bufferViews"][v].value("byteOffset", size_t(0)); };
  // Appends `bytes` as a buffer view of its own; returns it.
  auto view_of = [&](const std::string& bytes) {
    g.bin.append((4 - g.bin.size() % 4) % 4, '\0');
    g.json["bufferViews"].push_back({{"buffer", 0}, {"byteOffset", g.bin.size()}, {"byteLength", bytes.size()}});
    g.bin += bytes;
    return g.json["bufferViews"].size() - 1;
  };
  // Makes VEC3 float accessor `a` sparse: the elements `keep` says, over its base or over zeros.
  auto sparsify = [&](size_t a, bool over_base, auto&& keep) {
    auto& acc = accessors[a];
    const size_t from = view_at(acc["bufferView"]) + acc.value("byteOffset", size_t(0));
    std::string indices, values;
    for (uint32_t i = 0; i < acc["count"].get<uint32_t>(); ++i) {
      glm::vec3 x;
      std::memcpy(&x, g.bin.data() + from + 12 * i, 12);
      if (!keep(i, x)) continue;
      indices.append(reinterpret_cast<const char*>(&i), 4);
      values.append(reinterpret_cast<const char*>(&x), 12);
    }
    const size_t n = indices.size() / 4;
    if (!over_base) acc.erase("bufferView"), acc.erase("byteOffset");
    if (n == 0) return n;  // all zeros: no buffer view says so
    acc["sparse"] = {{"count", n},
                     {"indices", {{"bufferView", view_of(indices)}, {"componentType", 5125}}},
                     {"values", {{"bufferView", view_of(values)}}}};
    return n;
  };
  size_t targets = 0, stored = 0;
  for (const auto& t : g.json["meshes"][0]["primitives"][0]["targets"])
    for (const char* what : {"POSITION", "NORMAL"})
      if (t.contains(what)) stored += sparsify(t[what].get<size_t>(), false, [](uint32_t, glm::vec3 x) { return x != glm::vec3(0); }), ++targets;
  ASSERT_EQ(targets, 4u);
  EXPECT_LT(stored, 4 * cube->vertex_count() / 2) << "the shapes move the top of the cube alone";
  write_glb(g, dir.file("sparse.glb"));
  EXPECT_EQ(validator_errors(dir.file("sparse.glb")), 0);
  auto back = load_mesh(dir.file("sparse.glb"));
  EXPECT_EQ(back->morphs, cube->morphs);
  EXPECT_EQ(back->positions, cube->positions);

  // Over a base: the cube's own positions, its first vertex put elsewhere.
  const size_t position = g.json["meshes"][0]["primitives"][0]["attributes"]["POSITION"];
  const size_t base_view = accessors[position]["bufferView"];
  const glm::vec3 moved(0.5f, 0.25f, -0.5f);
  std::memcpy(g.bin.data() + view_at(base_view), &moved, 12);  // for the sparse element to take
  const Glb dense = read_glb(dir.file("dense.glb"));
  sparsify(position, true, [](uint32_t i, glm::vec3) { return i == 0; });
  // The base is the file's own positions again; the sparse element holds the moved one.
  g.bin.replace(view_at(base_view), 12, dense.bin.substr(dense.json["bufferViews"][base_view].value("byteOffset", size_t(0)), 12));
  write_glb(g, dir.file("over.glb"));
  EXPECT_EQ(validator_errors(dir.file("over.glb")), 0);
  auto over = load_mesh(dir.file("over.glb"));
  EXPECT_EQ(over->positions[0], moved);
  for (size_t v = 1; v < cube->vertex_count(); ++v) ASSERT_EQ(over->positions[v], cube->positions[v]) << v;

  // An index past the accessor's elements.
  auto& sparse = accessors[position]["sparse"];
  const size_t index_view = sparse["indices"]["bufferView"];
  const uint32_t past = static_cast<uint32_t>(cube->vertex_count());
  std::memcpy(g.bin.data() + view_at(index_view), &past, 4);
  write_glb(g, dir.file("past.glb"));
  const std::string past_error = test::error_of([&] { load_mesh(dir.file("past.glb")); });
  EXPECT_NE(past_error.find(dir.file("past.glb") + ": "), std::string::npos) << past_error;
  EXPECT_NE(past_error.find("sparse with an index past its"), std::string::npos) << past_error;
  // A sparse accessor with no base and two billion elements: refused, not allocated.
  Glb huge = read_glb(dir.file("sparse.glb"));
  huge.json["accessors"][huge.json["meshes"][0]["primitives"][0]["targets"][0]["POSITION"].get<size_t>()]["count"] = 2147483647;
  write_glb(huge, dir.file("huge.glb"));
  const std::string huge_error = test::error_of([&] { load_mesh(dir.file("huge.glb")); });
  EXPECT_NE(huge_error.find("is a sparse accessor of 2147483647 elements, more than scaffold reads"), std::string::npos) << huge_error;
}

TEST(MeshIO, DracoCompressedGeometryIsDecoded) {
  // A glTF compressed with Draco (Blender's exporter's Compression) reads as the same model
  // uncompressed: Khronos's engine both ways, its 29 objects, their triangles and their extent
  // alike (Draco quantises positions, here to 14 bits). A damaged compressed view is an error
  // naming the file, never read past.
  std::vector<std::string> not_kept;
  const auto packed = load_mesh(kModels + "glTF2/draco/2CylinderEngine.gltf", {}, nullptr, &not_kept);
  EXPECT_EQ(not_kept, std::vector<std::string>{"1 camera"}) << "the extension is read, not passed over";
  const auto plain = load_mesh(kModels + "glTF2/2CylinderEngine-glTF-Binary/2CylinderEngine.glb");
  EXPECT_EQ(packed->component_names, plain->component_names);
  // As many triangles as the file's accessors declare: Draco's encoder dropped degenerate ones
  // (110,336 where the uncompressed model has 121,496; each object's area agrees, below).
  const std::string folder = kModels + "glTF2/draco/";
  const auto j = nlohmann::json::parse(test::read(folder + "2CylinderEngine.gltf"));
  size_t declared = 0;
  for (const auto& node : j["nodes"])
    if (node.contains("mesh"))
      for (const auto& p : j["meshes"][node["mesh"].get<size_t>()]["primitives"]) declared += j["accessors"][p["indices"].get<size_t>()]["count"].get<size_t>() / 3;
  EXPECT_EQ(packed->triangles.size(), declared);
  EXPECT_EQ(declared, 110336u);
  EXPECT_EQ(packed->materials.size(), plain->materials.size());
  auto extent = [](const Mesh& m) {
    glm::vec3 lo(1e30f), hi(-1e30f);
    for (const auto& p : m.positions) lo = glm::min(lo, p), hi = glm::max(hi, p);
    return std::pair{lo, hi};
  };
  auto area_of = [](const Mesh& m, uint32_t component) {
    double a = 0;
    for (const auto& t : m.triangles)
      if (m.components[t.x] == component) a += glm::length(glm::cross(m.positions[t.y] - m.positions[t.x], m.positions[t.z] - m.positions[t.x])) / 2;
    return a;
  };
  const auto [lo, hi] = extent(*plain);
  const auto [plo, phi] = extent(*packed);
  const float size = glm::length(hi - lo);
  EXPECT_LT(glm::length(plo - lo), 1e-3f * size);
  EXPECT_LT(glm::length(phi - hi), 1e-3f * size);
  for (uint32_t c = 0; c < plain->component_names.size(); ++c) {
    const double a = area_of(*plain, c), b = area_of(*packed, c);
    EXPECT_NEAR(b, a, 0.01 * a + 1e-9) << plain->component_names[c];
  }
  for (const auto& n : packed->normals) ASSERT_NEAR(glm::length(n), 1.0f, 1e-2f);
  // The same file as a .glb, its buffer in the binary chunk: read the same.
  {
    TempDir glb;
    Glb g{nlohmann::json::parse(test::read(kModels + "glTF2/draco/2CylinderEngine.gltf")), test::read(kModels + "glTF2/draco/2CylinderEngine.bin")};
    g.json["buffers"][0].erase("uri");
    write_glb(g, glb.file("engine.glb"));
    const auto from_glb = load_mesh(glb.file("engine.glb"));
    EXPECT_EQ(from_glb->positions, packed->positions);
    EXPECT_EQ(from_glb->triangles, packed->triangles);
  }

  // The compressed view's header overwritten.
  TempDir dir;
  const size_t view = j["meshes"][0]["primitives"][0]["extensions"]["KHR_draco_mesh_compression"]["bufferView"];
  std::string bin = test::read(folder + "2CylinderEngine.bin");
  const size_t at = j["bufferViews"][view].value("byteOffset", size_t(0));
  ASSERT_EQ(bin.substr(at, 5), "DRACO");
  bin.replace(at, 8, std::string(8, '\0'));
  const std::string damaged = dir.write("2CylinderEngine.gltf", test::read(folder + "2CylinderEngine.gltf"));
  dir.write("2CylinderEngine.bin", bin);
  const std::string damaged_error = test::error_of([&] { load_mesh(damaged); });
  EXPECT_NE(damaged_error.find(damaged + ": mesh '"), std::string::npos) << damaged_error;
  EXPECT_NE(damaged_error.find("its Draco-compressed geometry does not decode"), std::string::npos) << damaged_error;
  // And one naming a view the file does not have.
  auto k = j;
  k["meshes"][0]["primitives"][0]["extensions"]["KHR_draco_mesh_compression"]["bufferView"] = 9999;
  dir.write("2CylinderEngine.bin", test::read(folder + "2CylinderEngine.bin"));
  const std::string astray = dir.write("astray.gltf", k.dump());
  std::filesystem::copy_file(folder + "2CylinderEngine.bin", dir.file("astray.bin"));
  const std::string astray_error = test::error_of([&] { load_mesh(astray); });
  EXPECT_NE(astray_error.find(astray + ": mesh '"), std::string::npos) << astray_error;
  EXPECT_NE(astray_error.find("names a buffer view out of range"), std::string::npos) << astray_error;
}

TEST(MeshIO, MeshoptCompressedGlbIsDecoded) {
  // What a game team's pipeline makes of a character: gltfpack's compression (EXT_meshopt_compression,
  // with KHR_mesh_quantization), its filters too (-cc). Read back, it is the character scaffold
  // wrote, as far as the quantisation keeps it: human.zae's objects, extent and areas, and
  // BCN_Epileptic's skin and animation, every joint where it was at each moment. A damaged or
  // overstated compressed view is an error naming the file and the view.
  TempDir dir;
  auto pack = [&](const std::string& in, const std::string& out, const std::string& options) {
    const auto r = test::run_command("gltfpack " + options + " -i " + test::quote(in) + " -o " + test::quote(out));
    ASSERT_EQ(r.exit_code, 0) << "gltfpack (Debian's package gltfpack, which .ci/setup installs): " << r.out << r.err;
  };
  auto extent = [](const std::vector<glm::vec3>& ps) {
    glm::vec3 lo(1e30f), hi(-1e30f);
    for (const auto& p : ps) lo = glm::min(lo, p), hi = glm::max(hi, p);
    return std::pair{lo, hi};
  };
  auto area_of = [](const Mesh& m, const std::vector<glm::vec3>& at, uint32_t component) {
    double a = 0;
    for (const auto& t : m.triangles)
      if (m.components[t.x] == component) a += glm::length(glm::cross(at[t.y] - at[t.x], at[t.z] - at[t.x])) / 2;
    return a;
  };
  // Each object's area and the whole extent agree, within the 14-bit positions gltfpack writes
  // (the vertices themselves it welds and reorders).
  auto expect_same_shape = [&](const Mesh& a, const std::vector<glm::vec3>& pa, const Mesh& b, const std::vector<glm::vec3>& pb, const std::string& what) {
    const auto [lo, hi] = extent(pa);
    const auto [blo, bhi] = extent(pb);
    const float size = glm::length(hi - lo);
    EXPECT_LT(glm::length(blo - lo), 1e-3f * size) << what;
    EXPECT_LT(glm::length(bhi - hi), 1e-3f * size) << what;
    ASSERT_EQ(b.component_names, a.component_names) << what;
    for (uint32_t c = 0; c < a.component_names.size(); ++c) {
      const double x = area_of(a, pa, c), y = area_of(b, pb, c);
      EXPECT_NEAR(y, x, 0.01 * x) << what << ": " << a.component_names[c];
    }
  };

  const auto human = load_mesh(kModels + "Collada/human.zae");
  save(*human, dir.file("human.glb"));
  for (const std::string options : {"-c -kn", "-cc -kn"}) {
    const std::string packed = dir.file("human" + std::string(options == "-c -kn" ? "_c" : "_cc") + ".glb");
    pack(dir.file("human.glb"), packed, options);
    const auto j = glb_json(packed);
    ASSERT_EQ(j["extensionsRequired"], nlohmann::json::array({"KHR_mesh_quantization", "EXT_meshopt_compression"})) << options;
    std::vector<std::string> not_kept;
    const auto back = load_mesh(packed, {}, nullptr, &not_kept);
    EXPECT_EQ(not_kept, std::vector<std::string>{}) << options << ": the extensions are read, not passed over";
    expect_same_shape(*human, human->positions, *back, back->positions, "human.zae, gltfpack " + options);
    EXPECT_EQ(back->materials.size(), human->materials.size());
    for (const auto& n : back->normals) ASSERT_NEAR(glm::length(n), 1.0f, 2e-2f) << options;
  }

  // As a .gltf beside its .bin, the fallback buffer (which has no data) with no file: the same.
  pack(dir.file("human.glb"), dir.file("human_cc.gltf"), "-cc -kn");
  const auto from_gltf = load_mesh(dir.file("human_cc.gltf")), from_glb = load_mesh(dir.file("human_cc.glb"));
  EXPECT_EQ(from_gltf->positions, from_glb->positions);
  EXPECT_EQ(from_gltf->triangles, from_glb->triangles);

  // Skinned and animated, with every filter: octahedral normals, quaternion rotations, exponential
  // translations and scales.
  const auto bcn = load_mesh(kModels + "X/BCN_Epileptic.X");
  save(*bcn, dir.file("bcn.glb"));
  pack(dir.file("bcn.glb"), dir.file("bcn_cc.glb"), "-cc -kn");
  std::set<std::string> filters;
  const auto bcn_json = glb_json(dir.file("bcn_cc.glb"));
  for (const auto& view : bcn_json["bufferViews"])
    if (view.contains("extensions")) filters.insert(view["extensions"]["EXT_meshopt_compression"].value("filter", "NONE"));
  EXPECT_EQ(filters, (std::set<std::string>{"NONE", "OCTAHEDRAL", "QUATERNION", "EXPONENTIAL"}));
  const auto packed = load_mesh(dir.file("bcn_cc.glb"));
  ASSERT_TRUE(packed->skin);
  ASSERT_EQ(packed->animations.size(), bcn->animations.size());
  std::map<std::string, size_t> joint;
  for (size_t k = 0; k < packed->skin->joint_count(); ++k) joint[packed->skin->joint_names[k]] = k;
  const auto [lo, hi] = extent(bcn->positions);
  const float size = glm::length(hi - lo);
  for (float t : {0.0f, 0.9f, 2.3f}) {
    const auto a = deform::pose_at(*bcn->skin, bcn->animations[0], t), b = deform::pose_at(*packed->skin, packed->animations[0], t);
    for (size_t k = 0; k < bcn->skin->joint_count(); ++k) {
      const auto it = joint.find(bcn->skin->joint_names[k]);
      if (it == joint.end()) continue;  // gltfpack drops joints no vertex follows
      ASSERT_LT(glm::length(glm::vec3(b[it->second][3]) - glm::vec3(a[k][3])), 2e-3f * size) << bcn->skin->joint_names[k] << " at " << t << " s";
    }
    expect_same_shape(*bcn, deform::skinned(*bcn, a), *packed, deform::skinned(*packed, b), "BCN_Epileptic at " + std::to_string(t) + " s");
  }

  // Damaged: the compressed bytes of the positions overwritten, and a view claiming far more
  // elements than its bytes could hold (refused before anything is allocated).
  Glb g = read_glb(dir.file("human_c.glb"));
  const auto& views = g.json["bufferViews"];
  const size_t position = g.json["meshes"][0]["primitives"][0]["attributes"]["POSITION"];
  const size_t view = g.json["accessors"][position]["bufferView"];
  const auto& ext = views[view]["extensions"]["EXT_meshopt_compression"];
  Glb damaged = g;
  const size_t at = ext.value("byteOffset", size_t(0)), length = ext["byteLength"];
  for (size_t k = 0; k < length; ++k) damaged.bin[at + k] = static_cast<char>(0xff);
  write_glb(damaged, dir.file("damaged.glb"));
  const std::string damaged_error = test::error_of([&] { load_mesh(dir.file("damaged.glb")); });
  EXPECT_NE(damaged_error.find(dir.file("damaged.glb") + ": buffer view " + std::to_string(view) + ": its compressed data (EXT_meshopt_compression) does not decode"),
            std::string::npos) << damaged_error;
  Glb huge = g;
  const size_t claimed = 400000000;  // elements, in a view that says it holds them all
  huge.json["bufferViews"][view]["byteLength"] = claimed * ext["byteStride"].get<size_t>();
  huge.json["bufferViews"][view]["extensions"]["EXT_meshopt_compression"]["count"] = claimed;
  write_glb(huge, dir.file("huge.glb"));
  const std::string huge_error = test::error_of([&] { load_mesh(dir.file("huge.glb")); });
  EXPECT_NE(huge_error.find(dir.file("huge.glb") + ": buffer view " + std::to_string(view) + ": "), std::string::npos) << huge_error;
  EXPECT_NE(huge_error.find("more than its compressed bytes can hold"), std::string::npos) << huge_error;
}

TEST(MeshIO, AssimpAbortingOrLoopingOnADamagedFileIsAnErrorNotTheEndOfTheRun) {
  // Found by fuzzing LoadMesh: Assimp's glTF 1.0 reader aborts the process on a primitive without
  // POSITION (an assertion), and its Collada reader loops on an index list with a '.' in it. Read
  // in a child process, each is an error naming the file, and this process goes on.
  TempDir dir;
  const std::string boxes = kModels + "glTF/TwoBoxes/";
  for (const auto& f : fs::directory_iterator(boxes)) fs::copy_file(f.path(), dir.file(f.path().filename().string()));
  std::string gltf = test::read(boxes + "TwoBoxes.gltf");
  gltf.replace(gltf.find("\"POSITION\""), 10, "\"POSIT5ON\"");
  const std::string no_position = dir.write("TwoBoxes.gltf", gltf);
  const std::string aborted = test::error_of([&] { load_mesh(no_position); });
  EXPECT_EQ(aborted.rfind(no_position + ": Assimp crashed reading it (Aborted): ai_assert failure in ", 0), 0u) << aborted;
  std::string duck = test::read(kModels + "Collada/duck.dae");
  ASSERT_EQ(duck.substr(226316, 8), "1434 529");
  duck[226319] = '.';
  const std::string looping = dir.write("duck.dae", duck);
  ::setenv("SCAFFOLD_READ_TIMEOUT", "2", 1);
  const std::string stopped = test::error_of([&] { load_mesh(looping); });
  ::unsetenv("SCAFFOLD_READ_TIMEOUT");
  EXPECT_EQ(stopped, looping + ": Assimp did not finish reading it in 2 s, and was stopped (a damaged file can make its readers loop; "
                               "SCAFFOLD_READ_TIMEOUT sets the limit)");
  // And the undamaged duck reads through the child as a whole: its triangles and its material.
  const auto whole = load_mesh(kModels + "Collada/duck.dae");
  EXPECT_GT(whole->triangles.size(), 4000u);
  ASSERT_EQ(whole->materials.size(), 1u);
  EXPECT_FALSE(whole->materials[0].name.empty());
}

TEST(MeshIO, GltfTriangleStripsAndFansAreRead) {
  // Khronos's asset generator draws one square in every primitive mode: as a triangle strip and a
  // fan, with indices and without, it is the square its triangles make, the same area facing the
  // same way (glTF's winding of a strip's every other triangle); points and lines are passed over.
  const std::string folder = kModels + "glTF2/glTF-Asset-Generator/Mesh_PrimitiveMode/Mesh_PrimitiveMode_";
  auto facing = [](const Mesh& m) {
    glm::dvec3 sum(0);
    for (const auto& t : m.triangles) sum += glm::dvec3(glm::cross(m.positions[t.y] - m.positions[t.x], m.positions[t.z] - m.positions[t.x])) / 2.0;
    return sum;  // the area, along the way the square faces
  };
  const auto triangles = load_mesh(folder + "06.gltf");
  ASSERT_EQ(triangles->triangles.size(), 2u);
  const glm::dvec3 want = facing(*triangles);
  for (const char* k : {"04", "05", "11", "12", "13"}) {
    const auto m = load_mesh(folder + k + ".gltf");
    EXPECT_EQ(m->triangles.size(), 2u) << k;
    EXPECT_LT(glm::length(facing(*m) - want), 1e-6 * glm::length(want)) << k;
  }
  EXPECT_THROW(load_mesh(folder + "00.gltf"), std::runtime_error);  // points only: no surface at all
}

TEST(MeshIO, Gltf1IsReadThroughAssimpOrRefusedSayingWhatToDo) {
  // glTF 1.0, which tinygltf does not read (it finds nothing in such a .gltf): the box of
  // Khronos's sample, as its glTF 2.0 version has it, and the milk truck, whose asset says its
  // version as a number. A binary 1.0 file, which Debian's Assimp does not read either, is refused
  // saying what to do.
  const auto one = load_mesh(kModels + "glTF/BoxTextured-glTF/BoxTextured.gltf");
  const auto two = load_mesh(kModels + "glTF2/BoxTextured-glTF/BoxTextured.gltf");
  EXPECT_EQ(one->triangles.size(), two->triangles.size());
  glm::vec3 lo1(1e30f), hi1(-1e30f), lo2(1e30f), hi2(-1e30f);
  for (const auto& p : one->positions) lo1 = glm::min(lo1, p), hi1 = glm::max(hi1, p);
  for (const auto& p : two->positions) lo2 = glm::min(lo2, p), hi2 = glm::max(hi2, p);
  EXPECT_LT(glm::length(lo1 - lo2) + glm::length(hi1 - hi2), 1e-5f);
  EXPECT_GT(load_mesh(kModels + "glTF/CesiumMilkTruck/CesiumMilkTruck.gltf")->triangles.size(), 1000u);
  const std::string binary = kModels + "glTF/BoxTextured-glTF-Binary/BoxTextured.glb";
  const std::string error = test::error_of([&] { load_mesh(binary); });
  EXPECT_EQ(error.rfind(binary + ": a binary glTF 1.0", 0), 0u) << error;
  EXPECT_NE(error.find("convert it to glTF 2.0"), std::string::npos) << error;
  // Khronos's nodes that are each other's parents: a cycle, said so (not "no vertices").
  const std::string cycle = kModels + "glTF2/RecursiveNodes/RecursiveNodes.gltf";
  EXPECT_EQ(test::error_of([&] { load_mesh(cycle); }), cycle + ": node hierarchy has a cycle");
}

TEST(MeshIO, AGltfNodesChildThatIsNoNodeIsAnError) {
  // Found by fuzzing (tests/fuzz/fuzz_gltf.cpp): tinygltf does not check a node's children, and
  // one past the end of the nodes was read as a node.
  TempDir dir;
  const auto box = load_mesh(kModels + "glTF2/BoxTextured-glTF-Binary/BoxTextured.glb");
  Glb g = read_glb(kModels + "glTF2/BoxTextured-glTF-Binary/BoxTextured.glb");
  ASSERT_EQ(g.json["nodes"].size(), 2u);
  g.json["nodes"][0]["children"] = {1, 7};
  const std::string stray = dir.file("stray.glb");
  write_glb(g, stray);
  EXPECT_EQ(test::error_of([&] { load_mesh(stray); }), stray + ": node 0 has child 7, which is not a node (the file has 2)");
  g.json["nodes"][0]["children"] = {1};
  write_glb(g, stray);
  EXPECT_EQ(load_mesh(stray)->triangles.size(), box->triangles.size());
}

TEST(MeshIO, AGltfImageWhoseViewReachesPastItsBufferIsAnError) {
  // Found by fuzzing: tinygltf hands an image's bytes over from its view's offset for the view's
  // length without checking that the buffer holds them, and they were read beyond it.
  TempDir dir;
  Glb g = read_glb(kModels + "glTF2/BoxTextured-glTF-Binary/BoxTextured.glb");
  const int view = g.json["images"][0]["bufferView"].get<int>();
  g.json["bufferViews"][view]["byteLength"] = g.json["bufferViews"][view]["byteLength"].get<size_t>() + 5000;
  const std::string past = dir.file("past.glb");
  write_glb(g, past);
  const std::string error = test::error_of([&] { load_mesh(past); });
  EXPECT_EQ(error.rfind(past + ": not a readable glTF file: image 0's buffer view 3 reaches past its buffer (840 + 7433 bytes of 3276)", 0), 0u)
      << error;
}

TEST(MeshIO, ACharacterKeepsItsSizeFromFormatToFormat) {
  // Maya and Mixamo write FBX in centimetres, glTF is in metres: a character read from one and
  // written to the other keeps its size in the application that reads it. Its positions stay in
  // the file's units, which the mesh records and each writer declares (an FBX's UnitScaleFactor,
  // a .glb's scale on its root node).
  TempDir dir;
  const auto cm = load_mesh(kModels + "FBX/cubes_nonames.fbx");  // UnitScaleFactor 1: centimetres
  EXPECT_DOUBLE_EQ(cm->metres_per_unit, 0.01);
  EXPECT_DOUBLE_EQ(load_mesh(kModels + "FBX/box.fbx")->metres_per_unit, 1.0) << "UnitScaleFactor 100: metres";
  EXPECT_DOUBLE_EQ(load_mesh(kModels + "Collada/human.zae")->metres_per_unit, 1.0);
  EXPECT_DOUBLE_EQ(test::through_cache(*cm)->metres_per_unit, 0.01);
  // To .glb: scaled to metres on the node above the objects, and so read back.
  save(*cm, dir.file("cubes.glb"));
  EXPECT_EQ(validator_errors(dir.file("cubes.glb")), 0);
  EXPECT_EQ(glb_json(dir.file("cubes.glb"))["nodes"][0]["scale"], nlohmann::json({0.01, 0.01, 0.01}));
  const auto metres = load_mesh(dir.file("cubes.glb"));
  EXPECT_DOUBLE_EQ(metres->metres_per_unit, 1.0);
  ASSERT_EQ(metres->vertex_count(), cm->vertex_count());
  for (size_t v = 0; v < cm->vertex_count(); ++v) ASSERT_LT(glm::length(metres->positions[v] - 0.01f * cm->positions[v]), 1e-6f) << v;
  // To FBX and back: the file's unit and coordinates as they were; from metres, UnitScaleFactor 100.
  save(*cm, dir.file("cubes.fbx"));
  const auto again = load_mesh(dir.file("cubes.fbx"));
  EXPECT_DOUBLE_EQ(again->metres_per_unit, 0.01);
  EXPECT_EQ(again->vertex_count(), cm->vertex_count());
  const std::string ascii = encode_mesh(*metres, nullptr, "m.fbx", {}, FbxForm::Ascii).bytes;
  EXPECT_NE(ascii.find("P: \"UnitScaleFactor\", \"double\", \"Number\", \"\", 100"), std::string::npos);
  save(*metres, dir.file("metres.fbx"));
  EXPECT_DOUBLE_EQ(load_mesh(dir.file("metres.fbx"))->metres_per_unit, 1.0);
  // A skinned character in centimetres: its skeleton's root node is scaled, which moves its joints
  // and so its vertices.
  const auto rigged = load_mesh(kModels + "FBX/animation_with_skeleton.fbx");
  ASSERT_TRUE(rigged->skin);
  EXPECT_DOUBLE_EQ(rigged->metres_per_unit, 0.01);
  save(*rigged, dir.file("rigged.glb"));
  EXPECT_EQ(validator_errors(dir.file("rigged.glb")), 0);
  const auto rigged_m = load_mesh(dir.file("rigged.glb"));
  ASSERT_EQ(rigged_m->vertex_count(), rigged->vertex_count());
  // Within a float's precision of the chain's 71 m (its armature's scale of 100 is written on the
  // skeleton's node, and the vertices in the joints' unscaled space).
  const float close = 1e-6f * 71;
  for (size_t v = 0; v < rigged->vertex_count(); ++v) ASSERT_LT(glm::length(rigged_m->positions[v] - 0.01f * rigged->positions[v]), close) << v;
  ASSERT_EQ(rigged_m->skin->joint_count(), rigged->skin->joint_count());
  for (size_t j = 0; j < rigged->skin->joint_count(); ++j)
    ASSERT_LT(glm::length(glm::vec3(rigged_m->skin->rest_world[j][3]) - 0.01f * glm::vec3(rigged->skin->rest_world[j][3])), close) << j;
  // And its animation plays at that size: the root's keys read through the scaled skeleton node.
  ASSERT_EQ(rigged_m->animations.size(), rigged->animations.size());
  for (float t : {0.2f, 0.6f}) {
    const auto cm_pose = deform::pose_at(*rigged->skin, rigged->animations[0], t), m_pose = deform::pose_at(*rigged_m->skin, rigged_m->animations[0], t);
    for (size_t j = 0; j < rigged->skin->joint_count(); ++j)
      ASSERT_LT(glm::length(glm::vec3(m_pose[j][3]) - 0.01f * glm::vec3(cm_pose[j][3])), close) << rigged->skin->joint_names[j] << " at " << t;
  }
  // Its FBX holds the armature's scale of 100 on a node above the joints, named apart from them:
  // a joint named "skeleton" keeps its name, and the rig reads back where it was.
  Mesh named = *rigged;
  named.skin->joint_names[0] = "skeleton";
  save(named, dir.file("named.fbx"));
  const auto named_back = load_mesh(dir.file("named.fbx"));
  ASSERT_TRUE(named_back->skin);
  ASSERT_EQ(named_back->skin->joint_count(), named.skin->joint_count());
  for (size_t j = 0; j < named.skin->joint_count(); ++j) {
    const auto& names = named_back->skin->joint_names;
    const auto it = std::find(names.begin(), names.end(), named.skin->joint_names[j]);
    ASSERT_NE(it, names.end()) << named.skin->joint_names[j];
    const glm::mat4& back_rest = named_back->skin->rest_world[it - names.begin()];
    ASSERT_LT(glm::length(glm::vec3(back_rest[3]) - glm::vec3(named.skin->rest_world[j][3])), 1e-6f * 7100) << named.skin->joint_names[j];
  }
  // A unit that is no length is refused.
  Mesh bad = *cm;
  bad.metres_per_unit = 0;
  EXPECT_THROW(validate_mesh(bad), std::runtime_error);
}

TEST(MeshIO, AGlbKeepsTheFilesObjectsApart) {
  // A character of several objects (a body, its head, the axe it holds) comes back from the .glb
  // as those objects, each a node named as it was, for an engine to take apart; read back, it is
  // the mesh that went in, vertex for vertex.
  TempDir dir;
  auto bcn = load_mesh(kModels + "X/BCN_Epileptic.X");
  const std::string out = dir.file("bcn.glb");
  save(*bcn, out);
  EXPECT_EQ(validator_errors(out), 0);
  const auto j = glb_json(out);
  // Skinned: the objects are the scene's roots beside the skeleton (glTF ignores a skinned mesh's
  // parents), each with the one skin.
  ASSERT_EQ(j["meshes"].size(), 3u);
  for (int k = 0; k < 3; ++k) {
    EXPECT_EQ(j["nodes"][k]["name"], bcn->component_names[k]);
    EXPECT_EQ(j["nodes"][k]["mesh"], k);
    EXPECT_EQ(j["nodes"][k]["skin"], 0);
  }
  EXPECT_EQ(j["nodes"][3]["name"], "skeleton");
  EXPECT_EQ(j["scenes"][0]["nodes"], nlohmann::json({0, 1, 2, 3}));
  auto back = load_mesh(out);
  EXPECT_EQ(back->component_names, bcn->component_names);
  EXPECT_EQ(back->components, bcn->components);
  EXPECT_EQ(back->triangles, bcn->triangles);
  EXPECT_EQ(back->triangle_materials, bcn->triangle_materials);
  ASSERT_EQ(back->vertex_count(), bcn->vertex_count());
  for (size_t v = 0; v < bcn->vertex_count(); ++v) {
    ASSERT_LT(glm::length(back->positions[v] - bcn->positions[v]), 1e-5f) << v;
    ASSERT_EQ(back->skin->joints[v], bcn->skin->joints[v]) << v;
  }
  EXPECT_EQ(back->skin->joint_names, bcn->skin->joint_names);
  EXPECT_EQ(back->animations.size(), bcn->animations.size());

  // Blend shapes go with the object they move: Khronos's morphing cube beside a plain box, its
  // shapes and their animation on the cube's mesh alone, and all of it read back as it was.
  auto cube = load_mesh(kModels + "glTF2/glTF-Sample-Models/AnimatedMorphCube-glTF/AnimatedMorphCube.gltf");
  Mesh two = *cube;
  const uint32_t n = static_cast<uint32_t>(cube->vertex_count());
  two.component_names = {"Cube", "Box"};
  two.components.assign(2 * n, 0);
  std::fill(two.components.begin() + n, two.components.end(), 1u);
  for (uint32_t v = 0; v < n; ++v) {
    two.positions.push_back(cube->positions[v] + glm::vec3(3, 0, 0));
    two.normals.push_back(cube->normals[v]);
    two.uvs.push_back(cube->uvs.empty() ? glm::vec2(0) : cube->uvs[v]);
  }
  if (cube->uvs.empty()) two.uvs.clear();
  for (const auto& t : cube->triangles) two.triangles.push_back(t + glm::uvec3(n));
  two.triangle_materials.insert(two.triangle_materials.end(), cube->triangle_materials.begin(), cube->triangle_materials.end());
  for (auto& t : two.morphs) {
    t.positions.resize(2 * n, glm::vec3(0));
    if (!t.normals.empty()) t.normals.resize(2 * n, glm::vec3(0));
  }
  validate_mesh(two);
  const std::string shaped = dir.file("two.glb");
  save(two, shaped);
  EXPECT_EQ(validator_errors(shaped), 0);
  const auto k = glb_json(shaped);
  EXPECT_EQ(k["nodes"][0]["name"], "two");
  EXPECT_EQ(k["nodes"][0]["children"], nlohmann::json({1, 2}));
  EXPECT_EQ(k["meshes"][0]["primitives"][0]["targets"].size(), 2u);
  EXPECT_FALSE(k["meshes"][1]["primitives"][0].contains("targets")) << "the box has no blend shapes";
  ASSERT_EQ(k["animations"][0]["channels"].size(), 1u);
  EXPECT_EQ(k["animations"][0]["channels"][0]["target"]["node"], 1);
  auto again = load_mesh(shaped);
  EXPECT_EQ(again->component_names, two.component_names);
  EXPECT_EQ(again->positions, two.positions);
  EXPECT_EQ(again->morphs, two.morphs);
  EXPECT_EQ(again->animations, two.animations);
}

TEST(MeshIO, WhatAFileHoldsThatScaffoldDoesNotKeepIsSaid) {
  // Nothing is lost unsaid: a load tells what of the file it read past, each once, and a file all
  // of whose character scaffold keeps tells nothing.
  auto not_kept = [](const std::string& file) {
    std::vector<std::string> out;
    load_mesh(kModels + file, {}, nullptr, &out);
    return out;
  };
  // A clear coat's textures are kept, but for a coat's normal map on a material with none of its
  // own, which would need the tangents scaffold does not keep.
  EXPECT_EQ(not_kept("glTF2/ClearCoat-glTF/ClearCoatTest.gltf"),
            std::vector<std::string>{"the clear coat's normal map of material 'CoatNorm_Coated', which has no normal map of its own (its "
                                     "coat's needs the file's tangents, which are not kept)"});
  EXPECT_EQ(not_kept("glTF2/textureTransform/TextureTransformTest.gltf"), std::vector<std::string>{}) << "KHR_texture_transform is kept";
  // A colour layer Assimp reads as transparent black throughout (Blender reads it as white): left
  // out, for a viewer would show the cube black.
  EXPECT_EQ(not_kept("BLEND/BlenderDefault_250.blend"),
            (std::vector<std::string>{"vertex colours, every one of them transparent black (as Assimp reads some files' colour layers), "
                                      "which would hide the surface",
                                      "1 camera ('Camera')", "1 light ('Lamp')"}));
  EXPECT_TRUE(load_mesh(kModels + "BLEND/BlenderDefault_250.blend")->colors.empty());
  // An animation of nodes, where the mesh has no skin to carry it.
  EXPECT_EQ(not_kept("Collada/anims_with_full_rotations_between_keys.DAE"),
            std::vector<std::string>{"animation 'animation' of nodes (the mesh has no skin)"});
  // BCN_Epileptic.X's animation holds three nodes that are not joints still, a key each, and
  // Blender's FBX exporter keys the armature's object with two keys of one value: nothing lost
  // (the armature's channel was said to be, where it held the object where it stood). Testwuson.X
  // moves its root, above its joints, which becomes a joint (AnAnimatedRootAboveTheJoints...).
  for (const char* kept : {"Collada/human.zae", "X/BCN_Epileptic.X", "IQM/mrfixit.iqm", "glTF2/glTF-Sample-Models/AnimatedMorphCube-glTF/AnimatedMorphCube.gltf",
                           "X/Testwuson.X"})
    EXPECT_EQ(not_kept(kept), std::vector<std::string>{}) << kept;
  // A scene's cameras and lights, which a mesh file written by scaffold does not hold: Blender's
  // FBX exporter writes its default scene's two unless told to leave them out.
  for (const char* blender : {"FBX/animation_with_skeleton.fbx", "FBX/huesitos.fbx"})
    EXPECT_EQ(not_kept(blender).size(), 2u) << blender;
  EXPECT_EQ(not_kept("FBX/huesitos.fbx"), (std::vector<std::string>{"1 camera ('Camera')", "1 light ('Lamp')"}));
  EXPECT_EQ(not_kept("Collada/lights.dae"), std::vector<std::string>{"5 lights ('Lamp', 'Sun', 'Spot', 'Hemi', 'Area')"});
  EXPECT_EQ(not_kept("Collada/cameras.dae"), std::vector<std::string>{"3 cameras ('Camera', 'Camera_002', 'Camera_003')"});
  EXPECT_EQ(not_kept("glTF2/cameras/Cameras.gltf"), std::vector<std::string>{"2 cameras"});
  // Points and lines, which Assimp's reader had been told to drop without a word.
  EXPECT_EQ(not_kept("DXF/issue_2229.dxf"),
            std::vector<std::string>{"157 points and lines, which carry no surface (edges or vertices without a face: a curve, a guide)"});
  EXPECT_EQ(test::error_of([] { load_mesh(kModels + "AC/openLine.ac"); }),
            kModels + "AC/openLine.ac: the file holds no triangle meshes, only 4 points and lines, which carry no surface");
  // A glTF's lights are an extension's (KHR_lights_punctual), told as lights.
  TempDir dir;
  nlohmann::json gltf = box_gltf(dir);
  gltf["extensionsUsed"] = {"KHR_lights_punctual"};
  gltf["extensions"]["KHR_lights_punctual"]["lights"] = {{{"name", "Key"}, {"type", "directional"}}, {{"type", "point"}}};
  gltf["nodes"].push_back({{"extensions", {{"KHR_lights_punctual", {{"light", 0}}}}}});
  gltf["scenes"][0]["nodes"].push_back(gltf["nodes"].size() - 1);
  const std::string lit = dir.write("lit.gltf", gltf.dump());
  std::vector<std::string> lights;
  load_mesh(lit, {}, nullptr, &lights);
  EXPECT_EQ(lights, std::vector<std::string>{"2 lights ('Key') (extension KHR_lights_punctual)"});
}

// A material naming a texture its file does not hold (an index past the file's textures, a
// texture with no image or one past its images: a broken exporter's, a hand edit's) is read as
// untextured, as every reader reads it, and said: it had been left untextured without a word.
TEST(MeshIO, AMaterialsTextureTheFileDoesNotHoldIsSaid) {
  TempDir dir;
  const nlohmann::json good = box_gltf(dir);
  auto said = [&](const std::function<void(nlohmann::json&)>& damage) {
    nlohmann::json gltf = good;
    damage(gltf);
    std::vector<std::string> not_kept;
    const auto m = load_mesh(dir.write("box.gltf", gltf.dump()), {}, nullptr, &not_kept);
    EXPECT_TRUE(m->materials.at(0).base_texture.bytes.empty());
    return not_kept;
  };
  EXPECT_EQ(said([](nlohmann::json& g) { g["materials"][0]["pbrMetallicRoughness"]["baseColorTexture"]["index"] = 5; }),
            std::vector<std::string>{"the base colour texture of material 'Texture': it names texture 5, and the file holds 1 texture"});
  EXPECT_EQ(said([](nlohmann::json& g) { g["textures"][0].erase("source"); }),
            std::vector<std::string>{"the base colour texture of material 'Texture': its texture 0 names no image"});
  EXPECT_EQ(said([](nlohmann::json& g) { g["textures"][0]["source"] = 3; }),
            std::vector<std::string>{"the base colour texture of material 'Texture': its texture 0 names image 3, and the file holds 1 image"});
  // The file as it is: its texture, and nothing said.
  std::vector<std::string> not_kept;
  EXPECT_FALSE(load_mesh(dir.write("box.gltf", good.dump()), {}, nullptr, &not_kept)->materials.at(0).base_texture.bytes.empty());
  EXPECT_EQ(not_kept, std::vector<std::string>{});
}

// An object placed by a mirroring transform (a node scaled -1 on an axis: a left shoe made from
// the right one) winds its triangles the other way once placed: each is turned to face out
// again, as glTF says and DCCs draw it. They had faced inward, against their own normals, and
// every normal made again after a deformation (from the triangles) pointed into the body.
TEST(MeshIO, AMirroredObjectsTrianglesFaceOut) {
  auto facing_their_normals = [](const Mesh& m) {
    size_t agree = 0;
    for (const glm::uvec3& t : m.triangles) {
      const glm::vec3 g = glm::cross(m.positions[t.y] - m.positions[t.x], m.positions[t.z] - m.positions[t.x]);
      agree += glm::dot(g, m.normals[t.x] + m.normals[t.y] + m.normals[t.z]) > 0;
    }
    return agree;
  };
  // Debian's FBX of cubes, two of them mirrored.
  const auto cubes = load_mesh(kModels + "FBX/cubes_with_mirroring_and_pivot.fbx");
  EXPECT_EQ(facing_their_normals(*cubes), cubes->triangles.size());
  // A glTF box and its mirror image beside it.
  TempDir dir;
  nlohmann::json gltf = box_gltf(dir);
  gltf["nodes"].push_back({{"mesh", 0}, {"translation", {3, 0, 0}}, {"scale", {-1, 1, 1}}, {"name", "mirrored"}});
  gltf["scenes"][0]["nodes"].push_back(gltf["nodes"].size() - 1);
  const auto pair = load_mesh(dir.write("pair.gltf", gltf.dump()));
  ASSERT_EQ(pair->triangles.size(), 24u);
  EXPECT_EQ(facing_their_normals(*pair), 24u);
  // Out from each box's centre, too, and so the normals made from the triangles.
  Mesh remade = *pair;
  compute_normals(remade, normal_classes(remade));
  for (size_t v = 0; v < remade.positions.size(); ++v) {
    const glm::vec3 centre(remade.positions[v].x > 1.5f ? 3 : 0, 0, 0);
    EXPECT_GT(glm::dot(remade.normals[v], remade.positions[v] - centre), 0) << v;
  }
}

// A glTF of several scenes (Blender 3.4's exporter writes every scene of a .blend): the objects
// of its scene, as viewers show it, and those of the others said not kept; they had all been
// merged into one character. A scene that reaches no object shows nothing: all are read then.
TEST(MeshIO, AGltfsObjectsAreThoseOfItsScene) {
  TempDir dir;
  nlohmann::json gltf = box_gltf(dir);
  gltf["nodes"].push_back({{"mesh", 0}, {"translation", {3, 0, 0}}, {"name", "Turntable box"}});
  gltf["scenes"].push_back({{"name", "Turntable"}, {"nodes", {gltf["nodes"].size() - 1}}});
  auto read = [&](const nlohmann::json& g, std::vector<std::string>& not_kept) {
    not_kept.clear();
    return load_mesh(dir.write("scenes.gltf", g.dump()), {}, nullptr, &not_kept);
  };
  std::vector<std::string> not_kept;
  for (const int chosen : {0, 1}) {
    gltf["scene"] = chosen;
    const auto m = read(gltf, not_kept);
    ASSERT_EQ(m->triangles.size(), 12u) << chosen;
    float x = 0;
    for (const glm::vec3& p : m->positions) x += p.x / m->positions.size();
    EXPECT_NEAR(x, chosen ? 3 : 0, 1e-4) << chosen;
    EXPECT_EQ(not_kept, std::vector<std::string>{chosen ? "1 object outside the file's scene 'Turntable' (in another scene, or in none), which viewers do not show"
                                                        : "1 object ('Turntable box') outside the file's scene 0 (in another scene, or in none), which viewers do not show"});
  }
  gltf.erase("scene");  // none named: the first, as viewers take it
  EXPECT_EQ(read(gltf, not_kept)->triangles.size(), 12u);
  gltf["scenes"][0]["nodes"] = nlohmann::json::array();  // a scene of nothing: every object
  gltf["scene"] = 0;
  EXPECT_EQ(read(gltf, not_kept)->triangles.size(), 24u);
  EXPECT_EQ(not_kept, std::vector<std::string>{});
}

TEST(MeshIO, AClearCoatsTexturesGoThroughTheGlbWithTheMaterial) {
  // A material extension that names textures (KHR_materials_clearcoat here; sheen, specular and
  // transmission alike) is kept with them: Khronos's clear coat test, each coated material's
  // textures written into the .glb with it and named there, and read back the same bytes (the
  // validator's account of the .glb: AGltfMaterialKeepsItsNormalMapMetalGlowAndAlpha). A texture
  // the extension names on a third set of texture coordinates, which scaffold does not keep, drops
  // the extension, and the load says so.
  TempDir dir;
  const std::string folder = kModels + "glTF2/ClearCoat-glTF/";
  const auto m = load_mesh(folder + "ClearCoatTest.gltf");
  std::map<std::string, const Material*> by_name;
  for (const auto& material : m->materials) by_name[material.name] = &material;
  ASSERT_TRUE(by_name.count("Partial_Coated") && by_name.count("CoatNorm_Coated"));
  const Material& partial = *by_name["Partial_Coated"];
  ASSERT_EQ(partial.extension_textures.size(), 1u);
  EXPECT_EQ(partial.extension_textures[0].bytes, test::read(folder + "PartialCoating.png"));
  EXPECT_EQ(nlohmann::json::parse(partial.gltf_extensions.at("KHR_materials_clearcoat"))["clearcoatTexture"]["index"], 0);
  save(*m, dir.file("coat.glb"));
  const Glb g = read_glb(dir.file("coat.glb"));
  auto image_of = [&](const nlohmann::json& info) {
    const auto& view = g.json["bufferViews"][g.json["images"][g.json["textures"][info["index"].get<int>()]["source"].get<int>()]["bufferView"].get<int>()];
    return g.bin.substr(view.value("byteOffset", size_t(0)), view["byteLength"].get<size_t>());
  };
  int coats = 0;
  for (const auto& material : g.json["materials"]) {
    const auto& coat = material.value("extensions", nlohmann::json::object()).value("KHR_materials_clearcoat", nlohmann::json::object());
    for (const auto& [name, key, file] : {std::tuple{"Partial_Coated", "clearcoatTexture", "PartialCoating.png"},
                                          {"RoughVariations_Coated", "clearcoatRoughnessTexture", "RoughnessStripes.png"},
                                          {"SharedNorm_Coated", "clearcoatNormalTexture", "RibsNormal.png"}})
      if (material["name"] == name) {
        ++coats;
        EXPECT_EQ(image_of(coat[key]), test::read(folder + file)) << name;
      }
  }
  EXPECT_EQ(coats, 3);
  const auto again = load_mesh(dir.file("coat.glb"));
  ASSERT_EQ(again->materials.size(), m->materials.size());
  for (size_t i = 0; i < m->materials.size(); ++i) {
    EXPECT_EQ(again->materials[i].gltf_extensions, m->materials[i].gltf_extensions) << m->materials[i].name;
    EXPECT_EQ(again->materials[i].extension_textures, m->materials[i].extension_textures) << m->materials[i].name;
  }
  // The coat's texture on TEXCOORD_2: the extension is not kept, and the load says so.
  nlohmann::json j = nlohmann::json::parse(test::read(folder + "ClearCoatTest.gltf"));
  for (auto& material : j["materials"])
    if (material["name"] == "Partial_Coated") material["extensions"]["KHR_materials_clearcoat"]["clearcoatTexture"]["texCoord"] = 2;
  dir.write("third.gltf", j.dump());
  for (const auto& entry : fs::directory_iterator(folder))
    if (entry.path().extension() != ".gltf") fs::copy_file(entry.path(), dir.file(entry.path().filename().string()));
  std::vector<std::string> not_kept;
  const auto third = load_mesh(dir.file("third.gltf"), {}, nullptr, &not_kept);
  for (const auto& material : third->materials)
    if (material.name == "Partial_Coated") {
      EXPECT_FALSE(material.gltf_extensions.count("KHR_materials_clearcoat"));
    }
  EXPECT_NE(std::find(not_kept.begin(), not_kept.end(), "extension KHR_materials_clearcoat on 1 material, where it names a texture not kept (in a "
                                                        "format glTF does not hold, or on a third set of texture coordinates)"),
            not_kept.end());
}

TEST(MeshIO, AGltfAccessorOfTheWrongTypeIsRefusedNotReadPast) {
  // The morphing cube with its positions declared VEC2 (each element two floats): reading three
  // from each would run past the last. It is refused, the file and the attribute named.
  TempDir dir;
  const std::string folder = kModels + "glTF2/glTF-Sample-Models/AnimatedMorphCube-glTF/";
  std::string text = test::read(folder + "AnimatedMorphCube.gltf");
  const std::string third = "\"count\": 24,\n      \"type\": \"VEC3\",\n      \"max\"";  // accessor 2, the POSITION
  ASSERT_NE(text.find(third), std::string::npos);
  text.replace(text.find(third), third.size(), "\"count\": 24,\n      \"type\": \"VEC2\",\n      \"max\"");
  dir.write("cube.gltf", text);
  dir.write("AnimatedMorphCube.bin", test::read(folder + "AnimatedMorphCube.bin"));
  try {
    load_mesh(dir.file("cube.gltf"));
    ADD_FAILURE() << "a VEC2 POSITION was read";
  } catch (const std::runtime_error& e) {
    EXPECT_NE(std::string(e.what()).find("cube.gltf"), std::string::npos) << e.what();
    EXPECT_NE(std::string(e.what()).find("POSITION has 2 components an element, not 3"), std::string::npos) << e.what();
  }
  // Indices of signed bytes, which the specification does not allow: refused (a -128 was cast to
  // an index; found by fuzzing).
  Glb g = read_glb(kModels + "glTF2/BoxTextured-glTF-Binary/BoxTextured.glb");
  const int indices = g.json["meshes"][0]["primitives"][0]["indices"].get<int>();
  g.json["accessors"][indices]["componentType"] = 5120;  // BYTE
  write_glb(g, dir.file("signed.glb"));
  EXPECT_EQ(test::error_of([&] { load_mesh(dir.file("signed.glb")); }),
            dir.file("signed.glb") + ": mesh '" + g.json["meshes"][0].value("name", "") + "' has indices that are not unsigned integers");
  // So for a vertex's joint: one of -1, in signed bytes, is no joint (it was cast to one).
  const auto skinned = load_mesh(kModels + "glTF2/simple_skin/simple_skin.gltf");
  ASSERT_TRUE(skinned->skin);
  save(*skinned, dir.file("skin.glb"));
  Glb s = read_glb(dir.file("skin.glb"));
  nlohmann::json& joints = s.json["accessors"][s.json["meshes"][0]["primitives"][0]["attributes"]["JOINTS_0"].get<int>()];
  ASSERT_GT(skinned->skin->weights[0][0], 0.0f);
  joints["componentType"] = 5120;  // BYTE
  s.bin[s.json["bufferViews"][joints["bufferView"].get<int>()].value("byteOffset", size_t(0)) + joints.value("byteOffset", size_t(0))] = '\xff';
  write_glb(s, dir.file("no_joint.glb"));
  EXPECT_EQ(test::error_of([&] { load_mesh(dir.file("no_joint.glb")); }),
            dir.file("no_joint.glb") + ": vertex 0 is bound to a joint that does not exist");
}

TEST(MeshIO, ATexturesPlacementOnItsImageIsKeptThroughTheGlb) {
  // KHR_texture_transform (a tiling detail map, an atlas's cell): Khronos's test scene's offsets,
  // rotation and scales are read, and written back into the .glb (validator clean).
  TempDir dir;
  auto m = load_mesh(kModels + "glTF2/textureTransform/TextureTransformTest.gltf");
  auto named = [&](const Mesh& mesh, const std::string& name) -> const Texture& {
    for (const auto& mat : mesh.materials)
      if (mat.name == name) return mat.base_texture;
    ADD_FAILURE() << name;
    return mesh.materials[0].base_texture;
  };
  EXPECT_EQ(named(*m, "Offset U").offset, glm::vec2(0.5f, 0));
  EXPECT_NEAR(named(*m, "Rotation").rotation, 0.3927f, 1e-4f);
  EXPECT_EQ(named(*m, "Scale").scale, glm::vec2(1.5f));
  EXPECT_EQ(named(*m, "All").offset, glm::vec2(-0.2f, -0.1f));
  EXPECT_FALSE(named(*m, "Correct").transformed());
  // Turned a quarter, a UV along u goes along -v (KHR_texture_transform's rotation matrix).
  Texture quarter;
  quarter.rotation = 1.5707963f;
  EXPECT_LT(glm::length(quarter.place({1, 0}) - glm::vec2(0, -1)), 1e-6f);
  save(*m, dir.file("placed.glb"));
  EXPECT_EQ(validator_errors(dir.file("placed.glb")), 0);
  EXPECT_EQ(glb_json(dir.file("placed.glb"))["extensionsUsed"], nlohmann::json({"KHR_texture_transform"}));
  EXPECT_EQ(load_mesh(dir.file("placed.glb"))->materials, m->materials);
}

TEST(MeshIO, AnObjsPlainColoursAreItsMaterialsFaceByFace) {
  // A blockout exported with a colour per material (Kd) comes in coloured, each face in the
  // material its `usemtl` gave it, though OpenMesh adds a non-manifold face on copies of its
  // vertices and leaves out a degenerate one.
  TempDir dir;
  dir.write("c.mtl", "newmtl red\nKd 1 0 0\nnewmtl glass\nKd 0 0 1\nd 0.5\nnewmtl plain\nNs 10\n");
  const std::string obj = dir.write("c.obj",
                                    "mtllib c.mtl\n"
                                    "v 0 0 0\nv 1 0 0\nv 0 1 0\nv 0 -1 0\nv 0 0 1\nv 1 1 1\nv 2 2 2\nv 3 0 0\n"
                                    "f 1 2 3\n"           // before any usemtl: no material
                                    "usemtl red\nf 2 1 4\n"
                                    "f 1 2 5\n"           // a third face on the edge 1-2
                                    "usemtl glass\nf 3 2 6 7\n"  // a quad: two triangles
                                    "f 1 1 2\n"           // two corners at one vertex: not a face
                                    "usemtl nothing\nf 6 7 8\n"   // a material no library has
                                    "usemtl plain\nf 2 6 8\n");   // one with no colour
  const auto m = load_mesh(obj);
  ASSERT_EQ(m->triangles.size(), 7u);
  ASSERT_EQ(m->materials.size(), 2u);
  EXPECT_EQ(m->materials[0].name, "red");
  EXPECT_EQ(m->materials[0].base_color, glm::vec4(1, 0, 0, 1));
  EXPECT_EQ(m->materials[0].alpha_mode, "OPAQUE");
  EXPECT_EQ(m->materials[1].name, "glass");
  EXPECT_EQ(m->materials[1].base_color, glm::vec4(0, 0, 1, 0.5f));
  EXPECT_EQ(m->materials[1].alpha_mode, "BLEND");
  EXPECT_EQ(m->triangle_materials, (std::vector<int32_t>{-1, 0, 0, 1, 1, -1, -1}));

  // So an OBJ scaffold wrote reads back with its colours: human.zae's skin, beside its textured eyes.
  const auto human = load_mesh(kModels + "Collada/human.zae");
  const std::string out = dir.file("human.obj");
  save(*human, out);
  const auto back = load_mesh(out);
  ASSERT_EQ(back->materials.size(), 2u);
  for (size_t k = 0; k < 2; ++k) {
    const Material& mat = back->materials[k];
    const int was = mat.base_texture.bytes.empty() ? 0 : 1;  // DefaultSkin, Eye_brown
    EXPECT_EQ(std::count(back->triangle_materials.begin(), back->triangle_materials.end(), static_cast<int32_t>(k)),
              std::count(human->triangle_materials.begin(), human->triangle_materials.end(), was)) << mat.name;
    if (was == 0) {
      EXPECT_EQ(mat.base_color, human->materials[0].base_color);
    }
  }
  // A material's name may hold spaces.
  for (const auto& [file, name] : std::vector<std::pair<std::string, std::string>>{
           {"space_in_material_name.obj", "Hard Shiny Plastic White"}, {"box_mat_with_spaces.obj", "Material name with many, many spaces"}}) {
    const auto spaced = load_mesh(kModels + "OBJ/" + file);
    ASSERT_EQ(spaced->materials.size(), 1u) << file;
    EXPECT_EQ(spaced->materials[0].name, name);
    EXPECT_EQ(std::count(spaced->triangle_materials.begin(), spaced->triangle_materials.end(), 0), static_cast<long>(spaced->triangles.size()));
  }
  // A name not in UTF-8 (regr01.obj's Latin-1 "Terraind\xe6k") is made UTF-8, as glTF needs.
  const auto regr = load_mesh(kModels + "OBJ/regr01.obj");
  EXPECT_NE(std::find_if(regr->materials.begin(), regr->materials.end(), [](const Material& mat) { return mat.name == "Terraind\xc3\xa6k"; }),
            regr->materials.end());
  // So is an object's name, which names its node in a .glb (the .glb's writer stopped at the
  // Latin-1 one: "invalid UTF-8 byte"); and one a looser test of UTF-8 took for it, a lead byte
  // past U+10FFFF (found by fuzzing).
  const std::string two = dir.write("two.obj", "o K\xf6rper\nv 0 0 0\nv 1 0 0\nv 0 1 0\nf 1 2 3\no Kopf\xf7\x80\x80\x80\nv 0 0 1\nv 1 0 1\nv 0 1 1\nf 4 5 6\n");
  const auto objects = load_mesh(two);
  save(*objects, dir.file("two.glb"));
  const auto glb = load_mesh(dir.file("two.glb"));
  for (const auto* names : {&objects->component_names, &glb->component_names})
    for (const char* name : {"K\xc3\xb6rper", "Kopf\xc3\xb7\xc2\x80\xc2\x80\xc2\x80"})
      EXPECT_NE(std::find(names->begin(), names->end(), name), names->end()) << name;
}

TEST(MeshIO, AFileWithoutNormalsIsSmoothAcrossItsUvSeams) {
  // A roof of two faces, folded along its ridge, with no normals in the file and the ridge a UV
  // seam (each face's corners on their own texels): the copies of each ridge vertex share one
  // normal, between the two faces', where each had taken its own face's alone.
  TempDir dir;
  const std::string obj = dir.write("roof.obj", "v 0 0 0\nv 0 0 1\nv 1 1 0\nv 1 1 1\nv 2 0 0\nv 2 0 1\n"
                                                "vt 0 0\nvt 0 1\nvt 0.4 0\nvt 0.4 1\nvt 0.6 0\nvt 0.6 1\nvt 1 0\nvt 1 1\n"
                                                "f 1/1 2/2 4/4 3/3\nf 3/5 4/6 6/8 5/7\n");
  const auto m = load_mesh(obj);
  std::map<float, std::vector<glm::vec3>> ridge;  // by z
  for (size_t v = 0; v < m->vertex_count(); ++v)
    if (m->positions[v].x == 1) ridge[m->positions[v].z].push_back(m->normals[v]);
  ASSERT_EQ(ridge.size(), 2u);
  for (const auto& [z, normals] : ridge) {
    ASSERT_GE(normals.size(), 2u) << z;  // split for the UVs
    for (const glm::vec3& n : normals) {
      EXPECT_GT(glm::dot(n, normals[0]), 0.99999f) << z;
      EXPECT_GT(n.y, 0.9f) << z;  // between the faces' (+-0.71, 0.71)
    }
  }
}

TEST(MeshIO, AnObjsNormalsArePerCornerAndItsHardEdgesStayHard) {
  // Two faces of a box meeting at a hard edge, their corners on the edge sharing `v`s but each face
  // naming its own `vn` (as Blender writes sharp edges): each corner keeps the normal its face
  // names (OpenMesh kept one per vertex, and the front face's edge was lit as the side). And a
  // face whose corners name three normals has each where the file puts it, whichever corner
  // OpenMesh starts the face from.
  TempDir dir;
  const std::string box = dir.write("box.obj", "v 0 0 0\nv 1 0 0\nv 1 1 0\nv 0 1 0\nv 1 0 -1\nv 1 1 -1\nvn 0 0 1\nvn 1 0 0\n"
                                               "f 1//1 2//1 3//1 4//1\nf 2//2 5//2 6//2 3//2\n");
  const auto m = load_mesh(box);
  ASSERT_EQ(m->vertex_count(), 8u);  // the edge's two vertices, once per face
  for (size_t i = 0; i < m->triangles.size(); ++i) {
    const glm::vec3 want = i < 2 ? glm::vec3(0, 0, 1) : glm::vec3(1, 0, 0);
    for (uint32_t v : {m->triangles[i].x, m->triangles[i].y, m->triangles[i].z}) EXPECT_EQ(m->normals[v], want) << "triangle " << i;
  }
  const std::string fan = dir.write("fan.obj", "v 0 0 0\nv 1 0 0\nv 0 1 0\nvn 0 0 1\nvn 0.6 0 0.8\nvn 0 0.6 0.8\nf 3//3 1//1 2//2\n");
  const auto f = load_mesh(fan);
  ASSERT_EQ(f->vertex_count(), 3u);
  for (size_t v = 0; v < 3; ++v) {
    const glm::vec3 p = f->positions[v];
    const glm::vec3 want = p.x == 1 ? glm::vec3(0.6f, 0, 0.8f) : p.y == 1 ? glm::vec3(0, 0.6f, 0.8f) : glm::vec3(0, 0, 1);
    EXPECT_LT(glm::length(f->normals[v] - want), 1e-6f) << v;
  }
}

TEST(MeshIO, DebiansWusonObjHasTheNormalsItsFacesName) {
  // WusonOBJ.obj names a normal per corner (`f 1/1/1`), numbered apart from its vertices: each
  // vertex gets the one its faces name, where OpenMesh had given some 240 of them another's.
  const std::string path = kModels + "OBJ/WusonOBJ.obj";
  std::vector<glm::vec3> v, vn;
  std::map<uint32_t, uint32_t> normal_of;  // file vertex -> the vn its corners name
  std::istringstream in(test::read(path));
  for (std::string line; std::getline(in, line);) {
    std::istringstream w(line);
    std::string key;
    w >> key;
    glm::vec3 p;
    if (key == "v" && (w >> p.x >> p.y >> p.z)) v.push_back(p);
    if (key == "vn" && (w >> p.x >> p.y >> p.z)) vn.push_back(glm::normalize(p));
    if (key == "f")
      for (std::string corner; w >> corner;) {
        const size_t a = corner.find('/'), b = corner.rfind('/');
        normal_of[std::stoul(corner.substr(0, a)) - 1] = std::stoul(corner.substr(b + 1)) - 1;
      }
  }
  std::map<std::tuple<float, float, float>, int> held;  // positions and how many vertices hold them
  for (const auto& p : v) ++held[{p.x, p.y, p.z}];
  std::map<std::tuple<float, float, float>, glm::vec3> want;
  for (const auto& [i, n] : normal_of)
    if (held[{v[i].x, v[i].y, v[i].z}] == 1) want[{v[i].x, v[i].y, v[i].z}] = vn[n];
  const auto m = load_mesh(path);
  size_t checked = 0;
  for (size_t k = 0; k < m->vertex_count(); ++k)
    if (const auto it = want.find({m->positions[k].x, m->positions[k].y, m->positions[k].z}); it != want.end()) {
      ++checked;
      EXPECT_GT(glm::dot(m->normals[k], it->second), 0.9999f) << "vertex " << k;
    }
  EXPECT_GT(checked, 2000u);
}

TEST(MeshIO, AnStlHasNoTextureCoordinatesAndAnObjFaceWithoutThemIsAtTheirOrigin) {
  // OpenMesh says it read an STL's texture coordinates and leaves them uninitialised: each run
  // wrote other UVs into the .glb, other bytes every time.
  const auto stl = load_mesh(kModels + "STL/Spider_binary.stl");
  EXPECT_TRUE(stl->uvs.empty());
  TempDir dir;
  save(*stl, dir.file("spider.glb"));
  EXPECT_FALSE(glb_json(dir.file("spider.glb"))["meshes"][0]["primitives"][0]["attributes"].contains("TEXCOORD_0"));
  // An OBJ face naming no `vt` beside faces that do: its corners are at (0, 0) of the texture
  // (scaffold's v down: (0, 1)), whatever OpenMesh left there.
  const std::string obj = dir.write("mixed.obj", "v 0 0 0\nv 1 0 0\nv 0 1 0\nv 1 1 0\nvt 0.5 0.5\nvt 0.75 0.5\nvt 0.5 0.75\n"
                                                 "f 1/1 2/2 3/3\nf 2 4 3\n");
  const auto m = load_mesh(obj);
  ASSERT_EQ(m->triangles.size(), 2u);
  for (uint32_t v : {m->triangles[1].x, m->triangles[1].y, m->triangles[1].z}) EXPECT_EQ(m->uvs[v], glm::vec2(0, 1)) << v;
}

// OpenMesh's OBJ reader is one for the whole process and keeps the last .mtl it read: an OBJ read
// after another, whose own .mtl is missing or spelled in another case, had taken the textures of
// the first's materials of the same names (a second LoadMesh of a graph, a --watch rerun).
TEST(MeshIO, AnObjReadAfterAnotherHasOnlyItsOwnMaterials) {
  TempDir first, second;
  first.write("skin.png", render::encode_png({1, 0, 0}, 1, 1));
  first.write("a.mtl", "newmtl skin\nmap_Kd skin.png\n");
  const std::string quad = "v 0 0 0\nv 1 0 0\nv 1 1 0\nvt 0 0\nvt 1 0\nvt 1 1\nusemtl skin\nf 1/1 2/2 3/3\n";
  first.write("a.obj", "mtllib a.mtl\n" + quad);
  ASSERT_FALSE(load_mesh(first.file("a.obj"))->materials.at(0).base_texture.bytes.empty());
  second.write("b.obj", "mtllib b.mtl\n" + quad);
  std::vector<std::string> not_kept;
  EXPECT_TRUE(load_mesh(second.file("b.obj"), {}, nullptr, &not_kept)->materials.empty());
  EXPECT_EQ(not_kept, std::vector<std::string>{"the materials of 'b.mtl', which is not beside the mesh"});
  // Its library in another case (found by scaffold, not by OpenMesh): its own texture.
  const std::string blue = render::encode_png({0, 0, 1}, 1, 1);
  second.write("blue.png", blue);
  second.write("B.MTL", "newmtl skin\nmap_Kd blue.png\n");
  const auto own = load_mesh(second.file("b.obj"));
  ASSERT_EQ(own->materials.size(), 1u);
  EXPECT_EQ(own->materials[0].base_texture.bytes, blue);
  // And several at once, as LoadMesh nodes run under -j: each its own.
  std::vector<std::thread> readers;
  std::atomic<int> right{0};
  for (int i = 0; i < 8; ++i)
    readers.emplace_back([&, i] {
      const auto m = load_mesh(i % 2 ? first.file("a.obj") : second.file("b.obj"));
      right += m->materials.size() == 1 && m->materials[0].base_texture.bytes == (i % 2 ? test::read(first.file("skin.png")) : blue);
    });
  for (auto& t : readers) t.join();
  EXPECT_EQ(right, 8);
}

TEST(MeshIO, AnObjsTexturedMaterialsKeepTheirNames) {
  // An engine binds its shaders by material name: Debian's spider.obj's textured materials are
  // named as its .mtl names them (they were named by their texture files, `SpiderTex.jpg`), each
  // on the faces its `usemtl` gives it.
  const auto spider = load_mesh(kModels + "OBJ/spider.obj");
  std::vector<std::string> names;
  for (const auto& mat : spider->materials) names.push_back(mat.name);
  EXPECT_EQ(names, (std::vector<std::string>{"HLeibTex", "Skin", "BeinTex", "Augentex"}));
  EXPECT_EQ(spider->materials[0].base_texture.bytes, test::read(kModels + "OBJ/SpiderTex.jpg"));
  // Two materials on one texture stay two, and a name goes through an OBJ and a .glb.
  TempDir dir;
  const std::string png = std::string("\x89PNG\r\n\x1a\n", 8) + "skin";
  dir.write("skin.png", png);
  dir.write("a.mtl", "newmtl skin\nmap_Kd skin.png\nnewmtl skin_wet\nNs 90\nmap_Kd skin.png\n");
  const std::string obj = dir.write("a.obj", "mtllib a.mtl\nv 0 0 0\nv 1 0 0\nv 0 1 0\nv 1 1 0\nvt 0 0\nvt 1 0\nvt 0 1\nvt 1 1\n"
                                             "usemtl skin\nf 1/1 2/2 3/3\nusemtl skin_wet\nf 2/2 4/4 3/3\n");
  const auto m = load_mesh(obj);
  ASSERT_EQ(m->materials.size(), 2u);
  EXPECT_EQ(m->materials[0].name, "skin");
  EXPECT_EQ(m->materials[1].name, "skin_wet");
  EXPECT_EQ(m->materials[1].base_texture.bytes, png);
  EXPECT_EQ(m->triangle_materials, (std::vector<int32_t>{0, 1}));
  save(*m, dir.file("saved.obj"));
  const auto back = load_mesh(dir.file("saved.obj"));
  ASSERT_EQ(back->materials.size(), 2u);
  EXPECT_EQ(back->materials[1].name, "skin_wet");
  save(*back, dir.file("saved.glb"));
  EXPECT_EQ(glb_json(dir.file("saved.glb"))["materials"][1]["name"], "skin_wet");
}

TEST(MeshIO, AnObjsMaterialsGoIntoItsMtlEachNameOnceAndEachImageOnce) {
  // Two materials of one name sharing an image, one with a colour and opacity only, and a triangle
  // with none: four names in the .mtl, one texture file, every triangle under its own `usemtl`.
  Mesh m;
  for (int k = 0; k < 4; ++k)
    for (glm::vec3 p : {glm::vec3(0, 0, 0), glm::vec3(1, 0, 0), glm::vec3(0, 1, 0)}) m.positions.push_back(p + glm::vec3(2 * k, 0, 0));
  for (uint32_t k = 0; k < 4; ++k) m.triangles.emplace_back(3 * k, 3 * k + 1, 3 * k + 2);
  m.uvs.assign(12, glm::vec2(0.5f));
  const std::string png = std::string("\x89PNG\r\n\x1a\n", 8) + "pixels";
  m.materials = {material("my skin", glm::vec4(1), png, "image/png"), material("my skin", glm::vec4(1), png, "image/png"),
                 material("", glm::vec4(0.2f, 0.4f, 0.6f, 0.5f))};
  m.triangle_materials = {0, 1, 2, -1};
  const EncodedMesh e = encode_mesh(m, nullptr, "out/hero one.obj");
  ASSERT_EQ(e.beside.size(), 2u);
  EXPECT_EQ(e.beside[0].first, "hero_one.mtl");
  EXPECT_EQ(e.beside[1], (std::pair<std::string, std::string>("hero_one_my_skin.png", png)));
  const std::string mtl = e.beside[0].second;
  for (const char* line : {"newmtl my_skin\n", "newmtl my_skin_2\n", "newmtl material_2\n", "newmtl default\n", "d 0.5\n"})
    EXPECT_NE(mtl.find(line), std::string::npos) << line << " in\n" << mtl;
  size_t maps = 0;
  for (size_t at = mtl.find("map_Kd hero_one_my_skin.png"); at != std::string::npos; at = mtl.find("map_Kd hero_one_my_skin.png", at + 1)) ++maps;
  EXPECT_EQ(maps, 2u);
  EXPECT_NE(e.bytes.find("\nmtllib hero_one.mtl\n"), std::string::npos);
  for (const char* use : {"usemtl my_skin\n", "usemtl my_skin_2\n", "usemtl material_2\n", "usemtl default\n"})
    EXPECT_NE(e.bytes.find(use), std::string::npos) << use;
  // A material named with what no file name may hold (a glTF's "Body/Skin", a Maya namespace's
  // "hero:eyes") keeps its name in the .mtl and gives its texture file a name every system
  // takes, for the OBJ and the FBX alike (a `/` had failed the save).
  Mesh slashed = m;
  slashed.materials = {material("Body/Skin", glm::vec4(1), png, "image/png"),
                       material("hero:eyes", glm::vec4(1), png + "2", "image/png")};
  slashed.triangle_materials = {0, 1, 1, -1};
  for (const char* file : {"hero.obj", "hero.fbx"}) {
    const EncodedMesh named = encode_mesh(slashed, nullptr, file);
    std::vector<std::string> files;
    for (const auto& [name, bytes] : named.beside) files.push_back(name);
    const std::string obj = std::string(file) == "hero.obj" ? "hero.mtl" : "";
    std::vector<std::string> expected{"hero_Body_Skin.png", "hero_hero_eyes.png"};
    if (!obj.empty()) expected.insert(expected.begin(), obj);
    EXPECT_EQ(files, expected) << file;
    if (!obj.empty()) {
      EXPECT_NE(named.beside[0].second.find("newmtl Body/Skin\nKd 1 1 1\nillum 1\nmap_Kd hero_Body_Skin.png\n"), std::string::npos)
          << named.beside[0].second;
    }
  }
  // A mesh without materials is one file, as before.
  Mesh plain = m;
  plain.materials.clear(), plain.triangle_materials.clear();
  const EncodedMesh p = encode_mesh(plain, nullptr, "plain.obj");
  EXPECT_TRUE(p.beside.empty());
  EXPECT_EQ(p.bytes.find("mtllib"), std::string::npos);
}

TEST(MeshIO, AGlowGoesIntoAnObjAndAnFbxAndComesBack) {
  // A material that glows (a character's eyes, a screen): its emissive colour, here brighter than
  // 1 as an .mtl's Ke may be, and its glow texture, through an OBJ, a binary and an ASCII FBX and
  // back. (Debian 12's Assimp writes an FBX's colour as the old `Emissive`, where its own reader
  // and Blender's do not look: SaveMesh adds `EmissiveColor` and `EmissiveFactor`.)
  TempDir dir;
  Mesh m;
  for (glm::vec3 p : {glm::vec3(0, 0, 0), glm::vec3(1, 0, 0), glm::vec3(0, 1, 0)}) m.positions.push_back(p);
  m.triangles.emplace_back(0, 1, 2);
  m.uvs.assign(3, glm::vec2(0.5f));
  const std::string png = render::encode_png({1, 0.5f, 0}, 1, 1);
  m.materials = {material("eyes", glm::vec4(1))};
  m.materials[0].set_glow(glm::vec3(2, 1, 0.5f));
  m.materials[0].emissive.bytes = png, m.materials[0].emissive.mime = "image/png";
  m.triangle_materials = {0};
  EXPECT_EQ(m.materials[0].emissive_factor, glm::vec3(1, 0.5f, 0.25f));
  EXPECT_EQ(m.materials[0].emissive_strength(), 2.0f);
  for (const char* file : {"glow.obj", "glow.fbx", "glow_ascii.fbx"}) {
    save(m, dir.file(file), nullptr, std::string(file) == "glow_ascii.fbx" ? FbxForm::Ascii : FbxForm::Binary);
    const auto back = load_mesh(dir.file(file));
    ASSERT_EQ(back->materials.size(), 1u) << file;
    EXPECT_EQ(back->materials[0].emissive.bytes, png) << file;
    const glm::vec3 got = back->materials[0].emissive_factor * back->materials[0].emissive_strength();
    EXPECT_LT(glm::length(got - glm::vec3(2, 1, 0.5f)), 1e-5f) << file << ": " << got.x << " " << got.y << " " << got.z;
  }
  const std::string ascii = test::read(dir.file("glow_ascii.fbx"));
  EXPECT_NE(ascii.find("P: \"EmissiveColor\", \"Color\", \"\", \"A\", 1, 0.5, 0.25\n"), std::string::npos) << ascii;
  EXPECT_NE(ascii.find("P: \"EmissiveFactor\", \"Number\", \"\", \"A\", 2\n"), std::string::npos);
  const std::string mtl = test::read(dir.file("glow.mtl"));
  EXPECT_NE(mtl.find("Ke 2 1 0.5\n"), std::string::npos) << mtl;
  EXPECT_NE(mtl.find("map_Ke glow_eyes_glow.png\n"), std::string::npos) << mtl;
  // An opacity map (a hair card's map_d) is not kept, and said.
  dir.write("hair.mtl", "newmtl hair\nKd 0.3 0.2 0.1\nmap_d -clamp on hair_alpha.png\n");
  const std::string hair = dir.write("hair.obj", "mtllib hair.mtl\nv 0 0 0\nv 1 0 0\nv 0 1 0\nusemtl hair\nf 1 2 3\n");
  std::vector<std::string> not_kept;
  load_mesh(hair, {}, nullptr, &not_kept);
  ASSERT_EQ(not_kept.size(), 1u);
  EXPECT_EQ(not_kept[0], "the opacity map 'hair_alpha.png' (map_d) of material 'hair': glTF holds opacity in the colour texture's alpha; put it there");
  // An .mtl's glow alone, without a colour: Blender's Ke and map_Ke.
  dir.write("lamp.mtl", "newmtl bulb\nKe 0.9 0.8 0.1\n");
  const std::string lamp = dir.write("lamp.obj", "mtllib lamp.mtl\nv 0 0 0\nv 1 0 0\nv 0 1 0\nusemtl bulb\nf 1 2 3\n");
  const auto bulb = load_mesh(lamp);
  ASSERT_EQ(bulb->materials.size(), 1u);
  EXPECT_EQ(bulb->materials[0].emissive_factor, glm::vec3(0.9f, 0.8f, 0.1f));
  EXPECT_EQ(test::read(dir.file("glow_eyes_glow.png")), png);
}

TEST(MeshIO, PartsAreWrittenAsThePartAttribute) {
  TempDir dir;
  auto m = load_mesh(kModels + "X/BCN_Epileptic.X");
  Parts parts;
  parts.names = {"head", "chest"};
  for (const auto& p : m->positions) parts.labels.push_back(p.y > 0.5f ? 0 : 1);
  const std::string out = dir.file("parts.glb");
  save(*m, out, &parts);
  EXPECT_EQ(validator_errors(out), 0);
  const auto j = glb_json(out);
  // On each of its three objects' meshes, for each of their vertices.
  ASSERT_EQ(j["meshes"].size(), 3u);
  size_t labelled = 0;
  for (const auto& mesh : j["meshes"]) {
    EXPECT_EQ(mesh["extras"]["parts"], nlohmann::json({"head", "chest"}));
    const int acc = mesh["primitives"][0]["attributes"]["_PART"];
    EXPECT_EQ(j["accessors"][acc]["componentType"], 5123);  // UNSIGNED_SHORT
    labelled += j["accessors"][acc]["count"].get<size_t>();
  }
  EXPECT_EQ(labelled, m->vertex_count());
  Parts wrong;
  wrong.names = {"a"};
  wrong.labels = {0};
  EXPECT_THROW(encode_mesh(*m, &wrong, out), std::runtime_error);
}

TEST(MeshIO, ObjWritesAGroupPerPartWhosePartsStillMeet) {
  TempDir dir;
  auto m = load_mesh(kModels + "Collada/human.zae");
  Parts parts;
  parts.names = {"upper", "left", "right", "unused"};
  for (const auto& p : m->positions) parts.labels.push_back(p.y > 1.0f ? 0 : p.x > 0 ? 1 : 2);
  const std::string with = dir.file("parts.obj"), without = dir.file("plain.obj");
  save(*m, with, &parts);
  save(*m, without);
  // Each triangle in the group of the part most of its vertices belong to.
  std::map<std::string, size_t> expected;
  for (const auto& t : m->triangles) {
    const uint16_t a = parts.labels[t.x], b = parts.labels[t.y], c = parts.labels[t.z];
    ++expected[parts.names[(a == b || a == c) ? a : b == c ? b : a]];
  }
  std::vector<std::string> order;
  std::map<std::string, size_t> faces;
  size_t positions = 0, plain_positions = 0;
  std::string group;
  std::ifstream in(with);
  for (std::string line; std::getline(in, line);) {
    if (line.rfind("g ", 0) == 0) order.push_back(group = line.substr(2));
    if (line.rfind("f ", 0) == 0) ++faces[group];
    positions += line.rfind("v ", 0) == 0;
  }
  std::ifstream plain(without);
  for (std::string line; std::getline(plain, line);) plain_positions += line.rfind("v ", 0) == 0;
  EXPECT_EQ(order, (std::vector<std::string>{"upper", "left", "right"}));  // in the parts' order; no empty group
  EXPECT_EQ(faces, expected);
  // The groups share their border's positions: no more than the mesh without parts, so no crack.
  EXPECT_EQ(positions, plain_positions);
  auto back = load_mesh(with);
  EXPECT_EQ(back->triangles.size(), m->triangles.size());
  EXPECT_TRUE(keeps_parts("a.obj") && keeps_parts("a.GLB") && !keeps_parts("a.fbx") && !keeps_parts("a.stl"));
  Parts wrong;
  wrong.names = {"a"};
  wrong.labels = {0};
  EXPECT_THROW(encode_mesh(*m, &wrong, with), std::runtime_error);
}

TEST(MeshIO, ObjPlyFbxRoundTripsKeepGeometry) {
  TempDir dir;
  auto m = load_mesh(kModels + "Collada/human.zae");
  for (const char* ext : {".obj", ".ply", ".fbx", ".stl"}) {
    const std::string out = dir.file(std::string("h") + ext);
    save(*m, out);
    auto back = load_mesh(out);
    EXPECT_EQ(back->triangles.size(), m->triangles.size()) << ext;
    EXPECT_LT(test::box_mismatch(m->positions, back->positions), 1e-3) << ext;
  }
}

TEST(MeshIO, ObjSeamsAreSplitAndUVsFollowGltf) {
  TempDir dir;
  // One quad, two triangles; vertex 1 has two UVs (a seam).
  const std::string obj = dir.write("q.obj",
                                    "v 0 0 0\nv 1 0 0\nv 1 1 0\nv 0 1 0\n"
                                    "vt 0 0\nvt 1 0\nvt 1 1\nvt 0 1\nvt 0.5 0.5\n"
                                    "f 1/1 2/2 3/3\nf 1/1 3/5 4/4\n");
  auto m = load_mesh(obj);
  EXPECT_EQ(m->triangles.size(), 2u);
  EXPECT_EQ(m->vertex_count(), 5u);  // vertex 3 split in two
  ASSERT_EQ(m->uvs.size(), 5u);
  EXPECT_FLOAT_EQ(m->uvs[0].y, 1.0f);  // OBJ v=0 is glTF v=1
}

TEST(MeshIO, AxisConversionMapsUpAndForward) {
  const glm::mat3 c = axis_conversion("+z", "-y");
  EXPECT_LT(glm::length(c * glm::vec3(0, 0, 1) - glm::vec3(0, 1, 0)), 1e-6f);
  EXPECT_LT(glm::length(c * glm::vec3(0, -1, 0) - glm::vec3(0, 0, 1)), 1e-6f);
  EXPECT_NEAR(glm::determinant(c), 1.0f, 1e-6f);  // a rotation: no mirror
  EXPECT_THROW(axis_conversion("+y", "-y"), std::invalid_argument);
  EXPECT_THROW(axis_conversion("up", "+z"), std::invalid_argument);
  // A Z-up file given its up alone meets forward's default, +z: what such files face is said.
  try {
    axis_conversion("+z", "+z");
    ADD_FAILURE();
  } catch (const std::invalid_argument& e) {
    EXPECT_STREQ(e.what(), "up '+z' and forward '+z' are parallel; a Z-up file faces along y, Blender's and 3ds Max's -y: give forward = \"-y\" (or \"+y\")");
  }

  TempDir dir;
  const std::string obj = dir.write("z.obj", "v 0 0 0\nv 1 0 0\nv 0 0 2\nf 1 2 3\n");
  auto m = load_mesh(obj, LoadOptions{"+z", "-y"});
  EXPECT_LT(glm::length(m->positions[2] - glm::vec3(0, 2, 0)), 1e-6f);
}

TEST(MeshIO, AMeshWrittenInTheAxesItWasReadInIsTheFileAgain) {
  // A TD's Z-up OBJ, or mrfixit facing +x: reshaped in canonical space, written back the way the
  // file had it, so that it drops into their scene where the original stood.
  TempDir dir;
  const auto as_filed = load_mesh(kModels + "IQM/mrfixit.iqm");  // the file's own coordinates
  const auto m = load_mesh(kModels + "IQM/mrfixit.iqm", LoadOptions{"+y", "+x"});
  for (const FileAxes& axes : {FileAxes{"+y", "+x"}, FileAxes{"+z", "-y"}}) {
    for (const char* ext : {".obj", ".ply", ".stl"}) {
      const std::string out = dir.file("fixit" + axes.up + axes.forward + ext);
      const EncodedMesh e = encode_mesh(*m, nullptr, out, axes);
      for (const auto& [name, bytes] : e.beside) std::ofstream(dir.file(name), std::ios::binary) << bytes;
      std::ofstream(out, std::ios::binary) << e.bytes;
      // Read with the same axes, it is the mesh that was written; with the defaults, in the
      // file's axes: for +y/+x, mrfixit.iqm's own.
      const auto back = load_mesh(out, axes);
      EXPECT_LT(test::box_mismatch(m->positions, back->positions), 1e-5) << out;
      if (axes.forward == "+x" && std::string(ext) == ".obj") {
        const auto raw = load_mesh(out);
        ASSERT_EQ(raw->triangles.size(), as_filed->triangles.size());
        double worst = 0;
        for (size_t i = 0; i < raw->triangles.size(); ++i)
          worst = std::max<double>(worst, glm::length(raw->positions[raw->triangles[i].x] - as_filed->positions[as_filed->triangles[i].x]));
        EXPECT_LT(worst, 1e-5) << out;
      }
    }
  }
  // glTF's axes are the specification's and FBX names its own: a turn is refused, naming the file.
  for (const char* f : {"x.glb", "x.gltf", "x.fbx"}) {
    try {
      encode_mesh(*m, nullptr, f, FileAxes{"+y", "+x"});
      ADD_FAILURE() << f;
    } catch (const std::runtime_error& e) {
      EXPECT_EQ(std::string(e.what()).rfind(std::string(f) + ": ", 0), 0u) << e.what();
    }
    EXPECT_NO_THROW(encode_mesh(*m, nullptr, f, FileAxes{}));
  }
  EXPECT_THROW(encode_mesh(*m, nullptr, "x.obj", FileAxes{"+z", "+z"}), std::invalid_argument);
}

TEST(MeshIO, BadFilesGiveClearErrorsNamingTheFile) {
  TempDir dir;
  auto expect_error = [](const std::string& path, const std::string& text) {
    try {
      load_mesh(path);
      ADD_FAILURE() << path << " loaded";
    } catch (const std::runtime_error& e) {
      const std::string msg = e.what();
      EXPECT_EQ(msg.rfind(path, 0), 0u) << msg;  // starts with the path
      EXPECT_NE(msg.find(text), std::string::npos) << msg;
    }
  };
  expect_error(dir.write("empty.obj", ""), "empty");
  expect_error(dir.file("missing.glb"), "no such file");
  expect_error(dir.write("junk.glb", "this is not a glb file at all"), "not a readable glTF");
  // A DCC's own scene, or what goes beside a mesh: what it is, and what to give instead (Assimp
  // had said only that it has no reader for it).
  expect_error(dir.write("hero.ma", "//Maya ASCII 2023 scene\n"), "hero.ma: a Maya scene, which only Maya reads: export the character from it as glTF (.glb), FBX or OBJ");
  expect_error(dir.write("hero.usdz", "PK"), "a USD stage, which Debian 12's Assimp does not read");
  expect_error(dir.write("hero.mtl", "newmtl skin\n"), "hero.mtl: an OBJ's material library, not a mesh: load the .obj that names it");
  // A tiny glTF: three vertices and one triangle, in a side buffer.
  auto tiny_gltf = [&](const std::string& name, float x0, uint16_t i2) {
    const float pos[9] = {x0, 0, 0, 1, 0, 0, 0, 1, 0};
    const uint16_t idx[3] = {0, 1, i2};
    std::string bin(reinterpret_cast<const char*>(pos), sizeof pos);
    bin += std::string(reinterpret_cast<const char*>(idx), sizeof idx) + std::string(2, '\0');
    std::ofstream(dir.file(name + ".bin"), std::ios::binary) << bin;
    return dir.write(name + ".gltf", R"({"asset":{"version":"2.0"},"buffers":[{"uri":")" + name + R"(.bin","byteLength":44}],
      "bufferViews":[{"buffer":0,"byteOffset":0,"byteLength":36},{"buffer":0,"byteOffset":36,"byteLength":6}],
      "accessors":[{"bufferView":0,"componentType":5126,"count":3,"type":"VEC3","min":[0,0,0],"max":[1,1,0]},
                   {"bufferView":1,"componentType":5123,"count":3,"type":"SCALAR"}],
      "meshes":[{"primitives":[{"attributes":{"POSITION":0},"indices":1}]}],"nodes":[{"mesh":0}],"scenes":[{"nodes":[0]}],"scene":0})");
  };
  EXPECT_NO_THROW(load_mesh(tiny_gltf("good", 0, 2)));
  expect_error(tiny_gltf("nan", std::nanf(""), 2), "non-finite");
  const std::string gltf = tiny_gltf("bad", 0, 7);
  expect_error(gltf, "index out of range");
  // A meshopt-compressed view of a mode the extension does not have names the view.
  auto meshopt = nlohmann::json::parse(test::read(tiny_gltf("meshopt", 0, 2)));
  meshopt["extensionsUsed"] = meshopt["extensionsRequired"] = {"EXT_meshopt_compression"};
  meshopt["bufferViews"][0]["extensions"]["EXT_meshopt_compression"] = {{"buffer", 0}, {"byteLength", 36}, {"byteStride", 12}, {"count", 3}, {"mode", "POINTS"}};
  expect_error(dir.write("meshopt.gltf", meshopt.dump()), "buffer view 0: its compressed data (EXT_meshopt_compression) has mode 'POINTS'");
  // A .blend from a Blender Assimp cannot read says which Blender wrote it, and what to do.
  expect_error(dir.write("new.blend", std::string("BLENDER-v402") + std::string(200, '\0')),
               "(it is from Blender 4.2; Assimp reads .blend files from Blender 2.79 and older: export .glb or .fbx from Blender instead)");
}

TEST(MeshIO, AnObjFacesWordsAfterAHashAreItsCornersAsOpenMeshReadsThem) {
  // `f 1 2 3 # 4` is a quad to OpenMesh, which reads on past the '#': scaffold's own reading of
  // the faces (their materials and normals) takes it so too, and the mesh has two triangles, each
  // in the material named.
  TempDir dir;
  dir.write("q.mtl", "newmtl red\nKd 1 0 0\n");
  const auto m = load_mesh(dir.write("q.obj", "mtllib q.mtl\nv 0 0 0\nv 1 0 0\nv 1 1 0\nv 0 1 0\nusemtl red\nf 1 2 3 # 4\n"));
  ASSERT_EQ(m->triangles.size(), 2u);
  ASSERT_EQ(m->triangle_materials.size(), 2u);
  ASSERT_EQ(m->materials.size(), 1u);
  EXPECT_EQ(m->triangle_materials[0], 0);
  EXPECT_EQ(m->triangle_materials[1], 0);
}

TEST(MeshIO, BrokenObjOffAndPlyFilesAreRefusedWithTheirLineNotCrashedOn) {
  // Each of these crashed OpenMesh's reader (heap corruption, a segfault) or hung it, before the
  // check in file_check.h; found by fuzzing LoadMesh and cut down to the lines that mattered.
  TempDir dir;
  auto expect_error = [&](const std::string& name, const std::string& text, const std::string& where) {
    const std::string path = dir.write(name, text);
    try {
      load_mesh(path);
      ADD_FAILURE() << name << " loaded";
    } catch (const std::runtime_error& e) {
      EXPECT_NE(std::string(e.what()).find(path + ":" + where), std::string::npos) << e.what();
    }
  };
  const std::string cube_v = "v 0 0 0\nv 1 0 0\nv 0 1 0\nv 1 1 0\n";
  expect_error("far.obj", "vn -1 0 0\nf 2//1 8//1 4//1\n", "2: face corner '2//1': vertex 2 is not in the file (it has 0 vertices)");
  expect_error("huge.obj", cube_v + "vn 0 0 1\nf 2//1 89999999999999999999//1 4//1\n", "6: face corner '89999999999999999999//1'");
  expect_error("dot.obj", cube_v + "vn 1 0 0\nf .27//1 3//1 4//1\n", "6: face corner '.27//1': '.27' is not an index");
  expect_error("back.obj", "v 0 0 0\nf -1 -2 -3\nv 1 0 0\nv 0 1 0\n", "2: face corner '-2': vertex -2 is not in the file (it has 1 vertex by then)");
  // OpenMesh reads on past a '#' in a face (the corner '#1//1' as vertex 0: heap corruption), so
  // the check does too.
  expect_error("hash.obj", cube_v + "vn 0 0 1\nf #1//1 2//1 3//1\n", "6: face corner '#1//1': '#1' is not an index");
  expect_error("short.obj", cube_v + "v 1 2\nf 1 2 3\n", "5: a vertex ('v') needs three numbers");
  // Assimp's UTF-16 OBJ, which OpenMesh reads as no faces: said what it is.
  const std::string utf16 = kModels + "OBJ/box_UTF16BE.obj";
  EXPECT_EQ(test::error_of([&] { load_mesh(utf16); }), utf16 + ": the file is UTF-16 text; save it as UTF-8 or ASCII");
  expect_error("inf.obj", "v 0 0 0\nv 1e3081.0 0 0\nv 0 1 0\nf 1 2 3\n", "2: a vertex ('v'): '1e3081.0' is not a finite number");
  expect_error("more.obj", "v 0 0 0\nv 1 0 0\nv 0 1.5+e2 0\nf 1 2 3\n", "3: a vertex ('v'): '1.5+e2' is not a finite number");
  // Finite as a double, infinite as the float a mesh holds: OpenMesh left the face out, and the
  // file was said to hold no faces.
  expect_error("far.obj", "v 0 0 0\nv 1 0 0\nv 1e39 1 0\nf 1 2 3\n", "3: a vertex ('v'): '1e39' is not a finite number (within a float's range");
  expect_error("cut.off", "OFF\n8\n", "2: expected the vertex and face counts");
  expect_error("few.off", "OFF\n4 1 0\n0 0 0\n1 0 0\n", "4: the file ends after 2 of its 4 vertices");
  expect_error("index.off", "OFF\n3 1 0\n0 0 0\n1 0 0\n0 1 0\n3 0 1 7\n", "6: face index '7' is not a vertex (the file has 3)");
  const std::string ply_head = "ply\nformat ascii 1.0\nelement vertex 3\nproperty float x\nproperty float y\nproperty float z\n";
  expect_error("type.ply", "ply\nformat ascii 1.0\nelement vertex 3\nproperty Float x\nend_header\n", "4: unknown property type 'Float'");
  expect_error("claims.ply", ply_head + "element face 99999999\nproperty list uchar int vertex_indices\nend_header\n0 0 0\n",
               "7: element 'face' claims 99999999 items");
  // With its property misspelled, OpenMesh took minutes over its empty items (found by fuzzing).
  expect_error("misspelled.ply", ply_head + "element face 24444444444\nprkperty list uchar int vertex_indices\nend_header\n0 0 0\n",
               "7: element 'face' claims 24444444444 items but has no property line to say what they hold (is a 'property' misspelled?)");
  expect_error("face.ply", ply_head + "element face 1\nproperty list uchar int vertex_indices\nend_header\n0 0 0\n1 0 0\n0 1 0\n3 0 1 5\n",
               "13: face 0: '5' is not a vertex (the file has 3)");
  std::string binary = "ply\nformat binary_little_endian 1.0\nelement vertex 3\nproperty float x\nproperty float y\nproperty float z\n"
                       "element face 1\nproperty list uchar int vertex_indices\nend_header\n";
  const float xyz[9] = {0, 0, 0, 1, 0, 0, 0, 1, 0};
  binary.append(reinterpret_cast<const char*>(xyz), sizeof xyz);
  const std::string good = binary + std::string("\x03\x00\x00\x00\x00\x01\x00\x00\x00\x02\x00\x00\x00", 13);
  expect_error("cut.ply", good.substr(0, good.size() - 2), "7: the file ends in element 'face', item 1 of 1");
  expect_error("far.ply", binary + std::string("\x03\x00\x00\x00\x00\x01\x00\x00\x00\x09\x00\x00\x00", 13), "7: face 0 names vertex 9; the file has 3");
  // What OpenMesh reads is still read: negative indices, v/vt/vn corners, a number a stream reads
  // the start of (in its last place), comments, a texture coordinate the file lacks (passed over),
  // a header line PLY does not define.
  EXPECT_EQ(load_mesh(dir.write("ok.obj", cube_v + "vt 0 0\nvn 0 0 1\nf -4/1/1 -3/7/1 -2/1/1 # one\nv 0 1 3.1+e2\nf 2 1 5\n"))->triangles.size(), 2u);
  EXPECT_EQ(load_mesh(dir.write("ok.off", "OFF\n\n3 1 0\n0 0 0\n1 0 0\n0 1 0\n3 0 1 2 # one\n"))->triangles.size(), 1u);
  expect_error("comment.off", "OFF\n# a corner\n3 1 0\n0 0 0\n1 0 0\n0 1 0\n3 0 1 2\n", "2: a comment line in an OFF file is not read");
  expect_error("one.off", "OFF 3 1 0\n0 0 0\n1 0 0\n0 1 0\n3 0 1 2\n", "1: put the vertex and face counts on the line after OFF");
  EXPECT_EQ(load_mesh(dir.write("ok.ply", good))->triangles.size(), 1u);
  std::string blender = good;
  blender.insert(blender.find("element"), "Created by Blender3D 247\n");
  EXPECT_EQ(load_mesh(dir.write("blender.ply", blender))->triangles.size(), 1u);
}

TEST(MeshIO, SeveralAssimpFormatsLoad) {
  for (const char* f : {"BLEND/HUMAN.blend", "IQM/mrfixit.iqm", "MD2/sydney.md2", "OBJ/spider.obj"}) {
    auto m = load_mesh(kModels + f);
    EXPECT_GT(m->vertex_count(), 100u) << f;
    EXPECT_EQ(m->normals.size(), m->vertex_count()) << f;
  }
}

}  // namespace
}  // namespace scaffold

