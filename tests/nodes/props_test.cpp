// scaffold — tests. SPDX-License-Identifier: MIT
// Props: a piece a part holds (COB/dwarf.cob's axe), cut from the body, given to the part that
// holds it, and moved rigidly by the deformers.
#include <gtest/gtest.h>

#include <cmath>

#include "graph/atomic_file.h"
#include "nodes/deform/props.h"
#include "nodes/deform/st_warp.h"
#include "nodes/deform/skin_baseline.h"
#include "nodes/mesh/embed.h"
#include "nodes/mesh/heat.h"
#include "nodes/mesh/mesh_io.h"
#include "nodes/mesh/props.h"
#include "nodes/mesh/segment.h"
#include "tests/bench/bench_meshes.h"
#include "test_util.h"

namespace scaffold {
namespace {

using test::error_of;

const std::string kDwarf = "/usr/share/assimp/models/COB/dwarf.cob";
const std::string kAxe = "#mat_1_0";  // what Assimp names the axe's material in that file

std::shared_ptr<Mesh> dwarf() { return load_mesh(kDwarf, {"+z", "+y"}); }

// The automatic embedding and bone heat, as Segment runs them.
Parts embed_and_heat(const Mesh& mesh, std::vector<std::string>& warnings) {
  const anatomy::Anatomy an = anatomy::load_anatomy(std::string(SCAFFOLD_SOURCE_DIR) + "/nodes/anatomy/humanoid16.anatomy");
  return segment_by_heat(mesh, an, embed_skeleton(mesh, an, warnings), warnings);
}

int part_index(const Parts& parts, const std::string& name) {
  return static_cast<int>(std::find(parts.names.begin(), parts.names.end(), name) - parts.names.begin());
}

TEST(Props, TheDwarfsAxeIsCutFromHisBodyAndGoesToHisLeftHand) {
  const auto mesh = dwarf();
  std::vector<std::string> warnings;
  const Parts parts = segment_around_props(*mesh, {kAxe}, warnings, [&](const Mesh& body) { return embed_and_heat(body, warnings); });
  ASSERT_EQ(parts.props.size(), 1u);  // the blade and the handle, modelled apart, are one axe
  EXPECT_EQ(parts.props[0].name, kAxe);
  EXPECT_EQ(parts.props[0].part, part_index(parts, "hand_l"));
  EXPECT_FALSE(parts.props[0].grip.empty());
  // Its vertices are those of the axe's triangles, labelled with the hand; the rest is the body,
  // cut as the mesh without the axe is.
  const std::vector<uint16_t> on_axe = prop_vertices(*mesh, {kAxe});
  std::vector<uint32_t> kept;
  const Mesh body = without_props(*mesh, on_axe, kept);
  std::vector<std::string> body_warnings;
  const Parts alone = embed_and_heat(body, body_warnings);
  ASSERT_EQ(parts.prop_of.size(), mesh->vertex_count());
  size_t axe = 0;
  for (size_t v = 0; v < mesh->vertex_count(); ++v) {
    EXPECT_EQ(parts.on_prop(v), on_axe[v] != 0) << v;
    if (!parts.on_prop(v)) continue;
    ++axe;
    EXPECT_EQ(parts.labels[v], parts.props[0].part);
  }
  EXPECT_EQ(axe, mesh->vertex_count() - body.vertex_count());
  EXPECT_GT(axe, 200u);
  for (size_t k = 0; k < kept.size(); ++k) ASSERT_EQ(parts.labels[kept[k]], alone.labels[k]) << k;
  for (uint32_t v : parts.props[0].grip) EXPECT_FALSE(parts.on_prop(v));
  // The hands' outlines are the body's: the axe widens none.
  const shape::Outlines with = part_hulls(*mesh, parts, 64), without = part_hulls(body, alone, 64);
  for (size_t p = 0; p < parts.names.size(); ++p) EXPECT_EQ(with.items[p].points, without.items[p].points) << parts.names[p];
}

TEST(Props, ANameTheMeshHasNoneOfIsAnErrorListingItsMaterialsAndMeshes) {
  const auto mesh = dwarf();
  EXPECT_EQ(error_of([&] { prop_vertices(*mesh, {"axe"}); }),
            kDwarf + ": props: no material or mesh is named 'axe'; its materials are '#mat_1_0' (232 triangles), '#mat_2_1' (1664 triangles); "
                     "its meshes are 'test2Mesh_0' (1896 triangles)");
  EXPECT_EQ(error_of([&] { prop_vertices(*mesh, {"#mat_1_0", "#mat_2_1"}); }),
            kDwarf + ": props: the materials and meshes given cover the whole mesh, leaving no body");
}

// A game character often has one material for everything, its texture an atlas: a prop is then
// named by its mesh, as the file's nodes name them (BCN_Epileptic.X: 'Torso', 'Head', 'Legs').
TEST(Props, AreChosenByTheirMeshsNameToo) {
  const auto mesh = load_mesh("/usr/share/assimp/models/X/BCN_Epileptic.X");
  ASSERT_EQ(mesh->component_names, (std::vector<std::string>{"Torso", "Head", "Legs"}));
  const std::vector<uint16_t> head = prop_vertices(*mesh, {"Head"});
  size_t chosen = 0, of_head = 0;
  for (size_t v = 0; v < mesh->vertex_count(); ++v) {
    chosen += head[v] == 1;
    of_head += mesh->components[v] == 1;
    if (head[v]) {
      EXPECT_EQ(mesh->components[v], 1u) << v;
    }
  }
  EXPECT_EQ(chosen, of_head);
  EXPECT_GT(chosen, 500u);
  EXPECT_NE(error_of([&] { prop_vertices(*mesh, {"Hed"}); }).find("its meshes are 'Torso' ("), std::string::npos);
  // The head is a part, not a prop: cut away, it leaves the part nothing, which Segment refuses.
  const anatomy::Anatomy an = anatomy::load_anatomy(std::string(SCAFFOLD_SOURCE_DIR) + "/nodes/anatomy/humanoid16.anatomy");
  std::vector<std::string> warnings;
  EXPECT_EQ(error_of([&] {
              segment_around_props(*mesh, {"Head"}, warnings, [&](const Mesh& body) { return segment_from_skin(body, an, warnings); });
            }),
            "/usr/share/assimp/models/X/BCN_Epileptic.X: props: with 'Head' cut away, part 'head' has no vertices left: a body part "
            "cannot be a prop");
}

TEST(Props, AreChosenByAnObjsObjectNames) {
  // An OBJ from Blender names its objects (`o Sword`): a prop is chosen by that name as by an FBX's.
  // A body with a box held beside its hand, each its own object.
  test::TempDir dir;
  const std::string obj = dir.write("hero.obj", "o Body\nv 0 0 0\nv 1 0 0\nv 0 2 0\nv 1 2 0\nf 1 2 4 3\n"
                                                "o Sword\nv 1.2 1 0\nv 1.3 1 0\nv 1.2 1.5 0\nf 5 6 7\n");
  const auto mesh = load_mesh(obj);
  ASSERT_EQ(mesh->component_names, (std::vector<std::string>{"", "Body", "Sword"}));
  const std::vector<uint16_t> sword = prop_vertices(*mesh, {"Sword"});
  for (size_t v = 0; v < mesh->vertex_count(); ++v) EXPECT_EQ(sword[v], mesh->positions[v].x > 1.1f ? 1 : 0) << v;
  EXPECT_NE(error_of([&] { prop_vertices(*mesh, {"Swrd"}); }).find("its meshes are 'Body' (2 triangles), 'Sword' (1 triangle)"),
            std::string::npos)
      << error_of([&] { prop_vertices(*mesh, {"Swrd"}); });
}

// A motion of the body in the front view: turned by `angle` about z, moved by `by`.
glm::vec3 moved(glm::vec3 p, double angle, glm::vec3 by) {
  const double c = std::cos(angle), s = std::sin(angle);
  return glm::vec3(float(c * p.x - s * p.y), float(s * p.x + c * p.y), p.z) + by;
}

TEST(Props, FollowTheirPartRigidly) {
  const auto mesh = dwarf();
  std::vector<std::string> warnings;
  const Parts parts = segment_around_props(*mesh, {kAxe}, warnings, [&](const Mesh& body) { return embed_and_heat(body, warnings); });
  // The whole body turned and moved: the axe goes exactly with it.
  std::vector<glm::vec3> deformed(mesh->vertex_count(), glm::vec3(0));
  for (size_t v = 0; v < deformed.size(); ++v)
    if (!parts.on_prop(v)) deformed[v] = moved(mesh->positions[v], 0.3, {2, -1, 0.5f});
  deform::place_props(*mesh, parts, deformed);
  for (size_t v = 0; v < deformed.size(); ++v) {
    const glm::vec3 want = moved(mesh->positions[v], 0.3, {2, -1, 0.5f});
    ASSERT_LT(glm::length(deformed[v] - want), 1e-3f) << v;
  }
  // The body stretched across and lengthened: the axe keeps its shape, and its grip on the hand.
  for (size_t v = 0; v < deformed.size(); ++v) {
    const glm::vec3 p = mesh->positions[v];
    deformed[v] = parts.on_prop(v) ? glm::vec3(0) : glm::vec3(1.4f * p.x, 1.1f * p.y + 0.02f * p.x * p.x, p.z);
  }
  deform::place_props(*mesh, parts, deformed);
  std::vector<uint32_t> axe;
  for (uint32_t v = 0; v < deformed.size(); ++v)
    if (parts.on_prop(v)) axe.push_back(v);
  for (size_t k = 1; k < axe.size(); k += 7)
    for (size_t j = 0; j < k; j += 5)
      ASSERT_NEAR(glm::length(deformed[axe[k]] - deformed[axe[j]]), glm::length(mesh->positions[axe[k]] - mesh->positions[axe[j]]), 1e-3);
  glm::dvec3 rest(0), now(0);
  const auto& grip = parts.props[0].grip;
  for (uint32_t v : grip) rest += glm::dvec3(mesh->positions[v]), now += glm::dvec3(deformed[v]);
  rest /= double(grip.size()), now /= double(grip.size());
  // The grip's middle is where it was on the axe: the same offset from the axe's first vertex,
  // turned with it.
  const glm::dvec3 before = glm::dvec3(mesh->positions[axe[0]]) - rest, after = glm::dvec3(deformed[axe[0]]) - now;
  EXPECT_NEAR(glm::length(after), glm::length(before), 1e-3);
  EXPECT_NEAR(after.z, before.z, 1e-3);
}

// The skinning baseline too, as StWarp and FFD (graphs/props.graph, tested end to end): the body
// reshaped, the axe rigid.
TEST(Props, TheSkinningBaselineCarriesThemRigidly) {
  const auto mesh = dwarf();
  std::vector<std::string> warnings;
  const Parts parts = segment_around_props(*mesh, {kAxe}, warnings, [&](const Mesh& body) { return embed_and_heat(body, warnings); });
  const shape::ShapeVectors source = bench::part_vectors(*mesh, parts);
  shape::ShapeVectors target = source;
  for (auto& [name, v] : target.items) v.width *= 1.3, v.rotation += name.find("_l") != std::string::npos ? 0.2 : 0.0;
  const std::vector<glm::vec3> out = deform::skin_baseline(*mesh, parts, source, target);
  float body = 0, worst = 0;
  size_t first = 0;
  while (!parts.on_prop(first)) ++first;
  for (size_t v = 0; v < out.size(); ++v) {
    if (!parts.on_prop(v)) {
      body = std::max(body, glm::length(out[v] - mesh->positions[v]));
      continue;
    }
    worst = std::max(worst, std::abs(glm::length(out[v] - out[first]) - glm::length(mesh->positions[v] - mesh->positions[first])));
  }
  EXPECT_GT(body, 1.0f);
  EXPECT_LT(worst, 1e-3f);
}

// StWarp keeps the props with its binding, which a sketch edit reads back from the cache; with
// the targets its sources, nothing moves, the axe included.
TEST(Props, StWarpsBindingKeepsThem) {
  const auto mesh = dwarf();
  std::vector<std::string> warnings;
  const Parts parts = segment_around_props(*mesh, {kAxe}, warnings, [&](const Mesh& body) { return embed_and_heat(body, warnings); });
  const shape::ShapeVectors source = bench::part_vectors(*mesh, parts);
  const std::string zones_path = std::string(SCAFFOLD_SOURCE_DIR) + "/nodes/anatomy/humanoid16.zones";
  const deform::Zones zones = deform::parse_zones(graph::read_file(zones_path), zones_path, parts.names);
  const auto bound = test::through_cache(deform::bind_st_warp(*mesh, parts, source, zones, {}));
  EXPECT_EQ(bound->props, parts.props);
  EXPECT_EQ(bound->prop_of, parts.prop_of);
  const std::vector<glm::vec3> out = deform::apply_st_warp(*mesh, *bound, source, zones, {});
  for (size_t v = 0; v < out.size(); ++v) ASSERT_LT(glm::length(out[v] - mesh->positions[v]), 1e-4f) << v << (parts.on_prop(v) ? " (axe)" : "");
}

TEST(Props, SurviveTheCacheAndACorruptOneIsRefused) {
  const auto mesh = dwarf();
  std::vector<std::string> warnings;
  const Parts parts = segment_around_props(*mesh, {kAxe}, warnings, [&](const Mesh& body) { return embed_and_heat(body, warnings); });
  const auto back = test::through_cache(parts);
  EXPECT_EQ(back->props, parts.props);
  EXPECT_EQ(back->prop_of, parts.prop_of);
  EXPECT_EQ(back->labels, parts.labels);
  // A vertex on a second prop, where there is one.
  Parts bad = parts;
  bad.prop_of[0] = 2;
  EXPECT_THROW(test::through_cache(bad), graph::CorruptData);
}

}  // namespace
}  // namespace scaffold
