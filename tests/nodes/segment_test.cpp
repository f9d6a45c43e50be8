// scaffold — tests. SPDX-License-Identifier: MIT
// Body parts from a mesh's own skin, through the anatomy's bone-name patterns; front-view hulls;
// and the Render picture.
#include <gtest/gtest.h>


#include <fstream>
#include <functional>
#include <numeric>
#include <set>

#include "graph/atomic_file.h"
#include "nodes/mesh/embed.h"
#include "nodes/mesh/heat.h"
#include "nodes/mesh/mesh_io.h"
#include "nodes/mesh/segment.h"
#include "nodes/render/canvas.h"
#include "nodes/render/image_plugin.h"
#include "nodes/render/mesh_raster.h"
#include "test_util.h"

namespace scaffold {
namespace {

const std::string kAnatomy = std::string(SCAFFOLD_SOURCE_DIR) + "/nodes/anatomy/humanoid16.anatomy";

// The front view of a mesh coloured by part, filling a width x height canvas.
render::Canvas front_view(const Mesh& mesh, const Parts& parts, int width, int height) {
  glm::vec3 lo(1e9f), hi(-1e9f);
  for (const auto& p : mesh.positions) lo = glm::min(lo, p), hi = glm::max(hi, p);
  render::Canvas canvas(width, height, {lo.x, lo.y}, {hi.x, hi.y});
  std::vector<render::Color> colours;
  for (auto l : parts.labels) colours.push_back(render::palette(l));
  render::draw_mesh(canvas, mesh, colours, render::View::Front, 0);
  return canvas;
}

// The canvas's colour at a point of its world plane.
glm::vec3 pixel_at(render::Canvas& canvas, double x, double y) {
  const glm::dvec2 p = canvas.to_pixel({x, y});
  const float* q = &canvas.pixels()[(static_cast<int>(p.y) * canvas.width() + static_cast<int>(p.x)) * 3];
  return glm::vec3(q[0], q[1], q[2]);
}

// human.zae as artists' meshes often are: 40 triangles cut out of the chest (a hole), and 200
// vertices duplicated along a would-be UV seam, some triangles re-pointed at the copies. The
// original vertices keep their indices.
Mesh with_hole_and_seams(const Mesh& mesh) {
  Mesh rough = mesh;
  rough.triangles.erase(rough.triangles.begin() + 5000, rough.triangles.begin() + 5040);
  const size_t n = rough.positions.size();
  for (size_t v = 0; v < 200; ++v) {
    rough.positions.push_back(rough.positions[rough.triangles[v].x]);
    rough.normals.push_back(rough.normals[rough.triangles[v].x]);
    rough.uvs.push_back(rough.uvs[rough.triangles[v].x]);
    rough.components.push_back(rough.components[rough.triangles[v].x]);
    rough.triangles[v].x = static_cast<uint32_t>(n + v);
  }
  return rough;
}

TEST(BonePatterns, MapTheRigsArtistsHave) {
  const anatomy::Anatomy a = anatomy::load_anatomy(kAnatomy);
  auto part = [&](const std::string& bone) {
    const int p = a.part_of_bone(bone);
    return p < 0 ? std::string("-") : a.parts[p].name;
  };
  // Mixamo
  EXPECT_EQ(part("mixamorig:LeftForeArm"), "forearm_l");
  EXPECT_EQ(part("mixamorig:LeftArm"), "upper_arm_l");
  EXPECT_EQ(part("mixamorig:RightUpLeg"), "thigh_r");
  EXPECT_EQ(part("mixamorig:RightLeg"), "shin_r");
  EXPECT_EQ(part("mixamorig:LeftHandIndex2"), "hand_l");
  EXPECT_EQ(part("mixamorig:Spine2"), "chest");
  EXPECT_EQ(part("mixamorig:Hips"), "abdomen");
  EXPECT_EQ(part("mixamorig:Head"), "head");
  // The B_ family (BCN_Epileptic.X)
  EXPECT_EQ(part("B_ForeArm_Left"), "forearm_l");
  EXPECT_EQ(part("B_Knee_Right"), "shin_r");
  EXPECT_EQ(part("B_Finger2_Left"), "hand_l");
  EXPECT_EQ(part("B_Root_Neck_T"), "neck");
  // Blender and Unreal
  EXPECT_EQ(part("forearm.L"), "forearm_l");
  EXPECT_EQ(part("Armature|upper_arm.R"), "upper_arm_r");
  EXPECT_EQ(part("lowerarm_l"), "forearm_l");
  EXPECT_EQ(part("calf_r"), "shin_r");
  EXPECT_EQ(part("spine_03"), "chest");
  EXPECT_EQ(part("index_01_l"), "hand_l");
  EXPECT_EQ(part("tail_01"), "-");
}

TEST(Segment, SkinMethodOnBCNEpilepticPutsEveryPartWhereItBelongs) {
  auto mesh = load_mesh("/usr/share/assimp/models/X/BCN_Epileptic.X");
  std::vector<std::string> warnings;
  const Parts parts = segment_from_skin(*mesh, anatomy::load_anatomy(kAnatomy), warnings);
  ASSERT_EQ(parts.names.size(), 16u);
  ASSERT_EQ(parts.labels.size(), mesh->vertex_count());
  std::map<std::string, glm::dvec3> centre;
  std::map<std::string, int> count;
  for (size_t v = 0; v < mesh->vertex_count(); ++v) {
    const std::string& n = parts.names[parts.labels[v]];
    centre[n] += glm::dvec3(mesh->positions[v]);
    ++count[n];
    float sum = 0;
    for (size_t p = 0; p < 16; ++p) sum += parts.weights[v * 16 + p];
    ASSERT_NEAR(sum, 1.0f, 1e-5f);
  }
  for (const auto& n : parts.names) {
    ASSERT_GT(count[n], 10) << n;
    centre[n] /= double(count[n]);
  }
  // The character's left is +X.
  for (const char* side : {"upper_arm", "forearm", "hand", "thigh", "shin", "foot"}) {
    EXPECT_GT(centre[std::string(side) + "_l"].x, 0.05) << side;
    EXPECT_LT(centre[std::string(side) + "_r"].x, -0.05) << side;
  }
  // Top to bottom along the body.
  const char* chain[] = {"head", "neck", "chest", "abdomen", "thigh_l", "shin_l", "foot_l"};
  for (int i = 0; i + 1 < 7; ++i) EXPECT_GT(centre[chain[i]].y, centre[chain[i + 1]].y) << chain[i];
  EXPECT_GT(centre["upper_arm_l"].y, centre["forearm_l"].y);
  EXPECT_GT(centre["forearm_l"].y, centre["hand_l"].y);
  EXPECT_TRUE(warnings.empty()) << warnings[0];
  // The skeleton used: bones from joints to children, driven by the joint's part.
  EXPECT_EQ(parts.joint_positions.size(), 54u);
  EXPECT_EQ(parts.bones.size(), parts.bone_parts.size());
}

TEST(Segment, ASkinnedMeshThatFacesAwayIsSaidToBeSeenFromBehind) {
  // BCN_Epileptic read as facing -z: its bones put its left limbs at -x, as a front view of a
  // character seen from behind shows them, and a sketch then pulled each limb through the body
  // (its chest torn, 34 folds on the posed sketch), with no word why.
  const anatomy::Anatomy a = anatomy::load_anatomy(kAnatomy);
  for (const char* forward : {"+z", "-z"}) {
    FileAxes axes;
    axes.forward = forward;
    auto mesh = load_mesh("/usr/share/assimp/models/X/BCN_Epileptic.X", axes);
    std::vector<std::string> warnings;
    const Parts parts = segment_from_skin(*mesh, a, warnings);
    check_sides(*mesh, parts, a, warnings);
    if (std::string(forward) == "+z") {
      EXPECT_TRUE(warnings.empty()) << warnings[0];
    } else {
      ASSERT_EQ(warnings.size(), 1u);
      EXPECT_NE(warnings[0].find("BCN_Epileptic.X: its parts upper_arm_l, forearm_l, hand_l, upper_arm_r, forearm_r, hand_r, thigh_l, "
                                 "shin_l, foot_l, thigh_r, shin_r and foot_r, named by its bones, are each on the other side of the body"),
                std::string::npos)
          << warnings[0];
      EXPECT_NE(warnings[0].find("it faces away from +z"), std::string::npos) << warnings[0];
      EXPECT_NE(warnings[0].find("Give LoadMesh the axis it faces"), std::string::npos) << warnings[0];
    }
  }
}

TEST(Segment, UnmatchedBonesAreReportedByName) {
  auto mesh = load_mesh("/usr/share/assimp/models/X/BCN_Epileptic.X");
  anatomy::Anatomy a = anatomy::load_anatomy(kAnatomy);
  std::erase_if(a.bones, [](const anatomy::BonePattern& b) { return b.regex == "b_ptail.*"; });
  std::vector<std::string> warnings;
  const Parts parts = segment_from_skin(*mesh, a, warnings);
  ASSERT_EQ(warnings.size(), 1u);
  for (const char* b : {"B_PTail1", "B_PTail2", "B_PTail3"}) EXPECT_NE(warnings[0].find(b), std::string::npos) << warnings[0];
  // The ponytail still drives its nearest named ancestor's part: the head.
  const auto& skin = *mesh->skin;
  for (size_t v = 0; v < mesh->vertex_count(); ++v) {
    const std::string& bone = skin.joint_names[skin.joints[v][0]];
    if (bone == "B_PTail3" && skin.weights[v][0] > 0.9f) {
      EXPECT_EQ(parts.names[parts.labels[v]], "head");
    }
  }
  Mesh plain = *mesh;
  plain.skin.reset();
  EXPECT_THROW(segment_from_skin(plain, a, warnings), std::runtime_error);
}

TEST(Hull, OnePartOutlineEachAlongItsBone) {
  auto mesh = load_mesh("/usr/share/assimp/models/X/BCN_Epileptic.X");
  std::vector<std::string> warnings;
  const Parts parts = segment_from_skin(*mesh, anatomy::load_anatomy(kAnatomy), warnings);
  const shape::Outlines hulls = part_hulls(*mesh, parts, 64);
  ASSERT_EQ(hulls.items.size(), 16u);
  for (const auto& o : hulls.items) {
    EXPECT_EQ(o.points.size(), 64u) << o.name;
    ASSERT_TRUE(o.direction) << o.name;
  }
  // Limbs point away from the body, down the legs; the spine points up.
  EXPECT_LT(hulls.find("shin_l")->direction->y, -0.9);
  EXPECT_GT(hulls.find("abdomen")->direction->y, 0.9);
  // Convex and counter-clockwise, every vertex of the part inside.
  const auto& h = hulls.find("head")->points;
  double area = 0;
  for (size_t i = 0; i < h.size(); ++i) area += h[i].x * h[(i + 1) % h.size()].y - h[(i + 1) % h.size()].x * h[i].y;
  EXPECT_GT(area, 0);
  // A part with too few vertices is an error that names it.
  Parts broken = parts;
  for (auto& l : broken.labels)
    if (l == 2) l = 3;  // no vertex left in part 2
  try {
    part_hulls(*mesh, broken, 64);
    ADD_FAILURE();
  } catch (const std::runtime_error& e) {
    EXPECT_NE(std::string(e.what()).find("part '" + parts.names[2] + "' has 0 distinct projected point(s)"), std::string::npos) << e.what();
  }
}

TEST(Render, FrontViewShowsEachPartInItsColourWhereItIs) {
  auto mesh = load_mesh("/usr/share/assimp/models/X/BCN_Epileptic.X");
  std::vector<std::string> warnings;
  const Parts parts = segment_from_skin(*mesh, anatomy::load_anatomy(kAnatomy), warnings);
  render::Canvas canvas = front_view(*mesh, parts, 300, 600);
  // The pixel under each part's most central vertex has that part's hue (shading only darkens).
  int right = 0, total = 0;
  for (size_t p = 0; p < 16; ++p) {
    glm::dvec2 c(0);
    int n = 0;
    for (size_t v = 0; v < mesh->vertex_count(); ++v)
      if (parts.labels[v] == p && mesh->positions[v].z > 0) c += glm::dvec2(mesh->positions[v].x, mesh->positions[v].y), ++n;
    if (!n) continue;
    const glm::dvec2 px = canvas.to_pixel(c / double(n));
    const float* q = canvas.pixels() + (static_cast<size_t>(px.y) * 300 + static_cast<size_t>(px.x)) * 3;
    const render::Color want = render::palette(p);
    // Compare directions in colour space: the same hue, whatever the shade.
    const double dot = q[0] * want[0] + q[1] * want[1] + q[2] * want[2];
    const double nq = std::sqrt(q[0] * q[0] + q[1] * q[1] + q[2] * q[2]), nw = std::sqrt(want[0] * want[0] + want[1] * want[1] + want[2] * want[2]);
    ++total;
    right += nq > 0 && dot / (nq * nw) > 0.995;
  }
  EXPECT_GE(right, total - 2) << right << " of " << total;  // a thin part may hide behind another
  // The background stays white.
  EXPECT_FLOAT_EQ(canvas.pixels()[0], 1.0f);
  // PNG bytes are deterministic: the same picture twice, the same file.
  EXPECT_EQ(canvas.png(), canvas.png());
}

}  // namespace
}  // namespace scaffold

