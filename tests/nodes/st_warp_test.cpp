// scaffold — tests. SPDX-License-Identifier: MIT
// StWarp and zone rules: identity targets leave the mesh where it was, moved or scaled targets
// move it the same way, zones wrap through t = 0, feathered zone borders are continuous, the fold
// repair (on a fine mesh through a coarse copy) leaves few folds, and the zones file's errors cite
// file:line.
#include <gtest/gtest.h>

#include "graph/atomic_file.h"
#include "nodes/anatomy/anatomy.h"
#include "nodes/deform/metrics.h"
#include "nodes/deform/st_warp.h"
#include "nodes/geometry/hull.h"
#include "nodes/geometry/triangle_tree.h"
#include "nodes/mesh/embed.h"
#include "nodes/mesh/heat.h"
#include "nodes/mesh/mesh_io.h"
#include "nodes/mesh/segment.h"
#include "nodes/shape/fit.h"
#include "nodes/shape/st_space.h"
#include "tests/bench/bench_meshes.h"
#include "test_util.h"

#include <map>
#include <thread>

namespace scaffold::deform {
namespace {

const std::string kData = std::string(SCAFFOLD_SOURCE_DIR) + "/nodes/anatomy/";

struct Rig {
  std::shared_ptr<Mesh> mesh;
  Parts parts;
  shape::ShapeVectors source;
  Zones zones;
};

const Rig& bcn() {
  static const Rig rig = [] {
    Rig r;
    r.mesh = load_mesh("/usr/share/assimp/models/X/BCN_Epileptic.X");
    const anatomy::Anatomy an = anatomy::load_anatomy(kData + "humanoid16.anatomy");
    std::vector<std::string> warnings;
    r.parts = segment_from_skin(*r.mesh, an, warnings);
    const shape::Outlines hulls = part_hulls(*r.mesh, r.parts, 64);
    for (const auto& o : hulls.items) {
      shape::FitOptions opt;
      opt.direction = o.direction;
      r.source.items.push_back({o.name, shape::fit_shape_vector(o.points, opt)});
    }
    std::vector<std::string> names;
    for (const auto& p : an.parts) names.push_back(p.name);
    r.zones = parse_zones(graph::read_file(kData + "humanoid16.zones"), "humanoid16.zones", names);
    return r;
  }();
  return rig;
}

// The source with every other part drawn `small` and the rest `big` times its size: neighbours
// pulled apart at every part border.
shape::ShapeVectors alternating(const shape::ShapeVectors& source, double small, double big) {
  shape::ShapeVectors target = source;
  for (size_t i = 0; i < target.items.size(); ++i) {
    const double k = i % 2 ? big : small;
    target.items[i].vector.width *= k, target.items[i].vector.height *= k;
  }
  return target;
}

double worst(const std::vector<glm::vec3>& a, const std::vector<glm::vec3>& b) {
  double w = 0;
  for (size_t i = 0; i < a.size(); ++i) w = std::max<double>(w, glm::length(a[i] - b[i]));
  return w;
}

TEST(StWarp, IdentityTargetsLeaveTheMeshUnchanged) {
  const Rig& r = bcn();
  for (double feather : {0.0, 0.1})
    for (bool follow : {true, false})
      for (double border : {0.0, 0.03}) {
        WarpOptions opt{follow, feather, border};
        const Binding b = bind_st_warp(*r.mesh, r.parts, r.source, r.zones, opt);
        EXPECT_LT(worst(apply_st_warp(*r.mesh, b, r.source, r.zones, opt), r.mesh->positions), 1e-6) << feather << follow << border;
      }
}

TEST(StWarp, TheZonesFrameStartsAtTheEndEachPartPointsTo) {
  // t = 0 at the end a part's axis points to, toward the parts hanging from it, and t = 2 on its
  // +X side when that axis points up: where RenderZones ticks the cages, and how zones are read.
  const Rig& r = bcn();
  const Binding b = bind_st_warp(*r.mesh, r.parts, r.source, r.zones, WarpOptions{});
  auto part = [&](const std::string& name) {
    return static_cast<size_t>(std::find(b.parts.begin(), b.parts.end(), name) - b.parts.begin());
  };
  const size_t head = part("head"), thigh = part("thigh_l"), forearm = part("forearm_l"), upper = part("upper_arm_l");
  const glm::dvec2 head_centre = source_point(b, head, 0, 0);
  EXPECT_GT(source_point(b, head, 1, 0).y, head_centre.y + 0.4 * b.source[head].height);   // the top of the head
  EXPECT_GT(source_point(b, head, 1, 2).x, head_centre.x + 0.4 * b.source[head].width);    // its left (+X) side
  EXPECT_LT(source_point(b, thigh, 1, 0).y, source_point(b, thigh, 1, 4).y);               // the knee, below the hip
  // The forearm's t = 0 is its wrist end: farther from the upper arm than its t = 4.
  const glm::dvec2 elbow_side = source_point(b, upper, 0, 0);
  EXPECT_GT(glm::length(source_point(b, forearm, 1, 0) - elbow_side), glm::length(source_point(b, forearm, 1, 4) - elbow_side));
}

// Outlines drawn exactly as the vectors' own shapes (256 points each).
shape::Outlines drawn_as(const shape::ShapeVectors& vectors) {
  shape::Outlines out;
  for (const auto& [name, v] : vectors.items) {
    const shape::Cage cage(v, false);
    std::vector<glm::dvec2> pts;
    for (int i = 0; i < 256; ++i) pts.push_back(cage.from_st({1, 8.0 * i / 256}));
    out.items.push_back({name, pts, std::nullopt, ""});
  }
  return out;
}

// Each part's front outline: the convex hull of its vertices' XY.
shape::Outlines true_hulls(const Mesh& mesh, const Parts& parts, const std::vector<glm::vec3>& at) {
  shape::Outlines out;
  for (size_t p = 0; p < parts.names.size(); ++p) {
    std::vector<glm::dvec2> xy;
    for (size_t v = 0; v < mesh.vertex_count(); ++v)
      if (parts.labels[v] == p) xy.emplace_back(at[v].x, at[v].y);
    out.items.push_back({parts.names[p], geometry::convex_hull(xy), std::nullopt, ""});
  }
  return out;
}

TEST(StWarp, IdentityTargetsAndOutlinesLeaveTheMeshUnchanged) {
  // A sketch that is the mesh itself: its parts' own outlines, fitted to their own vectors.
  const Rig& r = bcn();
  const shape::Outlines drawn = true_hulls(*r.mesh, r.parts, r.mesh->positions);
  for (Unfold unfold : {Unfold::None, Unfold::Outline}) {
    WarpOptions opt{true, 0.1, 0, unfold};
    const Binding b = bind_st_warp(*r.mesh, r.parts, r.source, r.zones, opt);
    EXPECT_LT(worst(apply_st_warp(*r.mesh, b, r.source, r.zones, opt, &drawn), r.mesh->positions), 1e-5);
  }
}

TEST(StWarp, GivenTheDrawnOutlinesEachPartsOutlineLandsOnItsDrawnOne) {
  // Drawn outlines that are exactly the target vectors' shapes (here the source's): without them
  // a part keeps its outline's difference from its vector (and the mesh stays put); with them
  // its outline takes the drawn shape (measured: mean IoU 0.887 without, 0.938 with).
  const Rig& r = bcn();
  const shape::Outlines drawn = drawn_as(r.source);
  const Zones none;  // each part through its own cage only
  WarpOptions opt{true, 0.1, 0, Unfold::None};
  const Binding b = bind_st_warp(*r.mesh, r.parts, r.source, none, opt);
  const shape::Outlines plain = true_hulls(*r.mesh, r.parts, apply_st_warp(*r.mesh, b, r.source, none, opt));
  const shape::Outlines landed = true_hulls(*r.mesh, r.parts, apply_st_warp(*r.mesh, b, r.source, none, opt, &drawn));
  double plain_iou = 0, landed_iou = 0;
  for (size_t p = 0; p < drawn.items.size(); ++p) {
    const double a = polygon_iou(plain.find(drawn.items[p].name)->points, drawn.items[p].points);
    const double c = polygon_iou(landed.find(drawn.items[p].name)->points, drawn.items[p].points);
    // (A part whose outline already fits its vector may lose a little: its hull's few vertices
    // land on the drawn curve and the chords between them cut it.)
    EXPECT_GT(c, a - 0.02) << drawn.items[p].name;
    plain_iou += a / drawn.items.size(), landed_iou += c / drawn.items.size();
  }
  EXPECT_GT(landed_iou, plain_iou + 0.03) << "mean IoU without the outlines " << plain_iou << ", with " << landed_iou;
}

TEST(StWarp, ANeighbourThatTurnedFarPullsLess) {
  // The left upper arm turned 120 degrees: the chest vertices its zone reaches follow it less
  // with turn_fade; with no turn anywhere, turn_fade changes nothing.
  const Rig& r = bcn();
  shape::ShapeVectors raised = r.source, wider = r.source;
  for (auto& [name, v] : raised.items)
    if (name == "upper_arm_l") v.rotation += 2.1;
  for (auto& [name, v] : wider.items) v.width *= 1.3;
  auto warp = [&](const shape::ShapeVectors& target, double fade) {
    WarpOptions opt{true, 0.1, 0, Unfold::None};
    opt.turn_fade = fade;
    const Binding b = bind_st_warp(*r.mesh, r.parts, r.source, r.zones, opt);
    return std::pair{b, apply_st_warp(*r.mesh, b, target, r.zones, opt)};
  };
  const auto [b, paper] = warp(raised, 0);
  const auto faded = warp(raised, 4).second;
  const int chest = static_cast<int>(std::find(r.parts.names.begin(), r.parts.names.end(), "chest") - r.parts.names.begin());
  const int arm = static_cast<int>(std::find(r.parts.names.begin(), r.parts.names.end(), "upper_arm_l") - r.parts.names.begin());
  double moved_paper = 0, moved_faded = 0;
  int pulled = 0;
  for (size_t v = 0; v < r.mesh->vertex_count(); ++v)
    for (uint32_t i = b.first[v]; i < b.first[v + 1]; ++i)
      if (b.influences[i].part == chest && b.influences[i].other == arm && b.influences[i].pull > 0.5f) {
        moved_paper += glm::length(paper[v] - r.mesh->positions[v]);
        moved_faded += glm::length(faded[v] - r.mesh->positions[v]);
        ++pulled;
      }
  ASSERT_GT(pulled, 10);
  EXPECT_LT(moved_faded, 0.7 * moved_paper) << pulled << " chest vertices in the shoulder zone";
  EXPECT_LT(worst(warp(wider, 0).second, warp(wider, 4).second), 1e-6);
}

TEST(StWarp, OutlinesInSketchUnitsAreRefused) {
  // Outlines not fitted onto the mesh (LoadSketch fit = "none") would land parts anywhere.
  const Rig& r = bcn();
  shape::Outlines drawn = drawn_as(r.source);
  drawn.space = "user units";
  const WarpOptions opt;
  const Binding b = bind_st_warp(*r.mesh, r.parts, r.source, r.zones, opt);
  try {
    apply_st_warp(*r.mesh, b, r.source, r.zones, opt, &drawn);
    FAIL() << "expected an error";
  } catch (const std::runtime_error& e) {
    EXPECT_NE(std::string(e.what()).find("user units, not mesh space"), std::string::npos) << e.what();
  }
}

TEST(StWarp, MovedOrScaledTargetsMoveTheMeshTheSameWay) {
  const Rig& r = bcn();
  for (double border : {0.0, 0.03}) {
  WarpOptions opt{false, 0.1, border};
  const Binding b = bind_st_warp(*r.mesh, r.parts, r.source, r.zones, opt);
  shape::ShapeVectors moved = r.source, scaled = r.source;
  const glm::dvec2 shift{0.3, -0.2};
  for (auto& v : moved.items) v.vector.center += shift;
  for (auto& v : scaled.items) v.vector.center *= 1.5, v.vector.width *= 1.5, v.vector.height *= 1.5;
  const auto pm = apply_st_warp(*r.mesh, b, moved, r.zones, opt), ps = apply_st_warp(*r.mesh, b, scaled, r.zones, opt);
  for (size_t v = 0; v < pm.size(); ++v) {
    const glm::vec3 p = r.mesh->positions[v];
    ASSERT_LT(glm::length(pm[v] - (p + glm::vec3(shift.x, shift.y, 0))), 1e-5);
    ASSERT_LT(glm::length(glm::vec2(ps[v]) - 1.5f * glm::vec2(p)), 1e-5);
    ASSERT_FLOAT_EQ(ps[v].z, p.z);  // depth = "keep"
  }
  }
}

// One of Debian's meshes, embedded and warped (depth = "follow", no fold repair) with the named
// parts drawn `scale` times as broad and the rest as they are.
struct Widened {
  std::shared_ptr<Mesh> mesh;
  Parts parts;
  shape::ShapeVectors source;
  Binding binding;
  std::vector<glm::vec3> out;
  Widened(const std::string& model, const LoadOptions& axes, const std::vector<std::string>& widened, double scale) {
    mesh = load_mesh("/usr/share/assimp/models/" + model, axes);
    const anatomy::Anatomy an = anatomy::load_anatomy(kData + "humanoid16.anatomy");
    std::vector<std::string> warnings, names;
    parts = segment_by_heat(*mesh, an, embed_skeleton(*mesh, an, warnings), warnings);
    for (const auto& p : an.parts) names.push_back(p.name);
    const Zones zones = parse_zones(graph::read_file(kData + "humanoid16.zones"), "humanoid16.zones", names);
    source = bench::part_vectors(*mesh, parts);
    WarpOptions opt{true, 0.1};
    opt.unfold = Unfold::None;
    binding = bind_st_warp(*mesh, parts, source, zones, opt);
    shape::ShapeVectors target = source;
    for (auto& v : target.items)
      if (std::count(widened.begin(), widened.end(), v.name)) v.vector.width *= scale;
    out = apply_st_warp(*mesh, binding, target, zones, opt);
  }
  size_t part(const std::string& name) const { return std::find(parts.names.begin(), parts.names.end(), name) - parts.names.begin(); }
};

TEST(StWarp, ABootDrawnWiderMovesTheCalfInDepthNoFurtherThanTheBootItself) {
  // mrfixit's boots: a foot about as deep as it is broad, so depth = "follow" scales its depth with
  // its drawn width, about its centre well ahead of the calf. The calf's vertices that the foot's
  // zone pulls lie behind the whole foot; scaled about that centre they were thrown back by the
  // scale times the whole distance, a wedge behind the leg seen from the side.
  const Widened w("IQM/mrfixit.iqm", {"+y", "+x"}, {"foot_l", "foot_r"}, 1.5);
  const auto& mesh = w.mesh;
  const auto& parts = w.parts;
  const auto& out = w.out;
  const Binding& b = w.binding;
  for (const char* side : {"_l", "_r"}) {
    const auto foot = w.part(std::string("foot") + side), shin = w.part(std::string("shin") + side);
    ASSERT_TRUE(b.depth_is_girth[foot]) << side;
    double boot = 0, calf = 0;
    for (size_t v = 0; v < out.size(); ++v) {
      const double dz = std::abs(out[v].z - mesh->positions[v].z);
      if (parts.labels[v] == foot) boot = std::max(boot, dz);
      if (parts.labels[v] == shin) calf = std::max(calf, dz);
    }
    EXPECT_GT(boot, 0.1) << side;  // the boot did deepen (mrfixit is some 9 units tall)
    EXPECT_LE(calf, boot + 1e-6) << side;
  }
}

TEST(StWarp, AForearmThatReachesForwardDrawnFatIsFatFromTheSideAndReachesAsFar) {
  // human.zae's A-pose forearms reach forward from the elbow, so their depth is partly their
  // length. Drawn twice as broad, each is twice as thick from the side, about its own midline: its
  // wrist stays where it was in depth rather than moving forward with the scale.
  const Widened w("Collada/human.zae", {}, {"forearm_l", "forearm_r"}, 2);
  const auto& mesh = w.mesh;
  const auto& parts = w.parts;
  const auto& source = w.source;
  const auto& out = w.out;
  const Binding& b = w.binding;
  for (const char* side : {"_l", "_r"}) {
    const auto forearm = w.part(std::string("forearm") + side);
    ASSERT_TRUE(b.depth_is_girth[forearm]) << side;
    // The wrist: the tenth of the forearm's vertices nearest its hand.
    const shape::Vec2 hand = source.find(std::string("hand") + side)->center;
    std::vector<std::pair<double, size_t>> by_distance;
    for (size_t v = 0; v < mesh->vertex_count(); ++v)
      if (parts.labels[v] == forearm) by_distance.emplace_back(glm::length(shape::Vec2(mesh->positions[v].x, mesh->positions[v].y) - hand), v);
    std::sort(by_distance.begin(), by_distance.end());
    by_distance.resize(by_distance.size() / 10);
    auto depth = [&](const std::vector<glm::vec3>& at) {
      double lo = 1e9, hi = -1e9;
      for (const auto& [d, v] : by_distance) lo = std::min<double>(lo, at[v].z), hi = std::max<double>(hi, at[v].z);
      return std::pair(hi - lo, 0.5 * (lo + hi));
    };
    const auto [thick_before, middle_before] = depth(mesh->positions);
    const auto [thick_after, middle_after] = depth(out);
    EXPECT_GT(thick_after, 1.6 * thick_before) << side;              // thicker from the side
    EXPECT_LT(std::abs(middle_after - middle_before), 0.01) << side;  // within 1 cm of where it reached
  }
}

TEST(StWarp, APartWhoseTargetIsItsSourceStaysPutAwayFromItsZones) {
  const Rig& r = bcn();
  WarpOptions opt{true, 0.1};
  const Binding b = bind_st_warp(*r.mesh, r.parts, r.source, r.zones, opt);
  shape::ShapeVectors target = r.source;
  for (auto& v : target.items)
    if (v.name == "head") v.vector.width *= 1.6, v.vector.height *= 1.3;
  const auto out = apply_st_warp(*r.mesh, b, target, r.zones, opt);
  // A vertex that neither the head's cage nor a zone naming the head touches stays put.
  const int head = static_cast<int>(std::find(r.parts.names.begin(), r.parts.names.end(), "head") - r.parts.names.begin());
  auto touched_by_head = [&](size_t v) {
    for (uint32_t i = b.first[v]; i < b.first[v + 1]; ++i)
      if (b.influences[i].part == head || (b.influences[i].other == head && b.influences[i].pull > 0)) return true;
    return false;
  };
  int checked = 0;
  for (size_t v = 0; v < out.size(); ++v)
    if (!touched_by_head(v)) {
      ASSERT_LT(glm::length(out[v] - r.mesh->positions[v]), 1e-6) << r.parts.names[r.parts.labels[v]];
      ++checked;
    }
  EXPECT_GT(checked, 1000);
  // And the head did change.
  double moved = 0;
  for (size_t v = 0; v < out.size(); ++v)
    if (r.parts.labels[v] == head) moved = std::max<double>(moved, glm::length(out[v] - r.mesh->positions[v]));
  EXPECT_GT(moved, 0.02);
}

TEST(StWarp, FeatheredZoneBordersAreContinuous) {
  // Walk a point across the chest's neck zone border (t = 0.5, s in the zone): with feathering the
  // warped point moves smoothly; with the hard rule it jumps.
  const Rig& r = bcn();
  shape::ShapeVectors target = r.source;
  for (auto& v : target.items)
    if (v.name == "neck") v.vector.center += glm::dvec2(0.05, 0.04), v.vector.width *= 1.5;
  const shape::Cage chest(*r.source.find("chest"));
  const int turn = anatomical_turn("chest", r.source, r.zones);
  auto warp_line = [&](double feather) {
    Mesh line;
    Parts parts = r.parts;
    parts.labels.clear();
    const auto chest_id = static_cast<uint16_t>(std::find(parts.names.begin(), parts.names.end(), "chest") - parts.names.begin());
    for (int i = 0; i <= 200; ++i) {
      const double t = 0.3 + 0.4 * i / 200.0;  // across the border at 0.5
      const auto p = chest.from_st({0.75, std::fmod(t + turn, 8.0)});
      line.positions.emplace_back(p.x, p.y, 0);
      parts.labels.push_back(chest_id);
    }
    WarpOptions opt{false, feather};
    const Binding b = bind_st_warp(line, parts, r.source, r.zones, opt);
    return apply_st_warp(line, b, target, r.zones, opt);
  };
  auto biggest_step = [](const std::vector<glm::vec3>& p) {
    double s = 0;
    for (size_t i = 1; i < p.size(); ++i) s = std::max<double>(s, glm::length(p[i] - p[i - 1]));
    return s;
  };
  const double smooth = biggest_step(warp_line(0.1)), hard = biggest_step(warp_line(0.0));
  EXPECT_GT(hard, 4 * smooth) << "hard " << hard << " feathered " << smooth;
}

TEST(StWarp, ABorderBandBlendsTheWarpAcrossPartBorders) {
  // Parts drawn at different sizes pull the two sides of every border apart; blending the two
  // parts' warps over a band at the border closes the gap the paper's rule leaves.
  const Rig& r = bcn();
  const shape::ShapeVectors target = alternating(r.source, 0.8, 1.4);
  auto border_gap = [&](double border) {
    WarpOptions opt{false, 0.1, border, Unfold::None};
    const auto out = apply_st_warp(*r.mesh, bind_st_warp(*r.mesh, r.parts, r.source, r.zones, opt), target, r.zones, opt);
    double gap = 0;
    int edges = 0;
    for (const auto& t : r.mesh->triangles)
      for (auto [a, b] : {std::pair{t.x, t.y}, std::pair{t.y, t.z}, std::pair{t.z, t.x}})
        if (r.parts.labels[a] != r.parts.labels[b]) {
          const glm::vec3 da = out[a] - r.mesh->positions[a], db = out[b] - r.mesh->positions[b];
          gap += glm::length(da - db) / glm::length(r.mesh->positions[a] - r.mesh->positions[b]);
          ++edges;
        }
    return gap / edges;
  };
  const double paper = border_gap(0), banded = border_gap(0.05);
  EXPECT_LT(banded, 0.6 * paper) << "paper's rule " << paper << ", with a band " << banded;
}

TEST(StWarp, UnfoldRepairsTheFoldsTheWarpMakesAndNothingElse) {
  // Neighbouring parts drawn far apart in size fold the surface between them.
  const Rig& r = bcn();
  const shape::ShapeVectors target = alternating(r.source, 0.6, 1.6);
  auto warp = [&](Unfold unfold) {
    WarpOptions opt{true, 0.1, 0, unfold};
    return apply_st_warp(*r.mesh, bind_st_warp(*r.mesh, r.parts, r.source, r.zones, opt), target, r.zones, opt);
  };
  const auto folded = warp(Unfold::None), relaxed = warp(Unfold::All), kept = warp(Unfold::Outline);
  auto count = [&](const std::vector<glm::vec3>& p) {
    return flipped_triangles(*r.mesh, p, r.parts.labels, part_turns(*r.mesh, p, r.parts.labels, r.parts.names.size())).size();
  };
  const size_t before = count(folded), after = count(relaxed);
  ASSERT_GT(before, 20u);
  EXPECT_LT(after, before / 10) << before << " -> " << after;
  EXPECT_LT(count(kept), before / 10) << before << " -> " << count(kept);
  // Only vertices near a fold moved: within a few rings of a triangle the warp flipped.
  const FoldTopology topo = fold_topology(*r.mesh);
  std::vector<int> rings(topo.vertex_of.size(), -1);
  std::vector<uint32_t> frontier;
  for (uint32_t i : flipped_triangles(*r.mesh, folded, r.parts.labels, part_turns(*r.mesh, folded, r.parts.labels, r.parts.names.size())))
    for (uint32_t v : {r.mesh->triangles[i].x, r.mesh->triangles[i].y, r.mesh->triangles[i].z})
      if (rings[topo.weld[v]] < 0) rings[topo.weld[v]] = 0, frontier.push_back(topo.weld[v]);
  for (int ring = 1; !frontier.empty(); ++ring) {
    std::vector<uint32_t> next;
    for (uint32_t w : frontier)
      for (int k = topo.nb_first[w]; k < topo.nb_first[w + 1]; ++k)
        if (rings[topo.nb[k]] < 0) rings[topo.nb[k]] = ring, next.push_back(topo.nb[k]);
    frontier.swap(next);
  }
  size_t moved = 0, far = 0;
  for (size_t v = 0; v < folded.size(); ++v)
    if (glm::length(folded[v] - relaxed[v]) > 1e-6f) ++moved, far += rings[topo.weld[v]] > 12;
  EXPECT_GT(moved, 0u);
  EXPECT_EQ(far, 0u) << far << " of " << moved << " moved vertices are more than 12 rings from a fold";
  // Keeping outlines: vertices on a part's front-view outline keep their place in the front view
  // (they may move in depth) unless a fold on them persists: far fewer move than with "all".
  size_t on_outline = 0, kept_moved = 0, all_moved = 0;
  for (size_t p = 0; p < r.parts.names.size(); ++p) {
    std::vector<glm::dvec2> pts;
    std::vector<size_t> at;
    for (size_t v = 0; v < folded.size(); ++v)
      if (r.parts.labels[v] == p) pts.emplace_back(r.mesh->positions[v].x, r.mesh->positions[v].y), at.push_back(v);
    const auto hull = geometry::convex_hull(pts);
    for (size_t i = 0; i < pts.size(); ++i)
      if (std::find(hull.begin(), hull.end(), pts[i]) != hull.end()) {
        ++on_outline;
        kept_moved += glm::length(glm::vec2(kept[at[i]]) - glm::vec2(folded[at[i]])) > 1e-6f;
        all_moved += glm::length(glm::vec2(relaxed[at[i]]) - glm::vec2(folded[at[i]])) > 1e-6f;
      }
  }
  EXPECT_LT(2 * kept_moved, all_moved) << "of " << on_outline << " outline vertices, " << kept_moved << " moved keeping outlines, "
                                       << all_moved << " with all";
}

// How far `p` lies beyond the polygon along the ray from `c` through it: its distance from `c`
// less the furthest the ray meets the polygon's edges; 0 or less inside.
double beyond(const std::vector<glm::dvec2>& poly, glm::dvec2 c, glm::dvec2 p) {
  const glm::dvec2 d = p - c;
  const double r = glm::length(d);
  if (r <= 0) return 0;
  const glm::dvec2 u = d / r;
  double reach = 0;
  for (size_t i = 0, j = poly.size() - 1; i < poly.size(); j = i++) {
    const glm::dvec2 a = poly[j] - c, e = poly[i] - poly[j];
    const double den = u.x * e.y - u.y * e.x;
    if (std::abs(den) < 1e-15) continue;
    const double t = (a.x * e.y - a.y * e.x) / den, s = (a.x * u.y - a.y * u.x) / den;
    if (s >= 0 && s <= 1 && t > reach) reach = t;
  }
  return r - reach;
}

TEST(StWarp, TheFoldRepairKeepsEachPartWithinItsDrawing) {
  // Drawn outlines given: a vertex the repair moves ends inside its part's drawing, or no further
  // beyond it (along the direction from the drawing's centre) than the warp put it.
  const Rig& r = bcn();
  const shape::ShapeVectors target = alternating(r.source, 0.6, 1.6);
  const shape::Outlines drawn = drawn_as(target);
  auto warp = [&](Unfold unfold) {
    WarpOptions opt{true, 0.1, 0, unfold};
    return apply_st_warp(*r.mesh, bind_st_warp(*r.mesh, r.parts, r.source, r.zones, opt), target, r.zones, opt, &drawn);
  };
  const auto folded = warp(Unfold::None), repaired = warp(Unfold::All);
  size_t moved = 0, escaped = 0;
  double worst = 0;
  for (size_t v = 0; v < folded.size(); ++v) {
    if (glm::length(folded[v] - repaired[v]) < 1e-6f) continue;
    ++moved;
    const std::string& part = r.parts.names[r.parts.labels[v]];
    const shape::Outline& o = *drawn.find(part);
    const glm::dvec2 c = target.find(part)->center, now(repaired[v].x, repaired[v].y), was(folded[v].x, folded[v].y);
    // The repair knows the drawing at 720 directions, straight between them: it may differ from
    // the polygon by a fraction of a percent of the distance from the centre.
    const double over = beyond(o.points, c, now) - std::max(0.0, beyond(o.points, c, was));
    if (over > 0.005 * glm::length(now - c) + 1e-6) ++escaped, worst = std::max(worst, over);
  }
  EXPECT_GT(moved, 100u);
  EXPECT_EQ(escaped, 0u) << escaped << " of " << moved << " moved vertices went further out of their part's drawing than the warp"
                         << " put them, by up to " << worst;
}

TEST(FoldRepair, TheFoldsItReportsLeftAreTheOnesMetricsCounts) {
  // The repair's own count of the folds it leaves is what Metrics counts on its result, judged by
  // the parts' turns where the repair left them, and not by the turns its later repairs judged by
  // (judged so, it reported none left on all five of these, where Metrics counted 2 to 12, 28 in
  // all; 21 are left now). Neighbours drawn so far apart in size that folds are left.
  const Rig& r = bcn();
  const FoldTopology topo = fold_topology(*r.mesh);
  auto count = [&](const std::vector<glm::vec3>& p) {
    return flipped_triangles(*r.mesh, p, r.parts.labels, part_turns(*r.mesh, p, r.parts.labels, r.parts.names.size())).size();
  };
  const std::pair<double, double> sizes[] = {{0.2, 4.0}, {0.15, 6.0}, {0.1, 8.0}, {2.5, 0.3}, {5.0, 0.2}};
  for (const auto& [small, big] : sizes) {
    WarpOptions opt{true, 0.1, 0, Unfold::None};
    std::vector<glm::vec3> p =
        apply_st_warp(*r.mesh, bind_st_warp(*r.mesh, r.parts, r.source, r.zones, opt), alternating(r.source, small, big), r.zones, opt);
    const size_t before = count(p);
    const size_t left = relax_folds(*r.mesh, r.parts.labels, r.parts.names.size(), topo, {}, {}, p, Unfold::All);
    EXPECT_EQ(left, count(p)) << small << ", " << big << ": of " << before;
  }
}

TEST(FoldRepair, ACoarseCopyKeepsItsVerticesWhereTheyWereAndLocatesEveryOther) {
  const Rig& r = bcn();
  const FoldTopology topo = fold_topology(*r.mesh);
  const size_t W = topo.vertex_of.size();
  const std::vector<uint8_t> no_outline(W, 0);
  const Surface surface = make_surface(*r.mesh);
  EXPECT_TRUE(coarse_copy(*r.mesh, surface, r.parts.labels, topo, no_outline, W / 2).empty()) << "a copy not three times coarser is not made";
  const size_t target = W / 6;
  const CoarseCopy c = coarse_copy(*r.mesh, surface, r.parts.labels, topo, no_outline, target);
  ASSERT_FALSE(c.empty());
  EXPECT_NEAR(double(c.vertex.size()), double(target), 0.1 * target);
  for (size_t k = 0; k < c.vertex.size(); ++k) {
    EXPECT_EQ(c.rest.positions[k], r.mesh->positions[c.vertex[k]]);
    EXPECT_EQ(c.labels[k], r.parts.labels[c.vertex[k]]);
  }
  // Every welded vertex lies over one coarse triangle, near the point its coordinates there give:
  // exactly a kept vertex, and any other within a coarse edge or so.
  std::vector<int> times(W, 0);
  for (size_t h = 0; h + 1 < c.hosted_first.size(); ++h)
    for (uint32_t j = c.hosted_first[h]; j < c.hosted_first[h + 1]; ++j) {
      ++times[c.hosted[j]];
      EXPECT_EQ(c.host[c.hosted[j]], static_cast<int>(h));
    }
  size_t far = 0;
  double worst_kept = 0;
  std::vector<uint8_t> kept(W, 0);
  for (uint32_t v : c.vertex) kept[topo.weld[v]] = 1;
  for (size_t w = 0; w < W; ++w) {
    ASSERT_EQ(times[w], 1) << "welded vertex " << w;
    const glm::uvec3 t = c.rest.triangles[c.host[w]];
    const glm::vec3 b = c.bary[w];
    EXPECT_NEAR(b.x + b.y + b.z, 1.0f, 1e-5f);
    const glm::vec3 at = b.x * c.rest.positions[t.x] + b.y * c.rest.positions[t.y] + b.z * c.rest.positions[t.z];
    const double off = glm::length(at - r.mesh->positions[topo.vertex_of[w]]);
    if (kept[w]) worst_kept = std::max(worst_kept, off);
    else far += off > 2 * c.edge;
  }
  EXPECT_EQ(worst_kept, 0.0);
  EXPECT_LT(far, W / 100) << far << " of " << W << " vertices lie more than two coarse edges from the copy";
}

// Options that give the small BCN_Epileptic a coarse copy, of a sixth of its welded vertices.
WarpOptions with_coarse_copy(const Rig& r) {
  WarpOptions opt;
  opt.coarse_from = 0;
  opt.coarse_vertices = fold_topology(*r.mesh).vertex_of.size() / 6;
  return opt;
}

TEST(FoldRepair, ABindingWithItsCoarseCopyComesBackFromTheCacheAsItWas) {
  // The warp's binding is cached between sketch edits: read back, it holds the same coarse copy and
  // warps exactly as the one computed did.
  const Rig& r = bcn();
  const WarpOptions opt = with_coarse_copy(r);
  const Binding bound = bind_st_warp(*r.mesh, r.parts, r.source, r.zones, opt);
  ASSERT_FALSE(bound.coarse.empty());
  graph::Writer w;
  bound.serialize(w);
  graph::Reader in(w.bytes());
  const auto back = Binding::deserialize(in);
  EXPECT_EQ(back->coarse.vertex, bound.coarse.vertex);
  EXPECT_EQ(back->coarse.host, bound.coarse.host);
  EXPECT_EQ(back->coarse.edge, bound.coarse.edge);
  const shape::ShapeVectors target = alternating(r.source, 0.6, 1.6);
  EXPECT_EQ(apply_st_warp(*r.mesh, *back, target, r.zones, opt), apply_st_warp(*r.mesh, bound, target, r.zones, opt));
  // Cut short, it is refused as corrupt rather than read past its end; so is a copy whose vertex
  // lies over a triangle it does not have.
  graph::Reader cut(std::string_view(w.bytes()).substr(0, w.bytes().size() - 8));
  EXPECT_THROW(Binding::deserialize(cut), graph::CorruptData);
  Binding broken = bound;
  broken.coarse.host[0] = static_cast<int>(broken.coarse.rest.triangles.size()) + 5;
  graph::Writer bw;
  broken.serialize(bw);
  graph::Reader bin(bw.bytes());
  EXPECT_THROW(Binding::deserialize(bin), graph::CorruptData);
  // So is one whose vertex is influenced by a part it does not name (the warp trusts them).
  Binding stray = bound;
  stray.influences.back().other = static_cast<int16_t>(stray.parts.size());
  graph::Writer sw;
  stray.serialize(sw);
  graph::Reader sin(sw.bytes());
  EXPECT_THROW(Binding::deserialize(sin), graph::CorruptData);
}

// The repair keeps what of its terms the mesh alone sets from one edit to the next, in the
// binding (FoldTopology::terms): an edit after others warps exactly as the same edit on a binding
// fresh from the cache, and so do two edits at once on one binding (the second finds the memo
// held and makes its own). On BCN_Epileptic with a coarse copy, whose repair keeps its own.
TEST(FoldRepair, AnEditAfterOthersWarpsAsOnAFreshBinding) {
  const Rig& r = bcn();
  const WarpOptions opt = with_coarse_copy(r);
  const Binding used = bind_st_warp(*r.mesh, r.parts, r.source, r.zones, opt);
  ASSERT_FALSE(used.coarse.empty());
  graph::Writer w;
  used.serialize(w);
  const std::vector<shape::ShapeVectors> edits = {alternating(r.source, 0.6, 1.6), alternating(r.source, 1.5, 0.7),
                                                   alternating(r.source, 0.8, 1.3)};
  std::vector<std::vector<glm::vec3>> warm;
  for (const auto& target : edits) warm.push_back(apply_st_warp(*r.mesh, used, target, r.zones, opt));
  for (size_t k = 0; k < edits.size(); ++k) {
    graph::Reader in(w.bytes());
    const auto fresh = Binding::deserialize(in);
    EXPECT_EQ(apply_st_warp(*r.mesh, *fresh, edits[k], r.zones, opt), warm[k]) << "edit " << k;
  }
  std::vector<glm::vec3> a, b;
  std::thread other([&] { a = apply_st_warp(*r.mesh, used, edits[0], r.zones, opt); });
  b = apply_st_warp(*r.mesh, used, edits[1], r.zones, opt);
  other.join();
  EXPECT_EQ(a, warm[0]);
  EXPECT_EQ(b, warm[1]);
}

TEST(FoldRepair, ATriangleTreeFindsTheNearestPointsTriangleAndCoordinates) {
  const std::vector<glm::dvec3> points = {{0, 0, 0}, {1, 0, 0}, {0, 1, 0}, {5, 0, 0}, {6, 0, 0}, {5, 1, 0}};
  const std::vector<glm::uvec3> triangles = {{0, 1, 2}, {3, 4, 5}};
  const geometry::TriangleTree tree(points, triangles);
  const auto above = tree.nearest({0.25, 0.25, 2});
  EXPECT_EQ(above.triangle, 0);
  EXPECT_NEAR(above.bary.x, 0.5, 1e-9);
  EXPECT_NEAR(above.bary.y, 0.25, 1e-9);
  EXPECT_NEAR(above.bary.z, 0.25, 1e-9);
  const auto beyond = tree.nearest({7, -1, 0});  // nearest the second triangle's corner (6, 0, 0)
  EXPECT_EQ(beyond.triangle, 1);
  EXPECT_NEAR(beyond.bary.y, 1.0, 1e-9);
  EXPECT_FALSE(geometry::TriangleTree(points, {}).nearest({0, 0, 0}).triangle >= 0);
}

// A mesh as the shipped stwarp graph sets it up: humanoid16's parts by the embedding, its own
// vectors, the heavy sketch fitted onto it, and the shipped zones.
struct HeavySetUp {
  anatomy::Anatomy anatomy;
  Parts parts;
  shape::ShapeVectors source;
  bench::Sketch heavy;
  Zones zones;
};
HeavySetUp heavy_set_up(const Mesh& m) {
  HeavySetUp h;
  h.anatomy = anatomy::load_anatomy(kData + "humanoid16.anatomy");
  std::vector<std::string> warnings;
  h.parts = segment_by_heat(m, h.anatomy, embed_skeleton(m, h.anatomy, warnings), warnings);
  h.source = bench::part_vectors(m, h.parts);
  h.heavy = bench::sketch_on("heavy", m, h.parts, h.anatomy);
  std::vector<std::string> names;
  for (const auto& p : h.anatomy.parts) names.push_back(p.name);
  h.zones = parse_zones(graph::read_file(kData + "humanoid16.zones"), "humanoid16.zones", names);
  return h;
}

TEST(StWarp, SourceVectorsThatMissTheMeshsPartsAreNamed) {
  // The sketch's vectors given as the source (source and target swapped in a graph): the warp
  // pulled every part out of shape, and only Metrics' count of folds hinted at it.
  const Mesh& m = bench::human(0);
  const HeavySetUp h = heavy_set_up(m);
  const Binding own = bind_st_warp(m, h.parts, h.source, h.zones, {});
  EXPECT_TRUE(own.unfit.empty()) << own.unfit[0];
  const Binding swapped = bind_st_warp(m, h.parts, h.heavy.vectors, h.zones, {});
  EXPECT_GE(swapped.unfit.size(), 8u);
  std::string all;
  for (const auto& u : swapped.unfit) all += u + "\n";
  EXPECT_NE(all.find("upper_arm_l (its outline reaching 0.0"), std::string::npos) << all;
  EXPECT_NE(all.find("hand_l (its vector's centre outside its outline)"), std::string::npos) << all;
}

TEST(StWarp, OnAFineMeshTheFoldRepairLeavesNoFold) {
  // human.zae subdivided to 60K vertices and warped to the heavy sketch: the warp folds some
  // 1,300 triangles, in bands many edges wide, which the repair takes first on the binding's
  // coarse copy. The last five went only in a later repair after one that left as many as it
  // found (the repairs had stopped there).
  const Mesh& m = bench::human(1);
  const HeavySetUp h = heavy_set_up(m);
  const Parts& parts = h.parts;
  const shape::ShapeVectors& source = h.source;
  const bench::Sketch& heavy = h.heavy;
  const Zones& zones = h.zones;
  WarpOptions opt;
  const Binding binding = bind_st_warp(m, parts, source, zones, opt);
  ASSERT_FALSE(binding.coarse.empty()) << "a 60K-vertex mesh gets a coarse copy";
  EXPECT_NEAR(double(binding.coarse.vertex.size()), double(opt.coarse_vertices), 0.05 * opt.coarse_vertices);
  Mesh out = m;
  opt.unfold = Unfold::None;
  out.positions = apply_st_warp(m, binding, heavy.vectors, zones, opt, heavy.outlines.get());
  const Metrics folded = measure(m, out, parts, heavy.outlines.get(), &heavy.vectors);
  opt.unfold = Unfold::Outline;
  out.positions = apply_st_warp(m, binding, heavy.vectors, zones, opt, heavy.outlines.get());
  const Metrics repaired = measure(m, out, parts, heavy.outlines.get(), &heavy.vectors);
  EXPECT_GT(folded.flipped_triangles, 1000u);
  EXPECT_EQ(repaired.flipped_triangles, 0u) << "of " << folded.flipped_triangles;
  // 0.875 and 0.740 as shipped; 0.850 and 0.680 when a vertex could go anywhere inside its
  // part's drawing or no further from the drawing's centre than the warp put it (near the end of
  // a shin, out sideways), and 0.838 when what followed the copy could leave its part's drawing.
  EXPECT_GT(repaired.mean_iou, 0.865);
  EXPECT_GT(repaired.min_iou, 0.72);
  // The cartoon sketch on the same binding: its last fold was one the later repairs did not see
  // (they judge by the parts' turns after the first), left for Metrics to count. The folds are
  // judged last by the turns where the repairs left the parts, and it goes in depth alone.
  const bench::Sketch cartoon = bench::sketch_on("cartoon", m, parts, h.anatomy);
  out.positions = apply_st_warp(m, binding, cartoon.vectors, zones, opt, cartoon.outlines.get());
  EXPECT_EQ(measure(m, out, parts, cartoon.outlines.get(), &cartoon.vectors).flipped_triangles, 0u);
}

TEST(FoldRepair, ABindingsCoarseCopyIsMadeForAFineMeshAndIsAtMostAThirdOfIt) {
  // A mesh of fewer welded vertices than `coarse_from` gets no copy (its folds are repaired on
  // itself); one just over gets a copy of a third of its vertices, not of `coarse_vertices`,
  // which would be too near its own size to take its folds' bands in fewer rounds.
  const Rig& r = bcn();
  const size_t W = fold_topology(*r.mesh).vertex_of.size();
  WarpOptions opt;
  EXPECT_TRUE(bind_st_warp(*r.mesh, r.parts, r.source, r.zones, opt).coarse.empty()) << W << " welded vertices";
  opt.coarse_from = W;
  opt.coarse_vertices = W;
  const Binding b = bind_st_warp(*r.mesh, r.parts, r.source, r.zones, opt);
  EXPECT_NEAR(double(b.coarse.vertex.size()), W / 3.0, 0.1 * W / 3.0);
  opt.coarse_from = W + 1;
  EXPECT_TRUE(bind_st_warp(*r.mesh, r.parts, r.source, r.zones, opt).coarse.empty());
}

TEST(FoldRepair, AFineMeshsCoarseCopyKeepsItsVerticesWhereTheSurfaceBends) {
  // The fine mesh's vertices follow the copy's repair from the copy's surface; where the copy had
  // made a hand a mitten, those over the fingers folded as they followed it (the heavy sketch at
  // 104K vertices: 1,769 folds left by the carry, 733 with the copy kept where the surface bends).
  // Spread evenly, each part's share of the copy's vertices was about its share of the surface.
  const Mesh& m = bench::human(1);
  const HeavySetUp h = heavy_set_up(m);
  const Binding b = bind_st_warp(m, h.parts, h.source, h.zones, {});
  ASSERT_FALSE(b.coarse.empty());
  std::map<std::string, double> area, kept;
  double total = 0;
  for (const auto& t : m.triangles) {
    const double a = 0.5 * glm::length(glm::cross(m.positions[t.y] - m.positions[t.x], m.positions[t.z] - m.positions[t.x]));
    area[h.parts.names[h.parts.labels[t.x]]] += a, total += a;
  }
  for (uint16_t l : b.coarse.labels) kept[h.parts.names[l]] += 1.0 / double(b.coarse.labels.size());
  for (const char* part : {"hand_l", "hand_r", "foot_l", "foot_r", "head"})
    EXPECT_GT(kept[part], 2 * area[part] / total) << part << ": " << kept[part] << " of the copy's vertices, " << area[part] / total << " of the surface";
  for (const char* part : {"chest", "thigh_l", "thigh_r"})
    EXPECT_LT(kept[part], area[part] / total) << part;
}

TEST(StWarp, AThinArmDrawnThickKeepsFillingItsDrawingThroughTheFoldRepair) {
  // BLEND/HUMAN.blend: a low-poly figure whose arms hug its body, on the heroic sketch's thick
  // arms. The warp folds the upper arms against the chest; repaired toward their rest shapes,
  // they fell back to near their rest width (IoU 0.59 and 0.61, from 0.88 after the warp); their
  // outlines, released by the folds, now still pull toward the drawing.
  const auto m = load_mesh("/usr/share/assimp/models/BLEND/HUMAN.blend", {"+z", "-y"});
  const anatomy::Anatomy an = anatomy::load_anatomy(kData + "humanoid16.anatomy");
  std::vector<std::string> warnings;
  const Parts parts = segment_by_heat(*m, an, embed_skeleton(*m, an, warnings), warnings);
  const shape::ShapeVectors source = bench::part_vectors(*m, parts);
  const bench::Sketch heroic = bench::sketch_on("heroic", *m, parts, an);
  std::vector<std::string> names;
  for (const auto& p : an.parts) names.push_back(p.name);
  const Zones zones = parse_zones(graph::read_file(kData + "humanoid16.zones"), "humanoid16.zones", names);
  WarpOptions opt;
  const Binding binding = bind_st_warp(*m, parts, source, zones, opt);
  Mesh out = *m;
  out.positions = apply_st_warp(*m, binding, heroic.vectors, zones, opt, heroic.outlines.get());
  const Metrics got = measure(*m, out, parts, heroic.outlines.get(), &heroic.vectors);
  EXPECT_EQ(got.flipped_triangles, 0u);
  for (const auto& part : got.parts)
    if (part.part.rfind("upper_arm", 0) == 0) {
      EXPECT_GT(part.iou, 0.66) << part.part;  // 0.695 and 0.70
    }
  EXPECT_GT(got.mean_iou, 0.845);  // 0.833 before
}

TEST(StWarp, ADrawingsBoundLooksUpDirectionsWithoutTrigonometry) {
  // The pseudo-angle the repair's bound is indexed by goes round with the angle and back.
  double last = -1;
  for (int k = 0; k < 360; ++k) {
    const double a = DrawnBound::around({std::cos(k * M_PI / 180), std::sin(k * M_PI / 180)});
    EXPECT_GT(a, last) << k;
    last = a;
    EXPECT_NEAR(DrawnBound::around(DrawnBound::direction(a)), a, 1e-12) << k;
  }
  // A circle of radius 2 reaches 2 in every direction.
  DrawnBound circle;
  circle.centre = {1, -1};
  circle.radius.assign(DrawnBound::kAngles, 2.0f);
  EXPECT_NEAR(circle.reach_toward({4, 3}), 2.0, 1e-6);
}

TEST(Zones, LookupWrapsThroughZero) {
  const TRange wrap{7.5, 0.5}, plain{1, 2.5};
  EXPECT_TRUE(wrap.contains(7.9));
  EXPECT_TRUE(wrap.contains(0.2));
  EXPECT_FALSE(wrap.contains(4));
  EXPECT_NEAR(wrap.depth(0.0), 0.5, 1e-12);
  EXPECT_NEAR(wrap.depth(1.0), -0.5, 1e-12);
  EXPECT_NEAR(plain.depth(1.75), 0.75, 1e-12);
  const Zones z = parse_zones("format 1\nzone chest neck s 0.5 1 t 7.5 8 t 0 0.5 with neck\n", "z.zones", {"chest", "neck"});
  EXPECT_TRUE(z.zones[0].contains(0.7, 7.8));
  EXPECT_TRUE(z.zones[0].contains(0.7, 0.3));
  EXPECT_FALSE(z.zones[0].contains(0.3, 0.3));  // s below the zone
}

TEST(Zones, ShippedHumanoidZonesParse) {
  const Rig& r = bcn();
  EXPECT_GT(r.zones.zones.size(), 20u);
}

std::string zone_error(const std::string& text) {
  return test::error_of([&] { parse_zones(text, "c.zones", {"chest", "neck", "upper_arm_l"}); });
}

TEST(Zones, ErrorsCiteFileAndLine) {
  EXPECT_EQ(zone_error("format 1\nzone chest a s 0 1 t 0 1 with nek\n"), "c.zones:2: unknown part 'nek'; did you mean 'neck'?");
  EXPECT_EQ(zone_error("format 1\nzone chest a s 0.5 1 t 0 1 with neck\n\nzone chest b s 0 0.8 t 0.5 2 with upper_arm_l\n"),
            "c.zones:4: zone 'b' of part 'chest' overlaps zone 'a' (line 2)");
  EXPECT_EQ(zone_error("format 1\nzone chest a s 0 1 t 0 9 with neck\n"), "c.zones:2: t range must lie in [0, 8]");
  EXPECT_EQ(zone_error("format 1\nzone chest a s -1 1 t 0 1 with neck\n"), "c.zones:2: s range must lie in [0, inf) with lo <= hi");
  EXPECT_EQ(zone_error("format 1\nzone chest a s 0 1 t 7.5 0.5 with neck\nzone chest b s 0 1 t 0.2 1 with upper_arm_l\n"),
            "c.zones:3: zone 'b' of part 'chest' overlaps zone 'a' (line 2)");
  EXPECT_EQ(zone_error("format 1\nzone chest a s 0 1 t 0 1\n"), "c.zones:2: a zone needs 'with PART': the part that also pulls on it");
  // What strtod also reads is no number here: a NaN bound passed every range check, since no
  // comparison with it holds.
  for (const char* w : {"nan", "inf", "0x1", "1e999"})
    EXPECT_EQ(zone_error(std::string("format 1\nzone chest a s 0 ") + w + " t 0 1 with neck\n"),
              std::string("c.zones:2: expected a number, found '") + w + "'");
  // A byte order mark (Windows Notepad) is not text.
  EXPECT_EQ(zone_error("\xEF\xBB\xBF" "format 1\nzone chest a s 0 1 t 0 1 with neck\n"), "no error");
}

}  // namespace
}  // namespace scaffold::deform
