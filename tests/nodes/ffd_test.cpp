// scaffold — tests. SPDX-License-Identifier: MIT
// BuildLattice and FFD: the lattice follows its vector, Newton inversion round-trips, identity
// targets leave the mesh unchanged, and moved targets move it.
#include <gtest/gtest.h>

#include <random>

#include "graph/atomic_file.h"
#include "nodes/deform/lattice.h"
#include "nodes/mesh/heat.h"
#include "nodes/mesh/mesh_io.h"
#include "nodes/mesh/segment.h"
#include "nodes/shape/fit.h"
#include "nodes/shape/st_space.h"

namespace scaffold::deform {
namespace {

TEST(BuildLattice, BoundaryPointsLieOnTheVectorsOutline) {
  shape::ShapeVector v;
  v.center = {1, 2};
  v.width = 0.5;
  v.height = 1.5;
  v.rotation = 0.4;
  v.weights = {0.3, 0.3, 0.4};
  for (auto [nx, ny] : {std::pair{5, 5}, std::pair{3, 7}, std::pair{8, 4}}) {
    const Lattice l = build_lattice("arm", v, nx, ny, 2, 0);
    const shape::Cage cage(v);
    for (int i = 0; i < nx; ++i)
      for (int j : {0, ny - 1}) EXPECT_NEAR(cage.to_st(l.at(i, j)).s, 1.0, 1e-9) << nx << "x" << ny;
    for (int j = 0; j < ny; ++j)
      for (int i : {0, nx - 1}) EXPECT_NEAR(cage.to_st(l.at(i, j)).s, 1.0, 1e-9);
    // The top row's middle is the axis's end (t = 0) when nx is odd.
    if (nx % 2) {
      EXPECT_LT(glm::length(l.at(nx / 2, 0) - cage.from_st({1, 0})), 1e-9);
    }
    // Interior points inside the cage.
    for (int j = 1; j < ny - 1; ++j)
      for (int i = 1; i < nx - 1; ++i) EXPECT_LT(cage.to_st(l.at(i, j)).s, 1.0);
  }
  EXPECT_THROW(build_lattice("x", v, 1, 5, 2, 0), std::invalid_argument);
}

TEST(FFD, NewtonInversionRoundTrips) {
  shape::ShapeVector v;
  v.width = 2, v.height = 3, v.rotation = 0.3, v.weights = {0.2, 0.5, 0.3};
  const Lattice l = build_lattice("p", v, 5, 5, 2, 0);
  std::mt19937 rng(5);
  std::uniform_real_distribution<double> u01(0, 1);
  for (int k = 0; k < 500; ++k) {
    const double u = u01(rng), w = u01(rng);
    const glm::dvec2 p = evaluate_net(l, u, w);
    double gu = 0, gv = 0;
    ASSERT_TRUE(invert_net(l, p, gu, gv));
    ASSERT_LT(glm::length(evaluate_net(l, gu, gv) - p), 1e-9);
    ASSERT_NEAR(gu, u, 1e-6);
    ASSERT_NEAR(gv, w, 1e-6);
  }
}

TEST(FFD, APointBeyondTheLatticeTakesItsNearestPoint) {
  // Beyond a lattice's corner, where the net does not reach: the inversion says so, and gives the
  // net's nearest point over its domain, as a dense search finds it.
  shape::ShapeVector v;
  v.width = 2, v.height = 3, v.rotation = 0.3, v.weights = {0, 0, 1};  // a circle: corners cut in
  const Lattice l = build_lattice("p", v, 5, 5, 2, 0);
  for (const glm::dvec2 p : {glm::dvec2(1.4, -1.9), glm::dvec2(-1.6, 1.7), glm::dvec2(0.1, -2.6)}) {
    double u = 0, w = 0;
    EXPECT_FALSE(invert_net(l, p, u, w));
    double best = 1e300;
    for (int a = 0; a <= 600; ++a)
      for (int b = 0; b <= 600; ++b) best = std::min(best, glm::length(evaluate_net(l, -0.25 + 1.5 * a / 600, -0.25 + 1.5 * b / 600) - p));
    EXPECT_NEAR(glm::length(evaluate_net(l, u, w) - p), best, 1e-4) << p.x << ", " << p.y;
  }
}

TEST(FFD, ALatticesBoxHoldsItsNetOverTheWholeDomain) {
  // bind_ffd skips a neighbour's lattice for a vertex well outside this box, so the box must hold
  // every point the inversion could give, lattices of any divisions and shapes alike.
  std::mt19937 rng(11);
  std::uniform_real_distribution<double> u01(0, 1), dom(-0.25, 1.25);
  for (int k = 0; k < 20; ++k) {
    shape::ShapeVector v;
    v.center = {u01(rng) * 4 - 2, u01(rng) * 4 - 2};
    v.width = 0.2 + 2 * u01(rng), v.height = 0.2 + 2 * u01(rng), v.rotation = 6.3 * u01(rng);
    const double a = u01(rng), b = u01(rng) * (1 - a);
    v.weights = {a, b, 1 - a - b};
    const int nx = 2 + k % 7, ny = 2 + (k * 3) % 9;
    const Lattice l = build_lattice("p", v, nx, ny, 2, 0);
    glm::dvec2 lo, hi;
    net_bounds(l, lo, hi);
    for (int i = 0; i < 2000; ++i) {
      const glm::dvec2 q = evaluate_net(l, dom(rng), dom(rng));
      ASSERT_TRUE(q.x >= lo.x && q.y >= lo.y && q.x <= hi.x && q.y <= hi.y) << nx << "x" << ny;
    }
  }
}

struct Human {
  std::shared_ptr<Mesh> mesh;
  Parts parts;
  shape::ShapeVectors vectors;
};
const Human& human() {
  static const Human h = [] {
    Human r;
    r.mesh = load_mesh("/usr/share/assimp/models/Collada/human.zae");
    const auto an = anatomy::load_anatomy(std::string(SCAFFOLD_SOURCE_DIR) + "/nodes/anatomy/humanoid16.anatomy");
    std::vector<std::string> w;
    r.parts = segment_by_heat(*r.mesh, an,
                              load_joints(graph::read_file(std::string(SCAFFOLD_SOURCE_DIR) + "/graphs/human.joints.json"), "j"), w);
    for (const auto& o : part_hulls(*r.mesh, r.parts, 64).items) {
      shape::FitOptions opt;
      opt.direction = o.direction;
      r.vectors.items.push_back({o.name, shape::fit_shape_vector(o.points, opt)});
    }
    return r;
  }();
  return h;
}

Lattices lattices(const shape::ShapeVectors& vs) {
  Lattices out;
  for (const auto& [n, v] : vs.items) out.items.push_back(build_lattice(n, v, 5, 5, 2, 0));
  return out;
}

TEST(FFD, IdentityTargetsLeaveTheMeshUnchanged) {
  const Human& h = human();
  const Lattices src = lattices(h.vectors);
  const FfdBinding b = bind_ffd(*h.mesh, h.parts, src);
  const auto out = apply_ffd(*h.mesh, h.parts, b, src);
  double worst = 0;
  for (size_t v = 0; v < out.size(); ++v) worst = std::max<double>(worst, glm::length(out[v] - h.mesh->positions[v]));
  EXPECT_LT(worst, 1e-6);
  // Nearly every vertex inverts exactly into its own part's lattice; the few that lie where the
  // lattice's polynomial does not reach carry their residual (see FfdBinding).
  EXPECT_LT(b.unconverged, h.mesh->vertex_count() / 50);
}

TEST(FFD, SourceLatticesThatAreNotTheMeshsOwnLeaveMuchOfItOutside) {
  // What FFD's warning tells apart (a twentieth of the vertices outside their own lattice: the
  // source is not the mesh's own, as when source and target are swapped): the mesh's own vectors
  // leave under a fiftieth outside (above), vectors each moved sideways by half their width, as a
  // sketch's may sit, over a twentieth.
  const Human& h = human();
  shape::ShapeVectors moved = h.vectors;
  for (auto& [n, v] : moved.items) v.center.x += 0.5 * v.width;
  EXPECT_GT(bind_ffd(*h.mesh, h.parts, lattices(moved)).unconverged, h.mesh->vertex_count() / 20);
}

TEST(FFD, TranslatedTargetsTranslateTheMesh) {
  const Human& h = human();
  shape::ShapeVectors moved = h.vectors;
  for (auto& v : moved.items) v.vector.center += glm::dvec2(0.1, -0.05);
  const Lattices src = lattices(h.vectors), dst = lattices(moved);
  const FfdBinding b = bind_ffd(*h.mesh, h.parts, src);
  const auto out = apply_ffd(*h.mesh, h.parts, b, dst);
  for (size_t v = 0; v < out.size(); ++v) ASSERT_LT(glm::length(out[v] - (h.mesh->positions[v] + glm::vec3(0.1f, -0.05f, 0))), 1e-4);
}

TEST(FFD, ALatticeTurnedAHairMovesNoVertexFar) {
  // A source fitted a hair differently (one part turned a hundredth of a degree, as a mesh
  // exported again may give) must not make a vertex jump. Where the chest's hull reaches past its lattice's corners, the inversion
  // finds no root; it used to end wherever Newton's last step left it, and a vertex there moved
  // by centimetres between such edits.
  const Human& h = human();
  shape::ShapeVectors turned = h.vectors, target = h.vectors;
  for (auto& [name, v] : target.items) v.width *= 1.3, v.height *= 1.1;
  for (auto& [name, v] : turned.items)
    if (name == "chest") v.rotation += 1.7e-4;
  const auto a = apply_ffd(*h.mesh, h.parts, bind_ffd(*h.mesh, h.parts, lattices(h.vectors)), lattices(target));
  const auto b = apply_ffd(*h.mesh, h.parts, bind_ffd(*h.mesh, h.parts, lattices(turned)), lattices(target));
  double worst = 0;
  for (size_t v = 0; v < a.size(); ++v) worst = std::max<double>(worst, glm::length(a[v] - b[v]));
  EXPECT_LT(worst, 5e-4);  // metres, on a figure 1.7 m tall (before: 15 mm)
}

}  // namespace
}  // namespace scaffold::deform