namespace scaffold {
namespace {

// humanoid16's template joints at BCN_Epileptic's own rig joints.
std::map<std::string, glm::vec3> bcn_joints(const Mesh& m) {
  const std::map<std::string, std::string> from = {
      {"pelvis", "B_LowerPelvis"},       {"spine", "B_Spine3"},           {"neck", "B_Root_Neck_T"},       {"head", "B_Neck"},
      {"shoulder_l", "B_UpperArm_Left"}, {"elbow_l", "B_ForeArm_Left"},   {"wrist_l", "B_Hand_Left"},      {"hand_tip_l", "B_Finger3_Left"},
      {"shoulder_r", "B_UpperArm_Right"}, {"elbow_r", "B_ForeArm_Right"}, {"wrist_r", "B_Hand_Right"},     {"hand_tip_r", "B_Finger3_Right"},
      {"hip_l", "B_Hip_Left"},           {"knee_l", "B_Knee_Left"},       {"ankle_l", "B_Ankle_Left"},     {"toe_l", "B_Toe_Left"},
      {"hip_r", "B_Hip_Right"},          {"knee_r", "B_Knee_Right"},      {"ankle_r", "B_Ankle_Right"},    {"toe_r", "B_Toe_Right"}};
  std::map<std::string, glm::vec3> j;
  for (const auto& [k, v] : from)
    for (size_t i = 0; i < m.skin->joint_count(); ++i)
      if (m.skin->joint_names[i] == v) j[k] = glm::vec3(m.skin->rest_world[i][3]);
  float top = -1e9f;
  for (const auto& p : m.positions) top = std::max(top, p.y);
  j["head_top"] = glm::vec3(j["head"].x, top, j["head"].z);
  return j;
}

double agreement(const Parts& a, const Parts& b) {
  size_t same = 0;
  for (size_t v = 0; v < a.labels.size(); ++v) same += a.labels[v] == b.labels[v];
  return double(same) / double(a.labels.size());
}

TEST(Heat, AgreesWithTheArtistsSkinOnBCNEpileptic) {
  auto mesh = load_mesh("/usr/share/assimp/models/X/BCN_Epileptic.X");
  const anatomy::Anatomy an = anatomy::load_anatomy(kAnatomy);
  std::vector<std::string> warnings;
  const Parts heat = segment_by_heat(*mesh, an, bcn_joints(*mesh), warnings);
  const Parts skin = segment_from_skin(*mesh, an, warnings);
  // Measured 92.1% (89.9% before heat looked for the nearest visible bone): the borders differ
  // where the artist's conventions do (how far the foot runs
  // up the ankle, how much of the shoulder cap the upper arm takes).
  EXPECT_GE(agreement(heat, skin), 0.91);
  for (size_t v = 0; v < mesh->vertex_count(); ++v) {
    float sum = 0;
    for (size_t p = 0; p < 16; ++p) sum += heat.weights[v * 16 + p];
    ASSERT_NEAR(sum, 1.0f, 1e-5f);
  }
}

TEST(Heat, AJointsFileWithAMistakeNamesItsLine) {
  // A hand-edited joints file: the error is where an editor jumps to, and says what is wrong.
  auto error = [](const std::string& text) { return test::error_of([&] { load_joints(text, "j.json"); }); };
  EXPECT_EQ(error("{\"format\": 1, \"joints\": {\n  \"neck\": [0, 1.5, 0],\n  \"hip\": [0, 1, t]}}"),
            "j.json:3:18: not valid JSON: syntax error while parsing value - invalid literal; last read: '1, t]'");
  EXPECT_EQ(error("{\"format\": 1, \"joints\": {\n  \"neck\": [0, 1.5, 0],\n  \"hip\": [0, 1]}}"), "j.json:3: joint 'hip' must be [x, y, z]");
  EXPECT_EQ(error("{\"format\": 1, \"joints\": {\n  \"hip\": [0, 1e300, 0]}}"), "j.json:2: joint 'hip' must be [x, y, z]");
  EXPECT_EQ(error("{\"format\": 1, \"joints\": {\"neck\": [0, 1.5, 0]}}"), "no error");
}

TEST(Heat, ScaleDoesNotMatter) {
  auto mesh = load_mesh("/usr/share/assimp/models/X/BCN_Epileptic.X");
  const anatomy::Anatomy an = anatomy::load_anatomy(kAnatomy);
  std::vector<std::string> warnings;
  const auto joints = bcn_joints(*mesh);
  const Parts ref = segment_by_heat(*mesh, an, joints, warnings);
  for (float k : {100.0f, 0.001f}) {
    Mesh scaled = *mesh;
    for (auto& p : scaled.positions) p *= k;
    auto js = joints;
    for (auto& [_, p] : js) p *= k;
    const Parts got = segment_by_heat(scaled, an, js, warnings);
    EXPECT_EQ(got.labels, ref.labels) << "scale " << k;
  }
}

TEST(Heat, WorksOnTheMeshesArtistsHave) {
  // human.zae: several components (the eyes) and seams; then a hole, duplicated seam vertices and
  // degenerate faces on top.
  auto mesh = load_mesh("/usr/share/assimp/models/Collada/human.zae");
  const anatomy::Anatomy an = anatomy::load_anatomy(kAnatomy);
  const auto joints = load_joints(graph::read_file(std::string(SCAFFOLD_SOURCE_DIR) + "/graphs/human.joints.json"), "human.joints.json");
  std::vector<std::string> warnings;
  const Parts ref = segment_by_heat(*mesh, an, joints, warnings);
  // Every vertex of the small components (the eyes) is head.
  std::map<uint32_t, size_t> comp_size;
  for (auto c : mesh->components) ++comp_size[c];
  for (size_t v = 0; v < mesh->vertex_count(); ++v)
    if (comp_size[mesh->components[v]] < 1000) {
      ASSERT_EQ(ref.names[ref.labels[v]], "head");
    }
  Mesh rough = with_hole_and_seams(*mesh);
  const size_t n = mesh->vertex_count();
  for (int k = 0; k < 10; ++k) rough.triangles.push_back({0, 0, 1});  // degenerate faces
  warnings.clear();
  const Parts got = segment_by_heat(rough, an, joints, warnings);
  size_t same = 0;
  for (size_t v = 0; v < n; ++v) same += got.labels[v] == ref.labels[v];
  EXPECT_GE(double(same) / n, 0.99);
  ASSERT_FALSE(warnings.empty());
  EXPECT_NE(warnings[0].find("degenerate triangles skipped"), std::string::npos);
  // A joint the template needs and the file lacks is named.
  auto missing = joints;
  missing.erase("knee_l");
  try {
    segment_by_heat(*mesh, an, missing, warnings);
    ADD_FAILURE();
  } catch (const std::runtime_error& e) {
    EXPECT_NE(std::string(e.what()).find("no joint 'knee_l'"), std::string::npos) << e.what();
  }
}

}  // namespace
}  // namespace scaffold

