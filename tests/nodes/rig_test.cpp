// scaffold — tests. SPDX-License-Identifier: MIT
// A rigged character reshaped by a deformer keeps a rig that fits it: the joints move with the
// surface around them, and the reshaped mesh and its rig come back from the .glb as they went in.
// Its blend shapes go with it too.
#include <gtest/gtest.h>

#include <algorithm>
#include <fstream>
#include <limits>
#include <map>
#include <tuple>

#include "nodes/deform/morphs.h"
#include "nodes/deform/rig.h"
#include "nodes/mesh/mesh_io.h"
#include "test_util.h"

namespace scaffold {
namespace {

const std::string kBcn = "/usr/share/assimp/models/X/BCN_Epileptic.X";

int joint(const Skin& s, const std::string& name) {
  for (size_t j = 0; j < s.joint_count(); ++j)
    if (s.joint_names[j] == name) return static_cast<int>(j);
  ADD_FAILURE() << "no joint " << name;
  return 0;
}

glm::vec3 place(const Skin& s, int j) { return glm::vec3(s.rest_world[j][3]); }

TEST(Rig, AnAnimationPlaysOnAScaledCharacterScaled) {
  // BCN_Epileptic's animation on the character drawn half as large again and moved: at every
  // moment the reshaped character's pose is the original's, scaled and moved alike (its bones
  // keep their new lengths, its travel is scaled with its height).
  const auto original = load_mesh(kBcn);
  ASSERT_EQ(original->animations.size(), 1u);
  const glm::vec3 shift(0.2f, -0.1f, 0.3f);
  Mesh reshaped = *original;
  for (auto& p : reshaped.positions) p = 1.5f * p + shift;
  deform::follow_with_skin(*original, reshaped);
  for (float time : {0.0f, 0.8f, 1.65f, 3.3f}) {
    const auto before = deform::skinned(*original, deform::pose_at(*original->skin, original->animations[0], time));
    const auto after = deform::skinned(reshaped, deform::pose_at(*reshaped.skin, reshaped.animations[0], time));
    for (size_t v = 0; v < before.size(); ++v) ASSERT_LT(glm::length(after[v] - (1.5f * before[v] + shift)), 2e-4f) << time << " s, vertex " << v;
  }
  // Untouched, it is the same animation, key for key.
  Mesh same = *original;
  deform::follow_with_skin(*original, same);
  ASSERT_EQ(same.animations.size(), 1u);
  for (size_t k = 0; k < original->animations[0].tracks.size(); ++k) {
    const JointTrack &a = original->animations[0].tracks[k], &b = same.animations[0].tracks[k];
    EXPECT_EQ(b.rotations, a.rotations);
    for (size_t i = 0; i < a.translations.size(); ++i) ASSERT_LT(glm::length(b.translations[i] - a.translations[i]), 1e-5f);
  }
}

// Every vertex in one part, for finish_deformation's check.
Parts one_part(const Mesh& m) {
  Parts p;
  p.names = {"body"};
  p.labels.assign(m.vertex_count(), 0);
  return p;
}

// human.zae with a blend shape on its head: its face's vertices lifted, each by its own amount.
Mesh with_brow_shape() {
  Mesh m = *load_mesh("/usr/share/assimp/models/Collada/human.zae");
  MorphTarget brow{"brow_up", std::vector<glm::vec3>(m.vertex_count(), glm::vec3(0)), {}, 0.0f};
  for (size_t v = 0; v < m.vertex_count(); ++v)
    if (m.positions[v].y > 1.6f && m.positions[v].z > 0.05f) brow.positions[v] = glm::vec3(0.001f * static_cast<float>(v % 3), 0.01f, 0.002f);
  brow.normals.assign(m.vertex_count(), glm::vec3(0));
  m.morphs.push_back(std::move(brow));
  return m;
}

TEST(Morphs, AnAffineReshapeMovesEveryBlendShapeAsItMovesTheMesh) {
  const Mesh original = with_brow_shape();
  const float c = std::cos(0.5236f), s = std::sin(0.5236f);
  const glm::mat3 map = glm::mat3(c, 0, -s, 0, 1, 0, s, 0, c) * glm::mat3(glm::vec3(1.3f, 0, 0), glm::vec3(0, 0.8f, 0), glm::vec3(0, 0, 1.1f));
  Mesh reshaped = original;
  for (auto& p : reshaped.positions) p = map * p + glm::vec3(0.2f, -0.1f, 0.3f);
  deform::finish_deformation(original, one_part(original), reshaped);
  const auto& before = original.morphs[0].positions;
  const auto& after = reshaped.morphs[0].positions;
  size_t moved = 0;
  for (size_t v = 0; v < before.size(); ++v) {
    const glm::vec3 want = map * before[v];
    ASSERT_LT(glm::length(after[v] - want), 1e-6f + 1e-4f * glm::length(want)) << "vertex " << v;
    moved += before[v] != glm::vec3(0);
  }
  EXPECT_GE(moved, 50u);
  // The normal offsets are the reshaped face's, lifted against not.
  Mesh lifted = reshaped;
  for (size_t v = 0; v < lifted.vertex_count(); ++v) lifted.positions[v] += after[v];
  compute_normals(lifted, normal_classes(original));
  for (size_t v = 0; v < lifted.vertex_count(); ++v)
    ASSERT_LT(glm::length(reshaped.normals[v] + reshaped.morphs[0].normals[v] - lifted.normals[v]), 1e-5f) << "vertex " << v;
}

// The copies of each vertex at one place: runs of vertices sharing a position.
std::vector<std::vector<uint32_t>> copies(const Mesh& m) {
  std::map<std::tuple<float, float, float>, std::vector<uint32_t>> at;
  for (uint32_t v = 0; v < m.vertex_count(); ++v) at[{m.positions[v].x, m.positions[v].y, m.positions[v].z}].push_back(v);
  std::vector<std::vector<uint32_t>> out;
  for (auto& [p, vs] : at)
    if (vs.size() > 1) out.push_back(vs);
  return out;
}

TEST(Normals, AReshapedSurfaceStaysSmoothAcrossItsSeams) {
  // human.zae's vertices are split where its UVs and materials are (1,132 places), each copy with
  // the same normal: shaded smooth across. Bent and stretched, its copies still share one normal,
  // the surface's around them, where each copy's own triangles alone put them up to 160 degrees
  // apart, and an engine showed every UV seam as a crease.
  const auto original = load_mesh("/usr/share/assimp/models/Collada/human.zae");
  const auto seams = copies(*original);
  ASSERT_GT(seams.size(), 1000u);
  Mesh bent = *original;
  for (auto& p : bent.positions) p = glm::vec3(p.x * (1 + 0.4f * p.y), p.y + 0.3f * p.x * p.x, p.z * (1.5f - 0.3f * p.y));
  deform::finish_deformation(*original, one_part(*original), bent);
  Mesh apart = bent;
  compute_normals(apart);
  float worst = 1, worst_apart = 1;
  for (const auto& vs : seams)
    for (uint32_t v : vs) {
      worst = std::min(worst, glm::dot(bent.normals[v], bent.normals[vs[0]]));
      worst_apart = std::min(worst_apart, glm::dot(apart.normals[v], apart.normals[vs[0]]));
    }
  EXPECT_GT(worst, 0.99999f);
  EXPECT_LT(worst_apart, std::cos(glm::radians(20.0f)));  // what the copies' own triangles give
}

TEST(Normals, AReshapedHardEdgeStaysHard) {
  // A box with a copy of each corner per face, each with its face's normal (a hard-surface prop):
  // sheared, each copy takes its own face's new normal.
  Mesh box;
  const glm::vec3 n[6] = {{1, 0, 0}, {-1, 0, 0}, {0, 1, 0}, {0, -1, 0}, {0, 0, 1}, {0, 0, -1}};
  for (const glm::vec3& f : n) {
    const glm::vec3 u = glm::abs(f.x) > 0 ? glm::vec3(0, 1, 0) : glm::vec3(1, 0, 0), w = glm::cross(f, u);
    const uint32_t base = static_cast<uint32_t>(box.positions.size());
    for (glm::vec2 c : {glm::vec2(-1, -1), glm::vec2(1, -1), glm::vec2(1, 1), glm::vec2(-1, 1)})
      box.positions.push_back(f + c.x * u + c.y * w), box.normals.push_back(f);
    box.triangles.emplace_back(base, base + 1, base + 2);
    box.triangles.emplace_back(base, base + 2, base + 3);
  }
  Mesh sheared = box;
  for (auto& p : sheared.positions) p = glm::vec3(p.x + 0.5f * p.y, p.y, p.z);
  deform::finish_deformation(box, one_part(box), sheared);
  for (const auto& t : sheared.triangles) {
    const glm::vec3 face = glm::normalize(glm::cross(sheared.positions[t.y] - sheared.positions[t.x], sheared.positions[t.z] - sheared.positions[t.x]));
    for (uint32_t v : {t.x, t.y, t.z}) EXPECT_GT(glm::dot(sheared.normals[v], face), 0.99999f) << "vertex " << v;
  }
}

TEST(Morphs, AnUntouchedMeshKeepsItsBlendShapes) {
  const Mesh original = with_brow_shape();
  Mesh same = original;
  deform::finish_deformation(original, one_part(original), same);
  for (size_t v = 0; v < original.vertex_count(); ++v)
    ASSERT_LT(glm::length(same.morphs[0].positions[v] - original.morphs[0].positions[v]), 1e-6f) << "vertex " << v;
}

TEST(Morphs, AVertexTakenToNoFinitePlaceIsAnErrorNamingItsPart) {
  // A target vector out of all proportion (LoadVectors with a width of 1e300) sent the head's
  // vertices to infinity, and SaveMesh wrote a .glb of NaN that no reader takes.
  const Mesh original = with_brow_shape();
  Parts parts;
  parts.names = {"body", "head"};
  parts.labels.assign(original.vertex_count(), 0);
  Mesh lost = original;
  for (size_t v = 0; v < original.vertex_count(); ++v)
    if (original.positions[v].y > 1.5f) parts.labels[v] = 1, lost.positions[v].x = std::numeric_limits<float>::infinity();
  const auto body = std::find(parts.labels.begin(), parts.labels.end(), 0) - parts.labels.begin();
  lost.positions[body].y = std::numeric_limits<float>::quiet_NaN();  // and one vertex of the body
  try {
    deform::finish_deformation(original, parts, lost);
    ADD_FAILURE();
  } catch (const std::runtime_error& e) {
    EXPECT_NE(std::string(e.what()).find("part(s) 'body' (1 vertex), 'head' (4367 vertices)"), std::string::npos) << e.what();
  }
}

TEST(Rig, AnAffineReshapeMovesEveryJointAsItMovesTheMesh) {
  const auto original = load_mesh(kBcn);
  ASSERT_TRUE(original->skin);
  // Turned 30 degrees about y, stretched unevenly, moved.
  const float c = std::cos(0.5236f), s = std::sin(0.5236f);
  const glm::mat3 turn(c, 0, -s, 0, 1, 0, s, 0, c);
  const glm::mat3 map = turn * glm::mat3(glm::vec3(1.3f, 0, 0), glm::vec3(0, 0.8f, 0), glm::vec3(0, 0, 1.1f));
  const glm::vec3 shift(0.2f, -0.1f, 0.3f);
  Mesh reshaped = *original;
  for (auto& p : reshaped.positions) p = map * p + shift;
  deform::follow_with_skin(*original, reshaped);
  const Skin& before = *original->skin;
  const Skin& after = *reshaped.skin;
  for (size_t j = 0; j < before.joint_count(); ++j) {
    const glm::vec3 want = map * place(before, j) + shift;
    EXPECT_LT(glm::length(place(after, j) - want), 1e-4f) << before.joint_names[j];
    // Its frame turned as the mesh turned (the stretch is not a turn).
    const glm::mat3 frame = turn * glm::mat3(before.rest_world[j]);
    for (int k = 0; k < 3; ++k) EXPECT_LT(glm::length(glm::mat3(after.rest_world[j])[k] - frame[k]), 1e-4f) << before.joint_names[j];
  }
}

TEST(Rig, LegsDrawnLongerTakeTheirKneesAndAnklesAlongAndLeaveTheArms) {
  // BCN_Epileptic.X with everything below the hips 40% longer: each knee and ankle goes where the
  // longer leg puts it (the surface around them all moved by one map), the elbows stay.
  const auto original = load_mesh(kBcn);
  const Skin& rig = *original->skin;
  const float hip = place(rig, joint(rig, "B_Hip_Left")).y;
  auto longer = [&](glm::vec3 p) {
    if (p.y < hip) p.y = hip - (hip - p.y) * 1.4f;
    return p;
  };
  Mesh reshaped = *original;
  for (auto& p : reshaped.positions) p = longer(p);
  deform::follow_with_skin(*original, reshaped);
  for (const char* name : {"B_Knee_Left", "B_Knee_Right", "B_Ankle_Left", "B_Ankle_Right"}) {
    const int j = joint(rig, name);
    EXPECT_LT(glm::length(place(*reshaped.skin, j) - longer(place(rig, j))), 1e-3f) << name;
    EXPECT_GT(glm::length(place(*reshaped.skin, j) - place(rig, j)), 0.1f) << name << " moved";
  }
  for (const char* name : {"B_ForeArm_Left", "B_ForeArm_Right", "B_Neck"}) {
    const int j = joint(rig, name);
    EXPECT_LT(glm::length(place(*reshaped.skin, j) - place(rig, j)), 1e-4f) << name;
  }
  // A mesh without a skin is left alone.
  Mesh bare = reshaped;
  bare.skin.reset();
  deform::follow_with_skin(*original, bare);
  EXPECT_FALSE(bare.skin);
}

// `m` half as wide again at its top and 1.2 times as tall: a reshape that is one linear map in
// height, so that the fit around every joint has it exactly.
Mesh widened_and_taller(const Mesh& m) {
  Mesh out = m;
  for (auto& p : out.positions) p = glm::vec3(p.x * (1 + 0.5f * std::max(0.0f, p.y)), p.y * 1.2f, p.z);
  return out;
}

TEST(Rig, AReshapedRiggedMeshAndItsRigComeBackFromTheGlb) {
  // The .glb a TD takes into an engine: its bind pose is the reshaped mesh (the loader places a
  // skinned mesh where its rig puts it at rest, so a rig that did not fit would move it).
  test::TempDir dir;
  const auto original = load_mesh(kBcn);
  Mesh reshaped = widened_and_taller(*original);
  deform::follow_with_skin(*original, reshaped);
  const std::string path = dir.file("reshaped.glb");
  std::ofstream(path, std::ios::binary) << encode_mesh(reshaped, nullptr, path).bytes;
  const auto back = load_mesh(path);
  ASSERT_TRUE(back->skin);
  ASSERT_EQ(back->vertex_count(), reshaped.vertex_count());
  float worst = 0;
  for (size_t v = 0; v < back->vertex_count(); ++v) worst = std::max(worst, glm::length(back->positions[v] - reshaped.positions[v]));
  EXPECT_LT(worst, 1e-4f);
  // In the file, each joint is where the reshape took it: 1.2 times as high (the height map is one
  // linear map everywhere, so the fit around every joint has it exactly).
  for (size_t j = 0; j < reshaped.skin->joint_count(); ++j) {
    EXPECT_LT(glm::length(place(*back->skin, j) - place(*reshaped.skin, j)), 1e-4f) << reshaped.skin->joint_names[j];
    EXPECT_NEAR(place(*back->skin, j).y, 1.2f * place(*original->skin, j).y, 1e-4f) << reshaped.skin->joint_names[j];
  }
}

TEST(Rig, ARiggedCharactersAnimationComesBackFromTheFbx) {
  // An engine takes the character as FBX: its animation goes too, each joint keyed where it was
  // (checked in Blender 3.4 as well, against the .glb: every bone within 0.01 mm at 0.5, 1.2 and
  // 2 s), reshaped or not.
  test::TempDir dir;
  const auto original = load_mesh(kBcn);
  Mesh reshaped = widened_and_taller(*original);
  deform::finish_deformation(*original, one_part(*original), reshaped);
  // Keys held until the next (glTF's STEP), which an FBX curve interpolates: held still between them.
  Mesh held = *original;
  for (auto& t : held.animations[0].tracks) t.step = true;
  for (const Mesh* m : {original.get(), &reshaped, &held}) {
    const std::string path = dir.file("bcn.fbx");
    std::ofstream(path, std::ios::binary) << encode_mesh(*m, nullptr, path).bytes;
    const auto back = load_mesh(path);
    ASSERT_TRUE(back->skin);
    ASSERT_EQ(back->animations.size(), m->animations.size());
    EXPECT_EQ(back->animations[0].name, m->animations[0].name);
    // (Assimp's reader leaves out the tracks of joints their keys hold still; each joint's place
    // at every moment is what counts.)
    std::map<std::string, size_t> joint;
    for (size_t j = 0; j < back->skin->joint_count(); ++j) joint[back->skin->joint_names[j]] = j;
    for (float time : {0.0f, 0.5f, 0.52f, 1.2f, 2.0f, 3.1f}) {
      const auto want = deform::pose_at(*m->skin, m->animations[0], time), got = deform::pose_at(*back->skin, back->animations[0], time);
      for (size_t j = 0; j < m->skin->joint_count(); ++j) {
        const std::string& name = m->skin->joint_names[j];
        ASSERT_TRUE(joint.count(name)) << name;
        EXPECT_LT(glm::length(glm::vec3(got[joint[name]][3]) - glm::vec3(want[j][3])), 1e-4f) << name << " at " << time << " s";
      }
    }
  }
}

}  // namespace
}  // namespace scaffold