#include "nodes/deform/folds.h"
#include "nodes/deform/metrics.h"

namespace scaffold::deform {
namespace {

TEST(Metrics, PolygonIoU) {
  const std::vector<glm::dvec2> a = {{0, 0}, {2, 0}, {2, 2}, {0, 2}}, b = {{1, 0}, {3, 0}, {3, 2}, {1, 2}};
  EXPECT_NEAR(polygon_iou(a, a), 1.0, 1e-9);
  EXPECT_NEAR(polygon_iou(a, b), 1.0 / 3.0, 0.01);  // overlap 2 of a union of 6
  const std::vector<glm::dvec2> far = {{10, 10}, {11, 10}, {11, 11}};
  EXPECT_NEAR(polygon_iou(a, far), 0.0, 1e-9);
}

TEST(Metrics, AnUndeformedMeshScoresPerfectly) {
  const Human& h = human();
  const shape::Outlines hulls = part_hulls(*h.mesh, h.parts, 64);
  const Metrics m = measure(*h.mesh, *h.mesh, h.parts, &hulls, &h.vectors);
  EXPECT_NEAR(m.mean_iou, 1.0, 0.01);
  EXPECT_EQ(m.flipped_triangles, 0u);
  EXPECT_NEAR(m.stretch_max, 1.0, 1e-9);
  EXPECT_NEAR(m.border_dihedral_max, 0.0, 1e-6);
  EXPECT_GT(m.border_edges, 100u);
  for (const auto& p : m.parts) EXPECT_LT(p.center_error, 1e-6) << p.part;
  // Pushing one vertex through the opposite edge flips its triangle and stretches its edges.
  Mesh quad;
  quad.positions = {{0, 0, 0}, {1, 0, 0}, {1, 1, 0}, {0, 1, 0}};
  quad.triangles = {{0, 1, 2}, {0, 2, 3}};
  Parts two;
  two.names = {"a", "b"};
  two.labels = {0, 0, 1, 1};
  two.weights = {1, 0, 1, 0, 0, 1, 0, 1};
  Mesh pushed = quad;
  pushed.positions[1] = {-1, 2, 0};  // across the diagonal 0-2
  const Metrics q = measure(quad, pushed, two, nullptr, nullptr);
  EXPECT_EQ(q.flipped_triangles, 1u);
  EXPECT_GT(q.stretch_max, 2.0);
}

TEST(Metrics, APartTurnedWithItsTargetMatchesIt) {
  // The whole character turned 80 degrees in the front view, and every target vector with it (as
  // a sketch of the character lying down would have them): each part lies on its target, so
  // Metrics must find it there, with its axis along the part, not across it.
  const Human& h = human();
  const double a = 80 * M_PI / 180, c = std::cos(a), s = std::sin(a);
  auto turn = [&](glm::dvec2 p) { return glm::dvec2(c * p.x - s * p.y, s * p.x + c * p.y); };
  Mesh turned = *h.mesh;
  for (auto& p : turned.positions) {
    const glm::dvec2 q = turn({p.x, p.y});
    p.x = static_cast<float>(q.x), p.y = static_cast<float>(q.y);
  }
  shape::ShapeVectors targets = h.vectors;
  for (auto& [name, v] : targets.items) v.center = turn(v.center), v.rotation += a;
  const Metrics m = measure(*h.mesh, turned, h.parts, nullptr, &targets);
  for (const auto& p : m.parts) {
    EXPECT_LT(p.rotation_error, 2.0) << p.part;
    EXPECT_LT(p.size_error, 0.02) << p.part;
    EXPECT_LT(p.center_error, 0.01) << p.part;
  }
}

TEST(Metrics, ATriangleBetweenPartsMayTurnWithEither) {
  // A triangle facing +x, turned half round about the view axis: flipped for a part that did not
  // turn, not for one that turned with it. Between two such parts it counts as flipped only if
  // it is flipped for both.
  Mesh tri;
  tri.positions = {{0, 0, 0}, {0, 1, 0}, {0, 0, 1}};
  tri.triangles = {{0, 1, 2}};
  std::vector<glm::vec3> turned = tri.positions;
  for (auto& p : turned) p = glm::vec3(-p.x, -p.y, p.z);
  const std::vector<double> still_and_half = {0, M_PI}, both_still = {0, 0};
  EXPECT_TRUE(flipped_triangles(tri, turned, {0, 0, 1}, still_and_half).empty());
  EXPECT_EQ(flipped_triangles(tri, turned, {0, 0, 1}, both_still).size(), 1u);
  EXPECT_EQ(flipped_triangles(tri, turned, {0, 0, 0}, still_and_half).size(), 1u);
  EXPECT_TRUE(flipped_triangles(tri, turned, {1, 1, 1}, still_and_half).empty());
}

}  // namespace
}  // namespace scaffold::deform

#include "nodes/deform/skin_baseline.h"

namespace scaffold::deform {
namespace {

TEST(SkinBaseline, IdentityKeepsAndTranslationMovesTheMesh) {
  const Human& h = human();
  const auto same = skin_baseline(*h.mesh, h.parts, h.vectors, h.vectors);
  for (size_t v = 0; v < same.size(); ++v) ASSERT_LT(glm::length(same[v] - h.mesh->positions[v]), 1e-5);
  shape::ShapeVectors moved = h.vectors;
  for (auto& v : moved.items) v.vector.center += glm::dvec2(-0.2, 0.1);
  const auto out = skin_baseline(*h.mesh, h.parts, h.vectors, moved);
  for (size_t v = 0; v < out.size(); ++v) ASSERT_LT(glm::length(out[v] - (h.mesh->positions[v] + glm::vec3(-0.2f, 0.1f, 0))), 1e-5);
}

}  // namespace
}  // namespace scaffold::deform