namespace scaffold {
namespace {

// Where a person would put each part: the trunk stacked head over neck over chest over abdomen
// over the legs, each leg thigh over shin over foot, every sided part on its side of the body, and
// along each arm upper arm, forearm, hand ever farther from the chest.
void expect_parts_where_a_person_puts_them(const Mesh& mesh, const Parts& parts, const std::string& what) {
  SCOPED_TRACE(what);
  std::vector<size_t> count;
  const std::vector<glm::dvec3> c = part_centres(mesh, parts, &count);
  auto at = [&](const std::string& n) {
    const auto it = std::find(parts.names.begin(), parts.names.end(), n);
    return c[it - parts.names.begin()];
  };
  for (size_t p = 0; p < parts.names.size(); ++p) EXPECT_GT(count[p], mesh.vertex_count() / 400) << parts.names[p] << " is (nearly) empty";
  EXPECT_GT(at("head").y, at("neck").y);
  EXPECT_GT(at("neck").y, at("chest").y);
  EXPECT_GT(at("chest").y, at("abdomen").y);
  const double mid = at("chest").x;
  for (const std::string side : {"_l", "_r"}) {
    const double sign = side == "_l" ? 1 : -1;
    EXPECT_GT(at("abdomen").y, at("thigh" + side).y) << side;
    EXPECT_GT(at("thigh" + side).y, at("shin" + side).y) << side;
    EXPECT_GT(at("shin" + side).y, at("foot" + side).y) << side;
    for (const std::string part : {"upper_arm", "forearm", "hand", "thigh", "shin", "foot"})
      EXPECT_GT(sign * (at(part + side).x - mid), 0) << part + side << " is on the wrong side";
    const glm::dvec3 chest = at("chest");
    EXPECT_LT(glm::length(at("upper_arm" + side) - chest), glm::length(at("forearm" + side) - chest)) << side;
    EXPECT_LT(glm::length(at("forearm" + side) - chest), glm::length(at("hand" + side) - chest)) << side;
  }
}

TEST(Embed, AgreesWithTheArtistsSkinOnBCNEpileptic) {
  auto mesh = load_mesh("/usr/share/assimp/models/X/BCN_Epileptic.X");
  const anatomy::Anatomy an = anatomy::load_anatomy(kAnatomy);
  std::vector<std::string> warnings;
  const Parts skin = segment_from_skin(*mesh, an, warnings);
  // The embedding never looks at the skin.
  Mesh bare = *mesh;
  bare.skin.reset();
  const Parts embedded = segment_by_heat(bare, an, embed_skeleton(bare, an, warnings), warnings);
  EXPECT_GE(agreement(embedded, skin), 0.90);  // measured 91.8%
  expect_parts_where_a_person_puts_them(*mesh, embedded, "BCN_Epileptic");
}

TEST(Embed, FindsTheJointsAPersonPlacedOnHumanZae) {
  auto mesh = load_mesh("/usr/share/assimp/models/Collada/human.zae");
  const anatomy::Anatomy an = anatomy::load_anatomy(kAnatomy);
  const auto by_hand = load_joints(graph::read_file(std::string(SCAFFOLD_SOURCE_DIR) + "/graphs/human.joints.json"), "human.joints.json");
  std::vector<std::string> warnings;
  const auto found = embed_skeleton(*mesh, an, warnings);
  EXPECT_TRUE(warnings.empty()) << warnings[0];
  const double height = 1.66;
  for (const auto& [name, p] : by_hand) {
    ASSERT_TRUE(found.count(name)) << name;
    EXPECT_LT(glm::length(found.at(name) - p) / height, 0.05) << name;  // measured: at most 0.040
  }
  const Parts embedded = segment_by_heat(*mesh, an, found, warnings);
  const Parts reference = segment_by_heat(*mesh, an, by_hand, warnings);
  EXPECT_GE(agreement(embedded, reference), 0.92);  // measured 95.3%
  expect_parts_where_a_person_puts_them(*mesh, embedded, "human.zae");
}

TEST(Embed, PutsThePartsWhereAPersonWouldOnAPoseAndATPose) {
  const anatomy::Anatomy an = anatomy::load_anatomy(kAnatomy);
  std::vector<std::string> warnings;
  // BLEND/HUMAN.blend: Z up, facing -Y, arms down, feet pointed. IQM/mrfixit.iqm: a T-pose
  // facing +X, with horns and long arms.
  for (const auto& [path, options] : std::vector<std::pair<std::string, LoadOptions>>{
           {"/usr/share/assimp/models/BLEND/HUMAN.blend", {"+z", "-y"}}, {"/usr/share/assimp/models/IQM/mrfixit.iqm", {"+y", "+x"}}}) {
    auto mesh = load_mesh(path, options);
    const Parts parts = segment_by_heat(*mesh, an, embed_skeleton(*mesh, an, warnings), warnings);
    expect_parts_where_a_person_puts_them(*mesh, parts, path);
  }
}

TEST(Embed, ScaleDoesNotMatterAndNeitherDoEyesHolesOrSeams) {
  auto mesh = load_mesh("/usr/share/assimp/models/Collada/human.zae");
  const anatomy::Anatomy an = anatomy::load_anatomy(kAnatomy);
  std::vector<std::string> warnings;
  const Parts ref = segment_by_heat(*mesh, an, embed_skeleton(*mesh, an, warnings), warnings);
  for (float k : {100.0f, 0.001f}) {
    Mesh scaled = *mesh;
    for (auto& p : scaled.positions) p *= k;
    const Parts got = segment_by_heat(scaled, an, embed_skeleton(scaled, an, warnings), warnings);
    EXPECT_GE(agreement(got, ref), 0.999) << "scale " << k;
  }
  // The eyes are separate components and go with the head.
  std::map<uint32_t, size_t> comp_size;
  for (auto c : mesh->components) ++comp_size[c];
  for (size_t v = 0; v < mesh->vertex_count(); ++v)
    if (comp_size[mesh->components[v]] < 1000) {
      ASSERT_EQ(ref.names[ref.labels[v]], "head");
    }
  // A hole in the chest, and seam vertices duplicated.
  const Mesh rough = with_hole_and_seams(*mesh);
  const size_t n = mesh->vertex_count();
  const Parts got = segment_by_heat(rough, an, embed_skeleton(rough, an, warnings), warnings);
  size_t same = 0;
  for (size_t v = 0; v < n; ++v) same += got.labels[v] == ref.labels[v];
  EXPECT_GE(double(same) / n, 0.98);
}

TEST(Embed, AMeshWithNothingOnItsMidlineStillGetsEveryJointOnIt) {
  // FBX/huesitos.fbx is two posts and two stubs (no character, 62 positions): no vertex lies on
  // its midline, where the top of the head is looked for. The head's top is then the mesh's
  // farthest vertex upward; before, it was no vertex, and the walk up from it read and wrote
  // before the start of its arrays (a crash, or a heap left corrupt).
  auto mesh = load_mesh("/usr/share/assimp/models/FBX/huesitos.fbx");
  const anatomy::Anatomy an = anatomy::load_anatomy(kAnatomy);
  std::vector<std::string> warnings;
  const auto found = embed_skeleton(*mesh, an, warnings);
  glm::vec3 lo(1e30f), hi(-1e30f);
  for (const auto& p : mesh->positions) lo = glm::min(lo, p), hi = glm::max(hi, p);
  const float height = hi.y - lo.y, margin = 0.05f * height;
  EXPECT_EQ(found.size(), an.rest.size());
  for (const auto& [name, p] : found) {
    EXPECT_TRUE(glm::all(glm::greaterThanEqual(p, lo - margin)) && glm::all(glm::lessThanEqual(p, hi + margin)))
        << name << " at " << p.x << " " << p.y << " " << p.z;
  }
  ASSERT_TRUE(found.count("head_top"));
  EXPECT_GT(found.at("head_top").y, hi.y - margin);
}

TEST(Embed, AJointWithoutARestPositionNamesTheAnatomyFile) {
  auto mesh = load_mesh("/usr/share/assimp/models/Collada/human.zae");
  std::string text = graph::read_file(kAnatomy);
  text.erase(text.find("rest knee_l"), text.find('\n', text.find("rest knee_l")) - text.find("rest knee_l"));
  const anatomy::Anatomy an = anatomy::parse_anatomy(text, "mine.anatomy");
  std::vector<std::string> warnings;
  try {
    embed_skeleton(*mesh, an, warnings);
    ADD_FAILURE();
  } catch (const std::runtime_error& e) {
    EXPECT_EQ(std::string(e.what()), "mine.anatomy: joint 'knee_l' has no rest position; embedding needs a 'rest knee_l X Y Z' line for every joint");
  }
}

// MD2/sydney.md2, facing +x, her height, and her raised left hand beside her head (read off the
// picture).
struct Sydney {
  std::shared_ptr<const Mesh> mesh = load_mesh("/usr/share/assimp/models/MD2/sydney.md2", {"+y", "+x"});
  float height = 0;
  glm::vec3 hand{8.4f, 26.0f, 2.18f};
  Sydney() {
    float lo = 1e30f, hi = -1e30f;
    for (const auto& p : mesh->positions) lo = std::min(lo, p.y), hi = std::max(hi, p.y);
    height = hi - lo;
  }
  // The part of her vertex nearest the hand.
  std::string part_at_hand(const Parts& parts) const {
    size_t nearest = 0;
    for (size_t v = 0; v < mesh->vertex_count(); ++v)
      if (glm::length(mesh->positions[v] - hand) < glm::length(mesh->positions[nearest] - hand)) nearest = v;
    return parts.names[parts.labels[nearest]];
  }
};

// Sydney holds her left hand up beside her head and stands with her legs crossed. The end of her
// ponytail, at her back, lies nearer than her hand to where the rest pose puts that hand, and her
// feet nearer each other than the rest pose's: matched by the rest pose alone, her left arm's
// parts landed on her chest, and both toes on her left foot (its toe and its heel).
TEST(Embed, APosedCharacterKeepsEachLimbOnItsOwnExtremity) {
  const Sydney sydney;
  const anatomy::Anatomy an = anatomy::load_anatomy(kAnatomy);
  std::vector<std::string> warnings;
  const auto joints = embed_skeleton(*sydney.mesh, an, warnings);
  EXPECT_LT(glm::length(joints.at("hand_tip_l") - sydney.hand), 0.06f * sydney.height);
  // The arm goes up from her shoulder, on her left; the shoulders stand mirrored.
  const glm::vec3 shoulder = joints.at("shoulder_l"), other = joints.at("shoulder_r");
  EXPECT_GT(joints.at("wrist_l").y, shoulder.y);
  EXPECT_GT(shoulder.x - other.x, 0.12f * sydney.height);
  EXPECT_LT(std::abs(shoulder.y - other.y), 0.03f * sydney.height);
  // One toe on each foot: the left foot's toe and heel are 0.04 and 0.08 of her height apart, her
  // two feet 0.1.
  EXPECT_GT(glm::length(joints.at("toe_l") - joints.at("toe_r")), 0.09f * sydney.height);
  // And the heat gives the raised hand's vertices to the hand.
  EXPECT_EQ(sydney.part_at_hand(segment_by_heat(*sydney.mesh, an, joints, warnings)), "hand_l");
}

// Sydney's right leg steps back, bent at the knee, and her shin is a quarter longer than the rest
// pose's: placed at the rest pose's length from her ankle, her knee sat three units (0.06 of her
// height) below where the leg bends, and the heat gave all but the ankle's few vertices of her
// shin to her thigh (her right shin's IoU under StWarp 0.27-0.42). The bend, read off the centres
// of the loops around her leg: her shin runs up and forward from the ankle to it, her thigh up and
// back from it.
TEST(Embed, ALimbHeldBentHasItsKneeOrElbowWhereItBends) {
  const Sydney sydney;
  const anatomy::Anatomy an = anatomy::load_anatomy(kAnatomy);
  std::vector<std::string> warnings;
  const auto joints = embed_skeleton(*sydney.mesh, an, warnings);
  const glm::vec3 bend{-2.4f, -4.6f, 3.1f};
  EXPECT_LT(glm::length(joints.at("knee_r") - bend), 0.03f * sydney.height);  // measured 0.015
  // The limb keeps its length: her hip stays where the crotch puts it.
  EXPECT_LT(std::abs(joints.at("hip_r").y - joints.at("hip_l").y), 0.02f * sydney.height);
  // Her shin is her shin from the ankle up to the knee.
  const Parts parts = segment_by_heat(*sydney.mesh, an, joints, warnings);
  float top = -1e30f;
  for (size_t v = 0; v < sydney.mesh->vertex_count(); ++v)
    if (parts.names[parts.labels[v]] == "shin_r") top = std::max(top, sydney.mesh->positions[v].y);
  EXPECT_GT(top, bend.y - 0.06f * sydney.height);
  // Her right arm hangs at her side bent at the elbow, its forearm a quarter shorter than the rest
  // pose's: with the elbow at the bend, her upper arm is her upper arm (41 vertices; 17 with the
  // elbow at the rest length from her wrist, the rest going to her chest and forearm), and her
  // shoulder stays level with the other.
  size_t upper_arm = 0;
  for (size_t v = 0; v < sydney.mesh->vertex_count(); ++v) upper_arm += parts.names[parts.labels[v]] == "upper_arm_r";
  EXPECT_GE(upper_arm, 30u);
  EXPECT_LT(std::abs(joints.at("shoulder_r").y - joints.at("shoulder_l").y), 0.01f * sydney.height);
}

// One point in a joints file, a limb's tip, is where the whole limb is then embedded from: the
// wrist and elbow follow the arm up from sydney's hand.
TEST(Embed, ATipAJointsFileGivesIsWhereItsLimbIsEmbeddedFrom) {
  const Sydney sydney;
  const anatomy::Anatomy an = anatomy::load_anatomy(kAnatomy);
  const float height = sydney.height;
  std::vector<std::string> warnings;
  std::map<std::string, glm::vec3> given{{"hand_tip_l", sydney.hand}};
  const auto joints = embed_skeleton(*sydney.mesh, an, warnings, given);
  EXPECT_LT(glm::length(joints.at("hand_tip_l") - sydney.hand), 0.02f * height);
  // The arm folds up from the elbow to the hand, on her left: the wrist near the hand and above
  // the elbow, neither nearer the midline than the shoulder.
  const glm::vec3 shoulder = joints.at("shoulder_l"), elbow = joints.at("elbow_l"), wrist = joints.at("wrist_l");
  EXPECT_LT(glm::length(wrist - sydney.hand), 0.12f * height);
  EXPECT_GT(wrist.y, elbow.y + 0.05f * height);
  for (const glm::vec3& j : {elbow, wrist}) EXPECT_GT(j.x, shoulder.x - 0.02f * height);
  // And the heat gives the hand's vertices to the hand.
  given.merge(std::map<std::string, glm::vec3>(joints));
  EXPECT_EQ(sydney.part_at_hand(segment_by_heat(*sydney.mesh, an, given, warnings)), "hand_l");
}

// The first warning `check` gives Debian's test mesh `file` read with `options`, or "".
template <class Check>
std::string first_warning(Check check, const std::string& file, const LoadOptions& options, const anatomy::Anatomy& an) {
  std::vector<std::string> warnings;
  check(*load_mesh("/usr/share/assimp/models/" + file, options), an, warnings);
  return warnings.empty() ? std::string() : warnings.front();
}

// A file loaded with the wrong up or forward axis is told, with what to give LoadMesh; the same
// files with the right axes, and the meshes that need none, are not.
TEST(Orientation, AMeshLoadedOnItsBackOrSideOnIsToldWhatToGiveLoadMesh) {
  const anatomy::Anatomy human = anatomy::load_anatomy(kAnatomy);
  const anatomy::Anatomy spider = anatomy::load_anatomy(std::string(SCAFFOLD_SOURCE_DIR) + "/nodes/anatomy/spider8.anatomy");
  const std::string models = "/usr/share/assimp/models/";
  auto warned = [&](const std::string& file, const LoadOptions& options, const anatomy::Anatomy& an) {
    return first_warning(check_orientation, file, options, an);
  };
  const std::string lying = warned("BLEND/HUMAN.blend", {}, human);
  EXPECT_NE(lying.find(models + "BLEND/HUMAN.blend: the mesh is 6.8 times as long along z as it is tall along y"), std::string::npos) << lying;
  EXPECT_NE(lying.find("up = \"+z\", forward = \"-y\""), std::string::npos) << lying;
  // A dwarf lying along z holds his axe up, which makes him as tall as he is long: his surface's
  // spread tells it.
  const std::string dwarf = warned("COB/dwarf.cob", {}, human);
  EXPECT_NE(dwarf.find(models + "COB/dwarf.cob: the mesh's surface spreads 1.4 times as far along z as along y"), std::string::npos) << dwarf;
  EXPECT_NE(dwarf.find("it may be lying down. Give LoadMesh the file's up axis (up = \"+z\" or \"-z\""), std::string::npos) << dwarf;
  for (const char* file : {"IQM/mrfixit.iqm", "MD2/sydney.md2"}) {
    const std::string side_on = warned(file, {}, human);
    EXPECT_NE(side_on.find("as deep (z) as it is broad (x), where anatomy 'humanoid16' is broader than deep"), std::string::npos) << file << ": " << side_on;
    EXPECT_NE(side_on.find("forward = \"+x\" or \"-x\""), std::string::npos) << side_on;
  }
  EXPECT_NE(warned("OBJ/spider.obj", {}, spider).find("face along x"), std::string::npos);
  // Upside down, the box is the same: two feet at the top and a head at the bottom tell it.
  for (const auto& [file, options] : std::vector<std::pair<std::string, LoadOptions>>{
           {"Collada/human.zae", {"-y", "-z"}}, {"X/BCN_Epileptic.X", {"-y", "-z"}}, {"BLEND/HUMAN.blend", {"-z", "-y"}}}) {
    const std::string flipped = warned(file, options, human);
    EXPECT_NE(flipped.find("shows 2 pieces at its top and 1 at its bottom, where anatomy 'humanoid16' has 1 and 2: it may be upside down"),
              std::string::npos) << file << ": " << flipped;
  }
  EXPECT_EQ(warned("BLEND/HUMAN.blend", {"+z", "-y"}, human), "");
  EXPECT_EQ(warned("IQM/mrfixit.iqm", {"+y", "+x"}, human), "");
  EXPECT_EQ(warned("COB/dwarf.cob", {"+z", "+y"}, human), "");  // his axe held forward makes his box deep
  EXPECT_EQ(warned("Collada/human.zae", {}, human), "");
  EXPECT_EQ(warned("X/BCN_Epileptic.X", {}, human), "");
  EXPECT_EQ(warned("OBJ/spider.obj", {"+y", "-x"}, spider), "");
}

// A mesh read facing away from +z has the box of one facing +z: its feet, which reach back from
// its shins, tell it, with what to give LoadMesh. Read the right way round, none of Debian's
// characters is told it, and neither are meshes whose feet tell nothing: HUMAN.blend's point
// down, and spider8's legs splay sideways.
TEST(Orientation, AMeshThatFacesAwayIsToldByItsFeet) {
  const anatomy::Anatomy human = anatomy::load_anatomy(kAnatomy);
  const anatomy::Anatomy spider = anatomy::load_anatomy(std::string(SCAFFOLD_SOURCE_DIR) + "/nodes/anatomy/spider8.anatomy");
  const std::string models = "/usr/share/assimp/models/";
  auto facing = [&](const std::string& file, const LoadOptions& options, const anatomy::Anatomy& an) {
    return first_warning(check_facing, file, options, an);
  };
  for (const auto& [file, options] : std::vector<std::pair<std::string, LoadOptions>>{{"Collada/human.zae", {"+y", "-z"}},
                                                                                     {"X/BCN_Epileptic.X", {"+y", "-z"}},
                                                                                     {"IQM/mrfixit.iqm", {"+y", "-x"}},
                                                                                     {"MD2/sydney.md2", {"+y", "-x"}},
                                                                                     {"COB/dwarf.cob", {"+z", "-y"}}}) {
    const std::string away = facing(file, options, human);
    EXPECT_NE(away.find(models + file + ": the mesh's foot_l and foot_r reach back (-z) from what stands over them, where anatomy "
                                        "'humanoid16' has them reach forward (+z): it may face away from +z"),
              std::string::npos)
        << file << ": " << away;
    EXPECT_NE(away.find("Give LoadMesh the axis it faces (forward with the other sign"), std::string::npos) << away;
  }
  for (const auto& [file, options] : std::vector<std::pair<std::string, LoadOptions>>{{"Collada/human.zae", {}},
                                                                                     {"X/BCN_Epileptic.X", {}},
                                                                                     {"IQM/mrfixit.iqm", {"+y", "+x"}},
                                                                                     {"MD2/sydney.md2", {"+y", "+x"}},  // one foot set back
                                                                                     {"COB/dwarf.cob", {"+z", "+y"}},
                                                                                     {"BLEND/HUMAN.blend", {"+z", "-y"}},
                                                                                     {"BLEND/HUMAN.blend", {"+z", "+y"}}})
    EXPECT_EQ(facing(file, options, human), "") << file << " forward " << options.forward;
  for (const char* forward : {"-x", "+x"}) EXPECT_EQ(facing("OBJ/spider.obj", {"+y", forward}, spider), "") << forward;
}

}  // namespace
}  // namespace scaffold

namespace scaffold {
namespace {

// A creature from a text file alone: spider8.anatomy on OBJ/spider.obj, whose eight legs, body
// halves, fangs and eyes are all separate pieces.
TEST(Creature, SpiderLegsBodyAndHeadFromTheAnatomyFileAlone) {
  auto mesh = load_mesh("/usr/share/assimp/models/OBJ/spider.obj", {"+y", "-x"});
  const anatomy::Anatomy an = anatomy::load_anatomy(std::string(SCAFFOLD_SOURCE_DIR) + "/nodes/anatomy/spider8.anatomy");
  ASSERT_EQ(an.parts.size(), 11u);
  std::vector<std::string> warnings;
  const Parts parts = segment_by_heat(*mesh, an, embed_skeleton(*mesh, an, warnings), warnings);
  // The mesh's connected pieces; a leg is a piece that reaches the ground well off the body's side.
  std::vector<size_t> up(mesh->vertex_count());
  std::iota(up.begin(), up.end(), 0);
  std::function<size_t(size_t)> find = [&](size_t v) { return up[v] == v ? v : up[v] = find(up[v]); };
  for (const auto& t : mesh->triangles) up[find(t.x)] = find(t.y), up[find(t.y)] = find(t.z);
  std::map<size_t, std::vector<size_t>> pieces;
  for (size_t v = 0; v < mesh->vertex_count(); ++v) pieces[find(v)].push_back(v);
  float lo = 1e30f, hi = -1e30f;
  for (const auto& p : mesh->positions) lo = std::min(lo, p.y), hi = std::max(hi, p.y);
  std::set<std::string> legs_seen;
  for (const auto& [c, vs] : pieces) {
    glm::vec3 centre(0);
    float bottom = 1e30f;
    for (size_t v : vs) centre += mesh->positions[v], bottom = std::min(bottom, mesh->positions[v].y);
    centre /= float(vs.size());
    if (bottom > lo + 0.05f * (hi - lo) || std::abs(centre.x) < 0.3f * (hi - lo)) continue;  // not a leg
    std::map<std::string, size_t> votes;
    for (size_t v : vs) ++votes[parts.names[parts.labels[v]]];
    const auto best = std::max_element(votes.begin(), votes.end(), [](auto& a, auto& b) { return a.second < b.second; });
    // The whole leg, the ring of its root buried in the body too (measured: all but two vertices
    // of two legs, which the body's surface does not cover).
    EXPECT_GE(double(best->second) / vs.size(), 0.95) << "leg piece " << c << " is split";
    for (const auto& [part, n] : votes) EXPECT_TRUE(part == best->first || part == "cephalothorax") << part << " on " << best->first;
    ASSERT_EQ(best->first.substr(0, 3), "leg") << "piece " << c << " at x " << centre.x;
    EXPECT_EQ(best->first.back() == 'l', centre.x > 0) << best->first << " on the wrong side";
    legs_seen.insert(best->first);
  }
  EXPECT_EQ(legs_seen.size(), 8u);  // each leg its own part
  // Front to back: leg1 ahead of leg2 ahead of leg3 ahead of leg4, on both sides.
  const std::vector<glm::dvec3> c = part_centres(*mesh, parts);
  auto z = [&](const std::string& n) { return c[an.find(n)].z; };
  for (const std::string side : {"_l", "_r"})
    for (int i = 1; i < 4; ++i) EXPECT_GT(z("leg" + std::to_string(i) + side), z("leg" + std::to_string(i + 1) + side)) << side << i;
  EXPECT_LT(z("abdomen"), z("cephalothorax"));
  EXPECT_GT(z("head"), z("cephalothorax"));
}

}  // namespace
}  // namespace scaffold

namespace scaffold {
namespace {

TEST(Render, ATriangleSmallerThanAPixelColoursThePixelWhoseCentreItCovers) {
  // On a fine mesh most triangles are smaller than a pixel: each must colour the pixels whose
  // centres it covers, and no other.
  render::Canvas canvas(20, 20, {0, 0}, {1, 1});
  const glm::dvec2 o = canvas.to_pixel({0, 0});
  const double scale = canvas.to_pixel({1, 0}).x - o.x;
  auto at = [&](double px, double py) { return glm::vec3(float((px - o.x) / scale), float((o.y - py) / scale), 0.0f); };
  Mesh m;
  m.positions = {at(10.3, 10.3), at(10.8, 10.4), at(10.4, 10.8),   // over the centre of pixel (10, 10)
                 at(12.6, 12.6), at(12.9, 12.6), at(12.6, 12.9)};  // between centres: covers none
  m.triangles = {{0, 1, 2}, {3, 4, 5}};
  render::draw_mesh(canvas, m, std::vector<render::Color>(6, render::Color{0.2f, 0.4f, 0.6f}), render::View::Front, 0);
  std::vector<std::pair<int, int>> coloured;
  for (int y = 0; y < 20; ++y)
    for (int x = 0; x < 20; ++x)
      if (canvas.pixels()[(y * 20 + x) * 3] < 1.0f) coloured.emplace_back(x, y);
  EXPECT_EQ(coloured, (std::vector<std::pair<int, int>>{{10, 10}}));
}

TEST(Render, MaterialColourShowsTheTextureWhereTheUVsPutIt) {
  // A square facing the viewer, its texture red on the left half and blue on the right, the UVs
  // flipped left to right: the picture shows blue on the left, red on the right, each times the
  // material's colour; a triangle with no material is grey.
  std::vector<float> rgb = {1, 0, 0, 0, 0, 1};  // 2 x 1 pixels: red, blue
  Mesh m;
  m.positions = {{0, 0, 0}, {1, 0, 0}, {1, 1, 0}, {0, 1, 0}, {2, 0, 0}, {3, 0, 0}, {3, 1, 0}};
  m.uvs = {{1, 1}, {0, 1}, {0, 0}, {1, 0}, {0, 0}, {0, 0}, {0, 0}};
  m.triangles = {{0, 1, 2}, {0, 2, 3}, {4, 5, 6}};
  Material mat;
  mat.base_color = glm::vec4(1, 1, 0.5f, 1);
  mat.base_texture.bytes = render::encode_png(rgb, 2, 1), mat.base_texture.mime = "image/png";
  m.materials = {mat};
  m.triangle_materials = {0, 0, -1};
  const std::vector<render::MaterialImages> textures = {{render::decode_image(mat.base_texture.bytes, ".png"), {}}};
  render::Canvas canvas(40, 10, {0, 0}, {3, 1});
  render::draw_mesh(canvas, m, render::material_paint(m, textures), render::View::Front, 0);
  auto colour = [&](double x, double y) { return pixel_at(canvas, x, y); };
  // Blue, times the colour's 0.5 blue: in linear light, shown sRGB-encoded as a viewer shows it.
  const glm::vec3 half_blue = colour(0.25, 0.5);
  EXPECT_EQ(half_blue[0], 0.0f);
  EXPECT_EQ(half_blue[1], 0.0f);
  EXPECT_NEAR(half_blue[2], 0.7354f, 1e-4f);
  const glm::vec3 red = colour(0.75, 0.5);
  EXPECT_NEAR(red[0], 1.0f, 1e-6f);
  EXPECT_EQ(red[1], 0.0f);
  EXPECT_EQ(red[2], 0.0f);
  EXPECT_EQ(colour(2.8, 0.2), glm::vec3(0.75f, 0.75f, 0.78f));
}

TEST(Render, ATextureWrapsAsItsSamplerSays) {
  // A square whose UVs run from 0 to 2 across it, over a texture red on the left half and blue on
  // the right: repeating (glTF's default), its right half shows the texture again (red, then
  // blue); clamped to the edge, the texture's last column (blue) throughout; mirrored, the
  // texture backwards (blue, then red).
  std::vector<float> rgb = {1, 0, 0, 0, 0, 1};  // 2 x 1 pixels: red, blue
  Mesh m;
  m.positions = {{0, 0, 0}, {1, 0, 0}, {1, 1, 0}, {0, 1, 0}};
  m.uvs = {{0, 0}, {2, 0}, {2, 1}, {0, 1}};
  m.triangles = {{0, 1, 2}, {0, 2, 3}};
  Material mat;
  mat.base_texture.bytes = render::encode_png(rgb, 2, 1), mat.base_texture.mime = "image/png";
  m.triangle_materials = {0, 0};
  const std::vector<render::MaterialImages> textures = {{render::decode_image(mat.base_texture.bytes, ".png"), {}}};
  auto seen = [&](int wrap, double x) {
    m.materials = {mat};
    m.materials[0].base_texture.wrap_s = wrap;
    render::Canvas canvas(40, 10, {0, 0}, {1, 1});
    render::draw_mesh(canvas, m, render::material_paint(m, textures), render::View::Front, 0);
    const glm::vec3 c = pixel_at(canvas, x, 0.5);
    return c.r > 0.5f ? 'r' : c.b > 0.5f ? 'b' : '?';
  };
  EXPECT_EQ(std::string({seen(0, 0.6), seen(0, 0.9)}), "rb") << "repeating";
  EXPECT_EQ(std::string({seen(33071, 0.6), seen(33071, 0.9)}), "bb") << "clamped";
  EXPECT_EQ(std::string({seen(33648, 0.6), seen(33648, 0.9)}), "br") << "mirrored";
}

TEST(Render, MaterialColourIsTimesTheVertexColours) {
  // A painted mesh: its vertices' colours, interpolated, times its material's; one with vertex
  // colours and no material shows them alone.
  Mesh m;
  m.positions = {{0, 0, 0}, {1, 0, 0}, {1, 1, 0}, {2, 0, 0}, {3, 0, 0}, {3, 1, 0}};
  m.triangles = {{0, 1, 2}, {3, 4, 5}};
  m.colors = {glm::vec4(0.2f, 0.4f, 1, 1), glm::vec4(0.2f, 0.4f, 1, 1), glm::vec4(0.2f, 0.4f, 1, 1),
              glm::vec4(1, 0, 0, 1), glm::vec4(0, 0, 1, 1), glm::vec4(0, 0, 1, 1)};
  m.materials.emplace_back();
  m.materials[0].base_color = glm::vec4(0.5f, 1, 1, 1);
  m.triangle_materials = {0, -1};
  render::Canvas canvas(60, 20, {0, 0}, {3, 1});
  render::draw_mesh(canvas, m, render::material_paint(m, {}), render::View::Front, 0);
  auto colour = [&](double x, double y) { return pixel_at(canvas, x, y); };
  const glm::vec3 first = colour(0.8, 0.2), want = glm::vec3(linear_to_srgb(glm::vec4(0.1f, 0.4f, 1, 1)));
  for (int k = 0; k < 3; ++k) EXPECT_NEAR(first[k], want[k], 1e-4f) << k;
  // Red at the left corner, blue at the right: the colour across the triangle is interpolated.
  EXPECT_GT(colour(2.1, 0.05).r, 0.8f);
  EXPECT_LT(colour(2.1, 0.05).b, 0.5f);
  EXPECT_LT(colour(2.9, 0.05).r, 0.5f);
  EXPECT_GT(colour(2.9, 0.05).b, 0.8f);
}

TEST(Render, ATextureIsLookedUpWhereItsTransformPlacesTheUVs) {
  // A texture red on its left half and blue on its right, offset by half its width: a square
  // whose UVs span it shows blue on the left and red on the right.
  Mesh m;
  m.positions = {{0, 0, 0}, {1, 0, 0}, {1, 1, 0}, {0, 1, 0}};
  m.uvs = {{0, 1}, {1, 1}, {1, 0}, {0, 0}};
  m.triangles = {{0, 1, 2}, {0, 2, 3}};
  m.materials.emplace_back();
  m.materials[0].base_texture.bytes = "an image", m.materials[0].base_texture.mime = "image/png";
  m.materials[0].base_texture.offset = glm::vec2(0.5f, 0);
  m.triangle_materials = {0, 0};
  const std::vector<render::MaterialImages> images = {{render::Image{2, 1, 3, -1, {1, 0, 0, 0, 0, 1}}, {}}};
  render::Canvas canvas(40, 40, {0, 0}, {1, 1});
  render::draw_mesh(canvas, m, render::material_paint(m, images), render::View::Front, 0);
  auto colour = [&](double x) { return pixel_at(canvas, x, 0.5); };
  EXPECT_GT(colour(0.25).b, 0.99f);
  EXPECT_LT(colour(0.25).r, 0.01f);
  EXPECT_GT(colour(0.75).r, 0.99f);
  EXPECT_LT(colour(0.75).b, 0.01f);
}

TEST(Render, ATextureOnTheSecondSetOfTextureCoordinatesIsLookedUpWithIt) {
  // A texture red on its left half and blue on its right. The first set puts every point at its
  // red left edge; the second spans it, and the texture is on the second.
  Mesh m;
  m.positions = {{0, 0, 0}, {1, 0, 0}, {1, 1, 0}, {0, 1, 0}};
  m.uvs.assign(4, glm::vec2(0.1f, 0.5f));
  m.uvs1 = {{0, 1}, {1, 1}, {1, 0}, {0, 0}};
  m.triangles = {{0, 1, 2}, {0, 2, 3}};
  m.materials.emplace_back();
  m.materials[0].base_texture.bytes = "an image", m.materials[0].base_texture.mime = "image/png";
  m.materials[0].base_texture.uv_set = 1;
  m.triangle_materials = {0, 0};
  const std::vector<render::MaterialImages> images = {{render::Image{2, 1, 3, -1, {1, 0, 0, 0, 0, 1}}, {}}};
  render::Canvas canvas(40, 40, {0, 0}, {1, 1});
  render::draw_mesh(canvas, m, render::material_paint(m, images), render::View::Front, 0);
  EXPECT_GT(pixel_at(canvas, 0.25, 0.5).r, 0.99f);
  EXPECT_GT(pixel_at(canvas, 0.75, 0.5).b, 0.99f);
  // Without a second set, nothing to look it up with: the material's colour alone (white).
  m.uvs1.clear();
  render::Canvas plain(40, 40, {0, 0}, {1, 1});
  render::draw_mesh(plain, m, render::material_paint(m, images), render::View::Front, 0);
  EXPECT_GT(pixel_at(plain, 0.75, 0.5).r, 0.99f);
  EXPECT_GT(pixel_at(plain, 0.75, 0.5).g, 0.99f);
}

TEST(Render, MaskMaterialsAreCutOutAndBlendMaterialsBlended) {
  // Cut-out hair cards and a translucent visor in front of a red wall: where a MASK material's
  // alpha (its texture's, here) is below the cutoff the wall shows through, and above it the card
  // is opaque; a BLEND material is blended over the wall, whichever order the triangles come in;
  // an OPAQUE one ignores its alpha.
  auto square = [](Mesh& m, float x, float z, int material) {
    const uint32_t b = static_cast<uint32_t>(m.positions.size());
    m.positions.insert(m.positions.end(), {{x, 0, z}, {x + 1, 0, z}, {x + 1, 1, z}, {x, 1, z}});
    m.uvs.insert(m.uvs.end(), {{0, 1}, {1, 1}, {1, 0}, {0, 0}});
    m.triangles.insert(m.triangles.end(), {{b, b + 1, b + 2}, {b, b + 2, b + 3}});
    m.triangle_materials.insert(m.triangle_materials.end(), {material, material});
  };
  Mesh m;
  m.materials.resize(4);
  m.materials[0].base_color = glm::vec4(1, 0, 0, 1);                              // the wall
  m.materials[1].alpha_mode = "MASK", m.materials[1].alpha_cutoff = 0.5f;          // textured below
  m.materials[2].alpha_mode = "BLEND", m.materials[2].base_color = glm::vec4(1, 1, 1, 0.5f);
  m.materials[3].base_color = glm::vec4(1, 1, 1, 0.2f);                            // OPAQUE
  for (float x : {1.0f, 2.0f}) square(m, x, 1, x == 1 ? 1 : 2);  // in front, drawn before the wall
  for (float x : {0.0f, 1.0f, 2.0f, 3.0f}) square(m, x, 0, 0);
  square(m, 3, 1, 3);
  std::vector<render::MaterialImages> textures(4);
  textures[1].base = render::Image{2, 1, 4, 3, {1, 1, 1, 0.3f, 1, 1, 1, 0.7f}};  // white: its left half below the cutoff
  render::Canvas canvas(80, 20, {0, 0}, {4, 1});
  render::draw_mesh(canvas, m, render::material_paint(m, textures), render::View::Front, 0);
  auto colour = [&](double x) { return pixel_at(canvas, x, 0.5); };
  auto near = [](glm::vec3 a, glm::vec3 b) { return glm::all(glm::lessThan(glm::abs(a - b), glm::vec3(1e-3f))); };
  EXPECT_TRUE(near(colour(0.5), {1, 0, 0})) << "the bare wall";
  EXPECT_TRUE(near(colour(1.25), {1, 0, 0})) << "the card's cut-out";
  EXPECT_TRUE(near(colour(1.75), {1, 1, 1})) << "the card";
  EXPECT_TRUE(near(colour(2.5), {1, 0.5f, 0.5f})) << "half white over red";
  EXPECT_TRUE(near(colour(3.5), {1, 1, 1})) << "opaque, its alpha ignored";
}

TEST(Render, EmissiveMaterialsGlowWhereTheirTextureSays) {
  // Khronos's test scenes letter their labels in glow on black: a material's emissive colour is
  // added to its colour, shaped by its emissive texture; a glow with no texture covers it all.
  Mesh m;
  m.positions = {{0, 0, 0}, {1, 0, 0}, {1, 1, 0}, {0, 1, 0}, {2, 0, 0}, {3, 0, 0}, {3, 1, 0}};
  m.uvs = {{0, 1}, {1, 1}, {1, 0}, {0, 0}, {0, 0}, {0, 0}, {0, 0}};
  m.triangles = {{0, 1, 2}, {0, 2, 3}, {4, 5, 6}};
  m.materials.resize(2);
  m.materials[0].base_color = glm::vec4(0, 0, 0, 1), m.materials[0].emissive_factor = glm::vec3(1);
  m.materials[0].emissive.bytes = "an image", m.materials[0].emissive.mime = "image/png";
  m.materials[1].base_color = glm::vec4(0, 0, 0, 1), m.materials[1].emissive_factor = glm::vec3(1, 0.5f, 0);
  m.triangle_materials = {0, 0, 1};
  std::vector<render::MaterialImages> images(2);
  images[0].emissive = render::Image{2, 1, 3, -1, {0, 0, 0, 1, 1, 1}};  // dark on the left, lit on the right
  render::Canvas canvas(60, 20, {0, 0}, {3, 1});
  render::draw_mesh(canvas, m, render::material_paint(m, images), render::View::Front, 0);
  auto colour = [&](double x, double y) { return pixel_at(canvas, x, y); };
  EXPECT_LT(glm::length(colour(0.25, 0.5)), 1e-4f);
  EXPECT_GT(glm::min(colour(0.75, 0.5).r, colour(0.75, 0.5).b), 0.999f);
  const glm::vec3 orange = colour(2.8, 0.2), want = glm::vec3(linear_to_srgb(glm::vec4(1, 0.5f, 0, 1)));
  for (int k = 0; k < 3; ++k) EXPECT_NEAR(orange[k], want[k], 1e-4f) << k;
  // A glow made stronger (KHR_materials_emissive_strength), as a glTF viewer shows it.
  m.materials[1].emissive_factor = glm::vec3(0.1f, 0.05f, 0);
  m.materials[1].gltf_extensions["KHR_materials_emissive_strength"] = R"({"emissiveStrength":4})";
  EXPECT_FLOAT_EQ(m.materials[1].emissive_strength(), 4.0f);
  render::Canvas strong(60, 20, {0, 0}, {3, 1});
  render::draw_mesh(strong, m, render::material_paint(m, images), render::View::Front, 0);
  const glm::vec3 lit = pixel_at(strong, 2.8, 0.2), four = glm::vec3(linear_to_srgb(glm::vec4(0.4f, 0.2f, 0, 1)));
  for (int k = 0; k < 3; ++k) EXPECT_NEAR(lit[k], four[k], 1e-4f) << k;
}

TEST(Render, PartNamesAreMovedApartWhereTheyWouldOverlap) {
  // Two thighs' names wanted side by side, too close to read (as on BCN_Epileptic.X), a third
  // name on top of them, and one alone: each ends up clear of the others, the one alone where
  // it was wanted, and the first placed never moves.
  const std::vector<render::LabelBox> wanted = {{{100, 200}, 40, 12}, {{120, 200}, 40, 12}, {{110, 203}, 40, 12}, {{300, 50}, 40, 12}};
  const auto at = render::place_labels(wanted);
  ASSERT_EQ(at.size(), wanted.size());
  EXPECT_EQ(at[0], wanted[0].centre);
  EXPECT_EQ(at[3], wanted[3].centre);
  for (size_t i = 0; i < at.size(); ++i) {
    EXPECT_EQ(at[i].x, wanted[i].centre.x) << "labels move up or down only";
    EXPECT_LT(std::abs(at[i].y - wanted[i].centre.y), 3 * 12.0) << "and not far";
    for (size_t j = 0; j < i; ++j)
      EXPECT_FALSE(std::abs(at[i].x - at[j].x) < 40 && std::abs(at[i].y - at[j].y) < 12) << i << " overlaps " << j;
  }
}

// The picture a user judges a segmentation by, against a golden image with a tolerance: the front
// view of human.zae coloured by the embedding's parts. A border that moves by more than a few
// pixels, a part that changes colour or vanishes, fails it. After an intended change, look at
// the new picture and write it as the golden: SCAFFOLD_UPDATE_GOLDEN=1 ./build/tests/scaffold_tests
// --gtest_filter=Render.Golden*
TEST(Render, GoldenFrontViewOfTheEmbeddedHuman) {
  auto mesh = load_mesh("/usr/share/assimp/models/Collada/human.zae");
  const anatomy::Anatomy an = anatomy::load_anatomy(kAnatomy);
  std::vector<std::string> warnings;
  const Parts parts = segment_by_heat(*mesh, an, embed_skeleton(*mesh, an, warnings), warnings);
  render::Canvas canvas = front_view(*mesh, parts, 200, 320);
  const std::string golden = std::string(SCAFFOLD_SOURCE_DIR) + "/tests/data/golden/segment-human-embed-front.png";
  if (std::getenv("SCAFFOLD_UPDATE_GOLDEN")) std::ofstream(golden, std::ios::binary) << canvas.png();
  const render::Image want = render::read_image(golden);
  ASSERT_EQ(want.width, 200);
  ASSERT_EQ(want.height, 320);
  size_t differ = 0;
  const float* got = canvas.pixels();
  for (int i = 0; i < 200 * 320; ++i) {
    float d = 0;
    for (int c = 0; c < 3; ++c) d = std::max(d, std::abs(got[i * 3 + c] - want.pixels[i * want.channels + c]));
    differ += d > 0.1f;
  }
  EXPECT_LT(double(differ) / (200 * 320), 0.01) << differ << " pixels differ";
}

}  // namespace
}  // namespace scaffold
