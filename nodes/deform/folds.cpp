// scaffold — deformation library. SPDX-License-Identifier: MIT
#include "nodes/deform/folds.h"

#include "nodes/geometry/hull.h"
#include "nodes/geometry/triangle_tree.h"
#include "nodes/geometry/decimate.h"
#include "nodes/mesh/surface.h"

#include <Eigen/Core>
#include <algorithm>
#include <cmath>
#include <cstring>
#include <limits>
#include <memory>
#include <mutex>
#include <numeric>

namespace scaffold::deform {

namespace {
// Each part's vertex count and the mean of its vertices' x and y in `positions`. Vertices come in
// runs of one part: each sum is held in registers along a run and stored when the part changes
// (the same additions in the same order as summing into the part's slot, without a store and
// reload of the slot at every vertex, which was most of the time).
struct Centres {
  std::vector<glm::dvec2> mean;
  std::vector<size_t> count;
};
Centres centres(const std::vector<glm::vec3>& positions, const std::vector<uint16_t>& labels, size_t P) {
  Centres c{std::vector<glm::dvec2>(P, glm::dvec2(0)), std::vector<size_t>(P, 0)};
  const size_t V = positions.size();
  for (size_t v = 0; v < V;) {
    const uint16_t p = labels[v];
    glm::dvec2 a = c.mean[p];
    size_t k = c.count[p];
    for (; v < V && labels[v] == p; ++v) a += glm::dvec2(positions[v]), ++k;
    c.mean[p] = a, c.count[p] = k;
  }
  for (size_t p = 0; p < P; ++p)
    if (c.count[p]) c.mean[p] /= double(c.count[p]);
  return c;
}

// part_turns, with the parts' centres at rest given (`rest`, of original.positions). The sums
// are over each rest offset from its part's centre against the deformed position itself: the
// rest offsets sum to nothing, so the deformed centre would take nothing away, and finding it was
// a pass over every vertex at each of the edit's four judgements (on heavy.svg at 104K vertices,
// 0.3 ms of the edit; the warped positions the same bit for bit on the four sketches at the four
// sizes, and the folds judged the same).
std::vector<double> turns_from(const Mesh& original, const Centres& rest, const std::vector<glm::vec3>& deformed,
                               const std::vector<uint16_t>& labels, size_t P) {
  const size_t V = original.vertex_count();
  std::vector<double> dot(P, 0), cross(P, 0), turn(P, 0);
  for (size_t v = 0; v < V;) {
    const uint16_t p = labels[v];
    const glm::dvec2 m0 = rest.mean[p];
    double d = dot[p], c = cross[p];
    for (; v < V && labels[v] == p; ++v) {
      const glm::dvec2 a = glm::dvec2(original.positions[v]) - m0, b = glm::dvec2(deformed[v]);
      d += a.x * b.x + a.y * b.y;
      c += a.x * b.y - a.y * b.x;
    }
    dot[p] = d, cross[p] = c;
  }
  for (size_t p = 0; p < P; ++p) turn[p] = std::atan2(cross[p], dot[p]);
  return turn;
}
}  // namespace

std::vector<double> part_turns(const Mesh& original, const std::vector<glm::vec3>& deformed, const std::vector<uint16_t>& labels,
                               size_t P) {
  return turns_from(original, centres(original.positions, labels, P), deformed, labels, P);
}

namespace {
// A triangle's normal at rest, not normalised: the flip test's.
glm::vec3 normal(const glm::vec3* positions, glm::uvec3 t) {
  const glm::vec3 a = positions[t.x];
  return glm::cross(positions[t.y] - a, positions[t.z] - a);
}

// The flip test, with each part's turn as its cosine and sine. It runs on every triangle after a
// warp and after a carry, and on the triangles around the folds at every round, so it reads
// through raw pointers (`deformed` is changed in place, never resized, while a test lives), and
// the rest normals are always at hand (FoldTopology's, or made here), which keeps a branch and
// its registers out of the scans.
struct FlipTest {
  const glm::uvec3* triangles;
  const glm::vec3* rest_normal;  // per triangle, not normalised
  const glm::vec3* deformed;
  const uint16_t* labels;
  std::vector<glm::dvec2> turn;      // per part: its turn's cosine and sine
  std::vector<glm::vec3> own_normals;  // when not given
  FlipTest(const Mesh& o, const std::vector<glm::vec3>& d, const std::vector<uint16_t>& l, const std::vector<double>& turns,
           const std::vector<glm::vec3>* normals = nullptr)
      : triangles(o.triangles.data()), deformed(d.data()), labels(l.data()) {
    if (!normals || normals->size() != o.triangles.size()) {
      own_normals.resize(o.triangles.size());
      for (size_t i = 0; i < own_normals.size(); ++i) own_normals[i] = normal(o.positions.data(), o.triangles[i]);
      normals = &own_normals;
    }
    rest_normal = normals->data();
    for (double t : turns) turn.emplace_back(std::cos(t), std::sin(t));
  }
  FlipTest(const FlipTest&) = delete;
  // The dot product of the new normal `n1` with the rest normal `n0` turned by part p's turn.
  [[gnu::always_inline]] double dot(int p, glm::vec3 n0, glm::vec3 n1) const {
    const glm::dvec2 r = turn[p];
    const double rx = r.x * n0.x - r.y * n0.y, ry = r.y * n0.x + r.x * n0.y;
    return rx * n1.x + ry * n1.y + double(n0.z) * n1.z;
  }
  // Flipped under the turn of every part its vertices belong to: a triangle between an arm that
  // turned and a chest that did not may turn with either. Flipped under a turn: the normal turned
  // more than a right angle from the rest normal turned so.
  [[gnu::always_inline]] bool operator()(uint32_t i) const {
    const glm::uvec3 t = triangles[i];
    const glm::vec3 a1 = deformed[t.x];
    const glm::vec3 n0 = rest_normal[i];
    const glm::vec3 n1 = glm::cross(deformed[t.y] - a1, deformed[t.z] - a1);
    const int p0 = labels[t.x], p1 = labels[t.y], p2 = labels[t.z];
    return !(dot(p0, n0, n1) >= 0) && (p1 == p0 || !(dot(p1, n0, n1) >= 0)) && (p2 == p0 || p2 == p1 || !(dot(p2, n0, n1) >= 0));
  }
  // The same test, and whether its outcome could change were the part's turn to change by up to
  // `k` radians: turning the rest normal about z by d moves its dot product with the new normal by
  // at most |d| times the two normals' lengths in xy, so the outcome holds while the dot product
  // is further from 0 than that. A triangle in more than one part is always `near`.
  [[gnu::always_inline]] bool operator()(uint32_t i, double k, uint8_t& near) const {
    const glm::uvec3 t = triangles[i];
    const glm::vec3 a1 = deformed[t.x];
    const glm::vec3 n0 = rest_normal[i];
    const glm::vec3 n1 = glm::cross(deformed[t.y] - a1, deformed[t.z] - a1);
    const int p0 = labels[t.x], p1 = labels[t.y], p2 = labels[t.z];
    const double d0 = dot(p0, n0, n1);
    // (The lengths in float: the margin need not be exact, as rejudge allows for.)
    const float xy0 = n0.x * n0.x + n0.y * n0.y, xy1 = n1.x * n1.x + n1.y * n1.y;
    near = (d0 * d0 <= k * k * double(xy0 * xy1)) | (p1 != p0) | (p2 != p0);
    return !(d0 >= 0) && (p1 == p0 || !(dot(p1, n0, n1) >= 0)) && (p2 == p0 || p2 == p1 || !(dot(p2, n0, n1) >= 0));
  }
};

// The triangles, of the first `triangles`, for which `flipped(i)` holds, in order: without a
// branch on the outcome, which no predictor can guess, into a buffer left uninitialised (every
// slot up to the count is written before it is read).
template <class Flipped>
std::vector<uint32_t> collect(size_t triangles, Flipped flipped) {
  const std::unique_ptr<uint32_t[]> buffer(new uint32_t[triangles + 1]);
  size_t n = 0;
  for (uint32_t i = 0; i < triangles; ++i) {
    buffer[n] = i;
    n += flipped(i);
  }
  return std::vector<uint32_t>(buffer.get(), buffer.get() + n);
}

// The flipped triangles under `is_flipped`, in order.
std::vector<uint32_t> scan(const FlipTest& is_flipped, size_t triangles) {
  return collect(triangles, [&](uint32_t i) { return is_flipped(i); });
}

// scan(), each triangle's `near` written as well (FlipTest's second test).
std::vector<uint32_t> scan(const FlipTest& is_flipped, size_t triangles, double k, uint8_t* near) {
  return collect(triangles, [&](uint32_t i) { return is_flipped(i, k, near[i]); });
}

// scan(), but testing only the triangles with a vertex `moved`; any other is flipped as it was,
// where `was[i] == stamp`. With `near` (per triangle), FlipTest's second test, writing it; or,
// unless `measure`, near set.
std::vector<uint32_t> rescan(const FlipTest& is_flipped, const glm::uvec3* tris, size_t triangles, const uint8_t* moved,
                             const uint32_t* was, uint32_t stamp, double k, uint8_t* near, bool measure) {
  return collect(triangles, [&](uint32_t i) {
    const glm::uvec3 t = tris[i];
    if (moved[t.x] | moved[t.y] | moved[t.z]) {
      if (!near) return is_flipped(i);
      if (measure) return is_flipped(i, k, near[i]);
      near[i] = 1;
      return is_flipped(i);
    }
    return was[i] == stamp;
  });
}
}  // namespace

std::vector<uint32_t> flipped_triangles(const Mesh& original, const std::vector<glm::vec3>& deformed, const std::vector<uint16_t>& labels,
                                        const std::vector<double>& turns) {
  return scan(FlipTest(original, deformed, labels, turns), original.triangles.size());
}

FoldTopology fold_topology(const Mesh& mesh) { return fold_topology(mesh, make_surface(mesh)); }

FoldTopology fold_topology(const Mesh& mesh, const Surface& s) {
  FoldTopology f;
  // The welded surface segmentation works on: its vertices and edges are the repair's.
  const size_t W = s.pos.size();
  f.weld = s.weld;
  f.vertex_of.assign(W, -1);
  for (size_t v = 0; v < mesh.vertex_count(); ++v)
    if (f.vertex_of[f.weld[v]] < 0) f.vertex_of[f.weld[v]] = static_cast<int>(v);
  f.nb_first.assign(s.first.begin(), s.first.end());
  f.nb.assign(s.adj.begin(), s.adj.end());
  auto rows = [&](std::vector<uint32_t>& first, std::vector<uint32_t>& items, size_t count, auto&& each) {
    first.assign(W + 1, 0);
    each([&](uint32_t w, uint32_t) { ++first[w + 1]; });
    std::partial_sum(first.begin(), first.end(), first.begin());
    items.resize(count);
    std::vector<uint32_t> fill(first.begin(), first.end() - 1);
    each([&](uint32_t w, uint32_t item) { items[fill[w]++] = item; });
  };
  // Every mesh vertex at each welded one, and the triangles on it.
  rows(f.at_first, f.at, mesh.vertex_count(), [&](auto&& put) {
    for (size_t v = 0; v < mesh.vertex_count(); ++v) put(f.weld[v], static_cast<uint32_t>(v));
  });
  f.rest_normal.resize(mesh.triangles.size());
  for (uint32_t i = 0; i < mesh.triangles.size(); ++i) f.rest_normal[i] = normal(mesh.positions.data(), mesh.triangles[i]);
  rows(f.tri_first, f.tri_of, 3 * mesh.triangles.size(), [&](auto&& put) {
    for (size_t i = 0; i < mesh.triangles.size(); ++i)
      for (uint32_t v : {mesh.triangles[i].x, mesh.triangles[i].y, mesh.triangles[i].z}) put(f.weld[v], static_cast<uint32_t>(i));
  });
  return f;
}

std::vector<uint8_t> outline_vertices(const Mesh& mesh, const std::vector<uint16_t>& labels, const FoldTopology& f,
                                      const std::vector<std::vector<glm::dvec2>>& hulls) {
  std::vector<std::vector<std::pair<double, double>>> sorted(hulls.size());
  for (size_t p = 0; p < hulls.size(); ++p) {
    for (const auto& q : hulls[p]) sorted[p].emplace_back(q.x, q.y);
    std::sort(sorted[p].begin(), sorted[p].end());
  }
  std::vector<uint8_t> on(f.vertex_of.size(), 0);
  for (size_t v = 0; v < mesh.vertex_count(); ++v) {
    const auto& h = sorted[labels[v]];
    if (std::binary_search(h.begin(), h.end(), std::pair{double(mesh.positions[v].x), double(mesh.positions[v].y)})) on[f.weld[v]] = 1;
  }
  return on;
}

namespace {
// The copy that `d` (of the mesh's welded surface) describes.
CoarseCopy copy_of(const Mesh& mesh, const std::vector<uint16_t>& labels, const FoldTopology& f, const std::vector<uint8_t>& outline,
                    const geometry::Decimated& d) {
  CoarseCopy c;
  const size_t W = f.vertex_of.size();
  if (d.triangles.empty()) return c;
  for (uint32_t w : d.kept) {
    const uint32_t v = static_cast<uint32_t>(f.vertex_of[w]);
    c.vertex.push_back(v);
    c.rest.positions.push_back(mesh.positions[v]);
    c.labels.push_back(labels[v]);
    c.outline.push_back(outline.size() == W ? outline[w] : 0);
  }
  c.rest.triangles = d.triangles;
  c.topology = fold_topology(c.rest);
  // Where each welded vertex lies over the copy: a kept one on itself, any other at the nearest
  // point of the copy.
  c.host.assign(W, -1);
  c.bary.assign(W, glm::vec3(0));
  for (size_t i = 0; i < d.triangles.size(); ++i)
    for (int k = 0; k < 3; ++k) {
      const uint32_t w = d.kept[d.triangles[i][k]];
      if (c.host[w] < 0) c.host[w] = static_cast<int>(i), c.bary[w] = glm::vec3(0), c.bary[w][k] = 1;
    }
  std::vector<glm::dvec3> at(c.rest.positions.begin(), c.rest.positions.end());
  const geometry::TriangleTree tree(at, c.rest.triangles);
  for (size_t w = 0; w < W; ++w) {
    if (c.host[w] >= 0) continue;
    const auto near = tree.nearest(glm::dvec3(mesh.positions[f.vertex_of[w]]));
    c.host[w] = near.triangle;
    c.bary[w] = glm::vec3(near.bary);
  }
  c.index();
  return c;
}

// An orthonormal frame of normal `n` and the direction of `e` across it (a zero first column
// where `e` is along `n`).
glm::mat3 frame_basis(glm::vec3 n, glm::vec3 e) {
  n = glm::normalize(n);
  e -= glm::dot(e, n) * n;
  const float l = glm::length(e);
  e = l > 0 ? e / l : glm::vec3(0);
  return glm::mat3(e, glm::cross(n, e), n);
}

}  // namespace

void CoarseCopy::index() {
  hosted_first.assign(rest.triangles.size() + 1, 0);
  for (int h : host)
    if (h >= 0) ++hosted_first[h + 1];
  std::partial_sum(hosted_first.begin(), hosted_first.end(), hosted_first.begin());
  hosted.resize(hosted_first.back());
  std::vector<uint32_t> fill(hosted_first.begin(), hosted_first.end() - 1);
  hosted_bary.resize(hosted.size());
  for (size_t w = 0; w < host.size(); ++w)
    if (host[w] >= 0) hosted_bary[fill[host[w]]] = bary[w], hosted[fill[host[w]]++] = static_cast<uint32_t>(w);
  double length = 0;
  for (const auto& t : rest.triangles)
    for (int k = 0; k < 3; ++k) length += glm::length(rest.positions[t[k]] - rest.positions[t[(k + 1) % 3]]);
  edge = rest.triangles.empty() ? 0.0f : static_cast<float>(length / (3.0 * double(rest.triangles.size())));
  const size_t K = vertex.size();
  rest_area.assign(K, 0), rest_frame_inverse.assign(K, glm::mat3(1));
  for (size_t k = 0; k < K && topology.weld.size() == K; ++k) {
    const int cw = topology.weld[k];
    glm::vec3 n0(0);
    for (uint32_t j = topology.tri_first[cw]; j < topology.tri_first[cw + 1]; ++j) {
      const glm::uvec3 t = rest.triangles[topology.tri_of[j]];
      n0 += glm::cross(rest.positions[t.y] - rest.positions[t.x], rest.positions[t.z] - rest.positions[t.x]);
    }
    const int first = topology.nb_first[cw];
    if (first >= topology.nb_first[cw + 1] || !(glm::length(n0) > 0)) continue;
    const uint32_t u = static_cast<uint32_t>(topology.vertex_of[topology.nb[first]]);
    const glm::mat3 from = frame_basis(n0, rest.positions[u] - rest.positions[k]);
    if (!(glm::length(from[0]) > 0)) continue;
    rest_area[k] = glm::length(n0);
    rest_frame_inverse[k] = glm::transpose(from);
  }
}

bool CoarseCopy::consistent(size_t welded) const {
  const size_t C = vertex.size(), T = rest.triangles.size();
  if (rest.positions.size() != C || labels.size() != C || outline.size() != C || host.size() != welded || bary.size() != welded ||
      topology.weld.size() != C || topology.vertex_of.size() != C || topology.tri_first.size() != C + 1 || topology.tri_of.size() != 3 * T ||
      topology.nb_first.size() != topology.vertex_of.size() + 1 || topology.rest_normal.size() != T)
    return false;
  for (const auto& t : rest.triangles)
    if (t.x >= C || t.y >= C || t.z >= C) return false;
  for (int h : host)
    if (h >= static_cast<int>(T)) return false;
  for (int w : topology.weld)
    if (w < 0 || static_cast<size_t>(w) >= C) return false;
  for (int v : topology.vertex_of)
    if (v < 0 || static_cast<size_t>(v) >= C) return false;
  for (uint32_t i : topology.tri_of)
    if (i >= T) return false;
  for (int n : topology.nb)
    if (n < 0 || static_cast<size_t>(n) >= C) return false;
  return topology.tri_first.back() == topology.tri_of.size() && static_cast<size_t>(topology.nb_first.back()) == topology.nb.size();
}

CoarseCopy coarse_copy(const Mesh& mesh, const Surface& s, const std::vector<uint16_t>& labels, const FoldTopology& f,
                       const std::vector<uint8_t>& outline, size_t vertices) {
  if (vertices == 0 || f.vertex_of.size() < 3 * vertices || s.pos.size() != f.vertex_of.size()) return {};
  return copy_of(mesh, labels, f, outline, geometry::decimate(s.pos, s.triangles, vertices));
}

glm::dvec2 DrawnBound::direction(double a) {
  a = std::fmod(a, 4.0);
  if (a < 1) return {1 - a, a};
  if (a < 2) return {1 - a, 2 - a};
  if (a < 3) return {a - 3, 2 - a};
  return {a - 3, a - 4};
}

namespace {
// Rounds on the coarse copy: its last folds are as well left to the rounds on the mesh (measured
// on four sketches at 60K and 104K vertices: 8 rounds against 15 or 40, fewer folds left and
// half the time).
constexpr int kCoarseRounds = 8;
// Fewer flipped triangles than this are repaired quicker on the mesh alone than through the copy
// (measured at 60K and 104K vertices: 657 folds took 7.3 ms alone and 11-14 ms through the copy,
// 1,200 took 16.5 and 13).
constexpr size_t kCoarseFrom = 1000;
// Rounds in the first repair and in each after it, and repairs at most (relax_folds).
constexpr int kFirstRounds = 12, kRounds = 40, kRepairs = 12;
// Rounds on the mesh after the coarse copy's repair is carried down to it: the folds the carry
// leaves are small and scattered, and the rounds, which reshape the triangles around them toward
// their rest shapes, fold as many nearby as they unfold (at 104K vertices on the heavy sketch,
// 575 folds after the carry, 555 to 665 over 7 rounds, 10 ms), while the look at each fold's
// vertices that ends a repair takes most of them; the later repairs take what is left. Measured
// on the four sketches at 60K, 104K and 235K vertices: 3 rounds against 12, 0.73-0.8 of the time
// and, in all, 23 folds left against 51.
constexpr int kRoundsAfterCarry = 3;
// With Unfold::Outline, an outline vertex a fold has released still pulls toward where the warp put
// it, on its drawing, with the weight of all its edges together, in the first repair of a mesh of
// fewer welded vertices than kFineMeshVertices (where StWarp gives it no coarse copy): the rest
// shapes the repair aims for would otherwise pull a part drawn much wider than the mesh's back
// toward its rest width (BLEND/HUMAN.blend, arms hugging the body, on the heroic sketch: upper arms 0.88 IoU
// after the warp, 0.59 after the repair; 0.70 so). Measured on human.zae, HUMAN.blend, mrfixit.iqm
// and BCN_Epileptic.X with the four sketches: mean part IoU up 0.005-0.02, the lowest part up to
// 0.14, and no more folds left but on HUMAN.blend's posed sketch (12 against 9). Not on finer
// meshes: there a fold is a band many edges wide, and an edge held to its drawing keeps folds the
// free repair clears (at 60K and 104K vertices, 1-19 left on one sketch or another, where there
// were 0-4).

// How far beyond a part's drawing `d` the warp put a vertex (at `warped`), along the direction
// from the drawing's centre; 0 inside.
double beyond(const DrawnBound& d, glm::vec3 warped) {
  const glm::dvec2 from(warped.x - d.centre.x, warped.y - d.centre.y);
  const double r2 = glm::dot(from, from);
  if (r2 <= d.inner * d.inner) return 0;
  return std::max(0.0, std::sqrt(r2) - d.reach_toward(glm::dvec2(warped.x, warped.y)));
}

// Where `x` may go in the front view, given a part's drawing `d`: inside the drawing, or no further
// beyond it (along the direction from its centre) than the warp put the vertex (`warped_beyond`,
// beyond()); else it moves toward the centre until it is. (Bounded instead by its distance from
// the centre, as the warp put it, a vertex near the end of a long part was free to swing out
// sideways: at 104K vertices the heavy sketch's shins and feet fell to IoU 0.63-0.75.)
glm::vec3 within(const DrawnBound& d, glm::vec3 x, double warped_beyond) {
  const glm::dvec2 to(x.x - d.centre.x, x.y - d.centre.y);
  const double r2 = glm::dot(to, to), least = d.inner + warped_beyond;
  if (r2 <= least * least) return x;  // the drawing reaches at least `inner` every way
  const double limit = d.reach_toward(glm::dvec2(x.x, x.y)) + warped_beyond;
  if (r2 <= limit * limit) return x;
  const double r = std::sqrt(r2);
  x.x = static_cast<float>(d.centre.x + to.x * limit / r), x.y = static_cast<float>(d.centre.y + to.y * limit / r);
  return x;
}

// The drawing that bounds the j-th mesh vertex at welded vertex `w` (FoldTopology::at): its part's,
// unless that has none or is the part of the one before (a vertex where two parts meet belongs to
// both).
const DrawnBound* drawing_at(const FoldTopology& f, const std::vector<uint16_t>& labels, const std::vector<DrawnBound>& drawn, uint32_t w,
                             uint32_t j) {
  const int p = labels[f.at[j]];
  if (p >= static_cast<int>(drawn.size()) || drawn[p].radius.empty() || (j > f.at_first[w] && p == labels[f.at[j - 1]])) return nullptr;
  return &drawn[p];
}

// Bounds `x`, the new place of welded vertex `w`, by the drawing of each part its mesh vertices
// belong to; `warped`, where the warp put them.
glm::vec3 within_drawings(const FoldTopology& f, const std::vector<uint16_t>& labels, const std::vector<DrawnBound>& drawn, uint32_t w,
                          glm::vec3 x, const std::vector<glm::vec3>& warped) {
  for (uint32_t j = f.at_first[w]; j < f.at_first[w + 1]; ++j)
    if (const DrawnBound* d = drawing_at(f, labels, drawn, w, j)) {
      // Inside the drawing's least reach, `x` is within it however far out the warp put the
      // vertex (a third of the carried vertices at 104K, which so skip beyond()'s lookup).
      const double dx = x.x - d->centre.x, dy = x.y - d->centre.y;
      if (dx * dx + dy * dy <= d->inner * d->inner) continue;
      x = within(*d, x, beyond(*d, warped[f.at[j]]));
    }
  return x;
}

// The coarse copy's repair (`on`, its vertices' positions after it) carried down to the mesh.
// Where the copy moved by more than a hundredth of its mean edge, a welded vertex follows the
// copy's surface: the point beneath it, plus its offset from that point at rest, turned and
// scaled as the copy turned and stretched at the coarse triangle's corners (blended by the
// point's coordinates there, so that an offset turns continuously from one coarse triangle to
// the next). Over a coarse triangle where only some corners moved, that blends into the warp
// moved by as much as the copy moved beneath it, so that the two meet without a step; the rest
// stays as the warp put it (the sweeps move every vertex of their rings a little). An `outline`
// vertex keeps its x and y; any other moves no further out of its parts' `drawn` outlines than
// the warp put it (the copy follows the drawings only at its own vertices, and a mesh vertex that
// follows the copy's surface out of its part's drawing widens the part's outline: measured on
// four sketches at 60K and 104K vertices, this brings mean part IoU from 0.818-0.850 to
// 0.837-0.862). Each mesh vertex moved is appended to `carried` with its position
// before; returns the welded vertices moved.
std::vector<uint32_t> carry_down(const Mesh& original, const std::vector<uint16_t>& labels, const FoldTopology& f, const CoarseCopy& c,
                                 const std::vector<glm::vec3>& on, const std::vector<uint8_t>* outline,
                                 const std::vector<DrawnBound>& drawn, std::vector<glm::vec3>& deformed,
                                 std::vector<std::pair<uint32_t, glm::vec3>>& carried) {
  std::vector<glm::vec3> moved(on.size(), glm::vec3(0));
  std::vector<uint8_t> any(on.size(), 0), beneath_moved(c.rest.triangles.size(), 0);
  const float least = 0.01f * c.edge;
  std::vector<uint32_t> hosts;  // the coarse triangles beneath what moves
  for (size_t k = 0; k < on.size(); ++k) {
    const glm::vec3 d = on[k] - deformed[c.vertex[k]];
    if (glm::dot(d, d) <= least * least) continue;
    moved[k] = d, any[k] = 1;
    const int cw = c.topology.weld[k];
    for (uint32_t j = c.topology.tri_first[cw]; j < c.topology.tri_first[cw + 1]; ++j)
      if (!beneath_moved[c.topology.tri_of[j]]) beneath_moved[c.topology.tri_of[j]] = 1, hosts.push_back(c.topology.tri_of[j]);
  }
  // Per coarse vertex, once: how the copy turned and stretched there, from orthonormal frames of
  // its normal and its edge to one neighbour, at rest and after the repair.
  std::vector<int> frame_of(on.size(), -1);
  std::vector<glm::mat3> frames;
  // (The frames at rest come with the copy: CoarseCopy::index.)
  auto frame = [&](uint32_t k) -> glm::mat3 {
    if (frame_of[k] < 0) {
      glm::mat3 turn(1);
      if (c.rest_area[k] > 0) {
        const int cw = c.topology.weld[k];
        glm::vec3 n1(0);
        for (uint32_t j = c.topology.tri_first[cw]; j < c.topology.tri_first[cw + 1]; ++j) {
          const glm::uvec3 t = c.rest.triangles[c.topology.tri_of[j]];
          n1 += glm::cross(on[t.y] - on[t.x], on[t.z] - on[t.x]);
        }
        if (glm::length(n1) > 0) {
          const uint32_t u = static_cast<uint32_t>(c.topology.vertex_of[c.topology.nb[c.topology.nb_first[cw]]]);
          const glm::mat3 to = frame_basis(n1, on[u] - on[k]);
          const float scale = std::clamp(std::sqrt(glm::length(n1) / c.rest_area[k]), 0.5f, 2.0f);
          if (glm::length(to[0]) > 0) turn = scale * to * c.rest_frame_inverse[k];
        }
      }
      frame_of[k] = static_cast<int>(frames.size());
      frames.push_back(turn);
    }
    return frames[frame_of[k]];
  };
  // Room for every vertex over the hosts at once, rather than copying the lists each time they
  // grow (some 20,000 mesh vertices on heavy.svg's edit at 104K).
  size_t over = 0;
  for (uint32_t h : hosts) over += c.hosted_first[h + 1] - c.hosted_first[h];
  std::vector<uint32_t> region;
  region.reserve(over);
  carried.reserve(carried.size() + over * original.vertex_count() / std::max<size_t>(1, f.vertex_of.size()) + 16);
  for (uint32_t h : hosts) {
    const glm::uvec3 t = c.rest.triangles[h];
    const glm::mat3 turn[3] = {frame(t.x), frame(t.y), frame(t.z)};
    const glm::vec3 rest[3] = {c.rest.positions[t.x], c.rest.positions[t.y], c.rest.positions[t.z]};
    const glm::vec3 now[3] = {on[t.x], on[t.y], on[t.z]}, by[3] = {moved[t.x], moved[t.y], moved[t.z]};
    const glm::vec3 movers(any[t.x], any[t.y], any[t.z]);
    for (uint32_t j = c.hosted_first[h]; j < c.hosted_first[h + 1]; ++j) {
      const uint32_t w = c.hosted[j];
      const glm::vec3 b = c.hosted_bary[j];
      const uint32_t v = static_cast<uint32_t>(f.vertex_of[w]);
      const glm::vec3 offset = original.positions[v] - (b.x * rest[0] + b.y * rest[1] + b.z * rest[2]);
      const glm::vec3 follow = b.x * (now[0] + turn[0] * offset) + b.y * (now[1] + turn[1] * offset) + b.z * (now[2] + turn[2] * offset);
      const glm::vec3 along = deformed[v] + b.x * by[0] + b.y * by[1] + b.z * by[2];
      const float share = glm::dot(b, movers);
      glm::vec3 x = share * follow + (1 - share) * along;
      if (outline && (*outline)[w]) x.x = deformed[v].x, x.y = deformed[v].y;
      else if (!drawn.empty()) x = within_drawings(f, labels, drawn, w, x, deformed);
      for (uint32_t a = f.at_first[w]; a < f.at_first[w + 1]; ++a) carried.emplace_back(f.at[a], deformed[f.at[a]]), deformed[f.at[a]] = x;
      region.push_back(w);
    }
  }
  return region;
}

// What the warp left where it was (a part whose target is its source): per welded vertex.
// `lo`, `hi`: the mesh's box at rest, found on the way (settle_in_depth bounds its steps by it).
std::vector<uint8_t> still_vertices(const Mesh& original, const FoldTopology& f, const std::vector<glm::vec3>& warped, glm::vec3& box_lo,
                                    glm::vec3& box_hi) {
  // The box: the positions four at a time as columns of twelve, which Eigen reduces a column at a
  // time with vector instructions (glm's min over each position is not), then each coordinate's
  // three rows folded. With the squared lengths below, 0.26 -> 0.20 ms at 104K vertices.
  glm::vec3 lo(std::numeric_limits<float>::max()), hi(-std::numeric_limits<float>::max());
  const size_t V = original.positions.size(), four = V / 4;
  if (four > 0) {
    const Eigen::Map<const Eigen::Array<float, 12, Eigen::Dynamic>> block(&original.positions[0].x, 12, Eigen::Index(four));
    const Eigen::Array<float, 12, 1> least = block.rowwise().minCoeff(), most = block.rowwise().maxCoeff();
    for (int r = 0; r < 12; ++r) lo[r % 3] = std::min(lo[r % 3], least[r]), hi[r % 3] = std::max(hi[r % 3], most[r]);
  }
  for (size_t v = 4 * four; v < V; ++v) lo = glm::min(lo, original.positions[v]), hi = glm::max(hi, original.positions[v]);
  box_lo = lo, box_hi = hi;
  const double still = 1e-6 * glm::length(glm::dvec3(hi) - glm::dvec3(lo));
  // |d| < still, as glm::length(d) < still decides it but without the square root: the squared
  // lengths whose float square root is under `still` are those under `bar` (the root is monotonic).
  float bar = static_cast<float>(still * still);
  while (std::sqrt(bar) < still) bar = std::nextafter(bar, std::numeric_limits<float>::infinity());
  while (bar > 0 && !(std::sqrt(std::nextafter(bar, 0.0f)) < still)) bar = std::nextafter(bar, 0.0f);
  std::vector<uint8_t> out(f.vertex_of.size());
  for (size_t w = 0; w < out.size(); ++w) {
    const glm::vec3 d = warped[f.vertex_of[w]] - original.positions[f.vertex_of[w]];
    out[w] = glm::dot(d, d) < bar;
  }
  return out;
}

}  // namespace

// The memo FoldTopology::terms holds (repair's static_terms): per welded vertex, its run of terms,
// each an edge's other end and, per triangle on the edge, that triangle's share of its term.
struct TermMemo {
  struct Term {
    uint32_t u, first, count;  // the edge's other end (a mesh vertex), and its shares
  };
  struct Share {
    uint32_t triangle, a, u;  // the triangle, and the edge's mesh vertices in it (a at the vertex)
    float weight;             // 1 / |rest edge|^2
  };
  std::mutex mutex;  // held by the repair that uses it; another makes its own meanwhile
  // The mesh it was found on (its first position and triangle): another, and it starts again.
  const glm::vec3* positions = nullptr;
  const glm::uvec3* triangles = nullptr;
  std::vector<uint32_t> at, end;  // per welded vertex, its run in `terms`; at = UINT32_MAX: not found yet
  std::vector<Term> terms;
  std::vector<Share> shares;
  std::vector<std::vector<Share>> scratch;  // a vertex's shares by edge, while it is found
};

std::shared_ptr<TermMemo> new_term_memo() { return std::make_shared<TermMemo>(); }

namespace {

// The memo `m` of `f`, ready for a repair of `original`, the mesh `f` was made from.
TermMemo& ready(TermMemo& m, const FoldTopology& f, const Mesh& original) {
  const size_t W = f.vertex_of.size();
  if (m.positions != original.positions.data() || m.triangles != original.triangles.data() || m.at.size() != W) {
    m.positions = original.positions.data(), m.triangles = original.triangles.data();
    m.at.assign(W, UINT32_MAX), m.end.assign(W, 0), m.terms.clear(), m.shares.clear();
  }
  return m;
}

// What a fold repair is given by relax_folds: each part's turn (part_turns), which the flip test
// and the reshaped triangles follow; the vertices the warp left where they were, which stay
// there; and the flipped triangles, which each repair updates as it goes, so that the next one
// starts from them without looking at every triangle again.
struct Folding {
  std::vector<double> turns;
  std::vector<uint8_t> pinned;
  glm::vec3 rest_lo{0}, rest_hi{0};  // the mesh's box at rest
  std::vector<uint32_t> folds;
  bool undone = false;  // the last repair made things worse, and was undone: all is as it was before it
  // For the folds judged again by new turns (rejudge): per triangle, whether its outcome could
  // change with a turn of up to kNearTurn (FlipTest) from `near_turns`, as it was last tested: by
  // the first judge, or after a carry moved it; a triangle tested again by the rounds, by a
  // repair's look at its folds or under other turns, and one a repair's undo moved back, is near,
  // unmeasured (the rounds test the same triangles round after round, and measuring each time cost
  // more than testing them again once: at 15.6K vertices, with no carry, the edit was 3% slower).
  // Empty for a coarse copy's.
  std::vector<uint8_t> near;
  std::vector<double> near_turns;
  Centres rest;  // the parts' centres at rest, found by the first judge for rejudge
  // A repair's per-vertex and per-triangle marks, kept for the next repair: each leaves them as
  // it found them, clearing only what it touched (allocating and clearing them for every repair
  // was a fifth of the later repairs' time on the heavy sketch at 104K vertices: 2.6 -> 2.0 ms).
  // Stamps compare with `round`, which keeps counting from one repair to the next.
  struct Scratch {
    uint32_t round = 0;
    std::vector<uint32_t> stamp, seen;           // per welded vertex, per triangle: the round that last marked it
    std::vector<int> slot, vertex_slot;          // per triangle, per mesh vertex; -1: none
    std::vector<uint32_t> term_at, term_end, bounds_at, term_of;  // per welded vertex; UINT32_MAX: none
    std::vector<uint8_t> moved;                  // per welded vertex
    std::vector<uint8_t> vertex_moved;           // per mesh vertex, set and used by one look at the folds
    // The positions a repair began from (empty until the first repair takes them all), and the
    // mesh vertices written since they were taken: each repair after the first brings only those
    // up to date (copying every position, 1.2 MB at 104K vertices, took 0.2-0.3 ms of heavy.svg's
    // edit there, over its five later repairs).
    std::vector<glm::vec3> guide;
    std::vector<uint32_t> written;
    std::vector<uint32_t> slotted, vertex_slotted, termed, bounded, movers;  // what was set, to clear
  } scratch;
};

// The parts' turns in `deformed`, and the folds they judge.
void judge(Folding& g, const Mesh& original, const std::vector<uint16_t>& labels, size_t part_count, const FoldTopology& f,
           const std::vector<glm::vec3>& deformed) {
  g.turns = part_turns(original, deformed, labels, part_count);
  g.folds = scan(FlipTest(original, deformed, labels, g.turns, &f.rest_normal), original.triangles.size());
}

// How far the parts may turn between the first judge and the next for a triangle tested by the
// first to keep its outcome without being tested again, unless moved or near (rejudge).
constexpr double kNearTurn = 0.1;

// `rejudgeable`: noting what rejudge needs.
Folding folding(const Mesh& original, const std::vector<uint16_t>& labels, size_t part_count, const FoldTopology& f,
                const std::vector<glm::vec3>& warped, bool rejudgeable = false) {
  Folding g;
  g.pinned = still_vertices(original, f, warped, g.rest_lo, g.rest_hi);
  if (!rejudgeable) {
    judge(g, original, labels, part_count, f, warped);
    return g;
  }
  g.rest = centres(original.positions, labels, part_count);
  g.turns = turns_from(original, g.rest, warped, labels, part_count);
  g.near.resize(original.triangles.size());
  g.folds = scan(FlipTest(original, warped, labels, g.turns, &f.rest_normal), original.triangles.size(), kNearTurn, g.near.data());
  g.near_turns = g.turns;
  return g;
}

// judge() after a repair: the parts' new turns, and the folds they judge. Where no part turned
// by kNearTurn or more from the turns the triangles were measured by, only the triangles near the
// test's threshold are tested again; the others keep their outcome, which `g.folds` holds (the
// same folds as testing every triangle finds).
void rejudge(Folding& g, const Mesh& original, const std::vector<uint16_t>& labels, size_t part_count, const FoldTopology& f,
             const std::vector<glm::vec3>& deformed) {
  if (g.rest.mean.size() != part_count) g.rest = centres(original.positions, labels, part_count);
  std::vector<double> turns = turns_from(original, g.rest, deformed, labels, part_count);
  double most = 0;
  const bool measured = g.near.size() == original.triangles.size() && g.near_turns.size() == turns.size();
  for (size_t p = 0; p < turns.size() && measured; ++p)
    most = std::max(most, std::abs(std::remainder(turns[p] - g.near_turns[p], 2 * M_PI)));
  if (!measured || !(most < 0.9 * kNearTurn)) {
    g.turns = std::move(turns);
    g.near.clear();
    g.folds = scan(FlipTest(original, deformed, labels, g.turns, &f.rest_normal), original.triangles.size());
    return;
  }
  g.turns = std::move(turns);
  const FlipTest is_flipped(original, deformed, labels, g.turns, &f.rest_normal);
  const uint8_t* near = g.near.data();
  const size_t T = original.triangles.size();
  // The near triangles (a hundredth of them or so) found eight flags at a time, in order, and
  // those flipped now merged with the folds that were not near, in order: as a test of every
  // triangle in turn would list them.
  std::vector<uint32_t> flipped_near, kept;
  size_t i = 0;
  for (; i + 8 <= T; i += 8) {
    uint64_t eight;
    std::memcpy(&eight, near + i, 8);
    if (eight & 0x0101010101010101ull)
      for (size_t j = i; j < i + 8; ++j)
        if (near[j] && is_flipped(static_cast<uint32_t>(j))) flipped_near.push_back(static_cast<uint32_t>(j));
  }
  for (; i < T; ++i)
    if (near[i] && is_flipped(static_cast<uint32_t>(i))) flipped_near.push_back(static_cast<uint32_t>(i));
  for (uint32_t k : g.folds)
    if (!near[k]) kept.push_back(k);
  std::sort(kept.begin(), kept.end());
  g.folds.resize(kept.size() + flipped_near.size());
  std::merge(kept.begin(), kept.end(), flipped_near.begin(), flipped_near.end(), g.folds.begin());
}

// How many of welded vertex w's triangles are flipped: what a look at a fold's vertices lowers.
int flipped_around(const FlipTest& is_flipped, const FoldTopology& f, uint32_t w) {
  int n = 0;
  for (uint32_t k = f.tri_first[w]; k < f.tri_first[w + 1]; ++k) n += is_flipped(f.tri_of[k]);
  return n;
}

// relax_folds, in at most `rounds` rounds, from `g.folds`, which it updates.
size_t repair(const Mesh& original, const std::vector<uint16_t>& labels, size_t part_count, const FoldTopology& f,
              const std::vector<uint8_t>& outline, const std::vector<DrawnBound>& drawn, std::vector<glm::vec3>& deformed, Unfold how,
              const SharesOf& shares_of, const CoarseCopy* coarse, int rounds, Folding& g, bool anchored = false) {
  g.undone = false;
  if (how == Unfold::None) return 0;
  const std::vector<double>& turns = g.turns;
  const std::vector<uint8_t>& pinned = g.pinned;
  const FlipTest is_flipped(original, deformed, labels, turns, &f.rest_normal);
  std::vector<uint32_t>& folds = g.folds;
  const std::vector<uint32_t> folds_before = folds;
  const size_t before = folds.size();
  if (folds.empty()) return 0;
  const size_t W = f.vertex_of.size(), T = original.triangles.size();
  Folding::Scratch& z = g.scratch;
  if (z.stamp.size() != W || z.seen.size() != T) {
    z = Folding::Scratch();
    z.stamp.assign(W, 0), z.seen.assign(T, 0), z.slot.assign(T, -1), z.vertex_slot.assign(original.vertex_count(), -1);
    z.term_at.assign(W, UINT32_MAX), z.term_end.assign(W, 0), z.bounds_at.assign(W, UINT32_MAX), z.moved.assign(W, 0);
    z.term_of.assign(W, UINT32_MAX);
  }
  std::vector<uint32_t>& stamp = z.stamp;
  std::vector<uint32_t>& seen = z.seen;
  std::vector<int>& slot = z.slot;
  std::vector<int>& vertex_slot = z.vertex_slot;
  std::vector<uint32_t>& term_at = z.term_at;
  std::vector<uint32_t>& term_end = z.term_end;
  std::vector<uint32_t>& bounds_at = z.bounds_at;
  std::vector<uint8_t>& moved = z.moved;
  // On every way out, the marks this repair set are cleared for the next.
  struct Clear {
    Folding::Scratch& z;
    uint32_t& round_id;
    ~Clear() {
      for (uint32_t i : z.slotted) z.slot[i] = -1;
      for (uint32_t v : z.vertex_slotted) z.vertex_slot[v] = -1;
      for (uint32_t w : z.termed) z.term_at[w] = UINT32_MAX;
      for (uint32_t w : z.bounded) z.bounds_at[w] = UINT32_MAX;
      for (uint32_t w : z.movers) z.moved[w] = 0;
      z.slotted.clear(), z.vertex_slotted.clear(), z.termed.clear(), z.bounded.clear(), z.movers.clear();
      z.round = round_id;
    }
  };
  std::vector<uint32_t> region, frontier, next_ring, next;
  uint8_t* near = g.near.size() == T ? g.near.data() : nullptr;  // kept as the triangles are tested again
  const bool measure_near = near && g.near_turns == turns;
  uint32_t round_id = z.round;
  const Clear clear{z, round_id};
  // The folds after moving `region`: its triangles and the folds before, looked at again (or,
  // when that is most of the mesh, every triangle in order, only those with a vertex in `region`
  // tested again and the rest as they were, which gives what testing every one gives: after the
  // mild edit's carry at 104K vertices, 19,000 of the 101,000 welded vertices have moved, and this
  // takes 0.5 ms against 0.7 for testing every triangle).
  auto refold = [&] {
    next.clear();
    size_t around = folds.size();
    for (uint32_t w : region) around += f.tri_first[w + 1] - f.tri_first[w];
    if (around > T / 2) {
      std::vector<uint8_t>& moved_at = z.vertex_moved;
      moved_at.assign(original.vertex_count(), 0);
      for (uint32_t w : region)
        for (uint32_t j = f.at_first[w]; j < f.at_first[w + 1]; ++j) moved_at[f.at[j]] = 1;
      for (uint32_t i : folds) seen[i] = round_id;
      next = rescan(is_flipped, original.triangles.data(), T, moved_at.data(), seen.data(), round_id, kNearTurn, near, measure_near);
    } else {
      auto recheck = [&](uint32_t i) {
        if (seen[i] == round_id) return;
        seen[i] = round_id;
        if (near) near[i] = 1;
        if (is_flipped(i)) next.push_back(i);
      };
      for (uint32_t w : region)
        for (uint32_t k = f.tri_first[w]; k < f.tri_first[w + 1]; ++k) recheck(f.tri_of[k]);
      for (uint32_t i : folds) recheck(i);
    }
    folds.swap(next);
  };
  // On a coarse copy first; each welded vertex then moves as the copy moved beneath it.
  std::vector<std::pair<uint32_t, glm::vec3>> carried;  // the warp's positions of what the copy moved, for an undo
  if (coarse && !coarse->empty() && coarse->host.size() == W && folds.size() >= kCoarseFrom) {
    const CoarseCopy& c = *coarse;
    std::vector<glm::vec3> on(c.vertex.size());
    for (size_t k = 0; k < on.size(); ++k) on[k] = deformed[c.vertex[k]];
    Folding coarse_folding = folding(c.rest, c.labels, part_count, c.topology, on);
    repair(c.rest, c.labels, part_count, c.topology, c.outline, drawn, on, how,
           shares_of ? SharesOf([&](uint32_t k, std::vector<std::pair<uint16_t, float>>& out) { shares_of(c.vertex[k], out); }) : SharesOf(),
           nullptr, kCoarseRounds, coarse_folding);
    region = carry_down(original, labels, f, c, on, how == Unfold::Outline && outline.size() == W ? &outline : nullptr, drawn, deformed,
                        carried);
    for (const auto& moved_by_carry : carried) z.written.push_back(moved_by_carry.first);
    ++round_id;
    refold();
    if (folds.empty()) return 0;
    rounds = std::min(rounds, kRoundsAfterCarry);
  }
  // Measured on four sketches: each round is a few Gauss-Seidel sweeps over the folds and rings
  // around them, which widen as a fold persists; a fold still there after kRingFrom rounds has its
  // neighbouring triangles reshaped too, and with Unfold::Outline a fold still there after the
  // first round frees its outline vertices.
  const int kSweeps = 4, kRingFrom = 4, kUnlockFrom = 1, kMaxRings = 6, kStall = 4, kRingEvery = 2;
  if (z.guide.size() == deformed.size())
    for (uint32_t v : z.written) z.guide[v] = deformed[v];
  else
    z.guide.assign(deformed.begin(), deformed.end());  // into the memory the last repair used
  z.written.clear();
  const std::vector<glm::vec3>& guide = z.guide;  // the warp, whose edges the repair keeps where it can
  // Vertices whose x and y are held: with Unfold::Outline, the parts' outlines, until a fold
  // there persists.
  std::vector<uint8_t> hold = how == Unfold::Outline && outline.size() == W ? outline : std::vector<uint8_t>(W, 0);
  // The triangles the repair reshapes, each toward its rest shape turned as its vertices' parts
  // turned (by their shares in the warp) and scaled as the warp scaled around it.
  // slot: per triangle, its place in turn_of and scale_of; term_at, term_end: per welded vertex, its
  // energy terms' run (below), while valid.
  std::vector<glm::dvec2> turn_of;  // per slot: cosine and sine
  std::vector<double> scale_of;
  std::vector<glm::dvec2> turn_cs;  // each part's turn as its cosine and sine
  for (double t : turns) turn_cs.emplace_back(std::cos(t), std::sin(t));
  std::vector<std::pair<uint16_t, float>> shares;
  auto vertex_turn = [&](uint32_t v) {
    if (!shares_of) return turn_cs[labels[v]];
    shares.clear();
    shares_of(v, shares);
    glm::dvec2 sum(0);
    for (const auto& [p, w] : shares) sum += double(w) * turn_cs[p];
    return sum;
  };
  // Per vertex, once: its turn, and the lengths of its edges in the warp and at rest.
  struct VertexShape {
    glm::dvec2 turn;
    double warped = 0, rest = 0;
  };
  std::vector<VertexShape> vertex_shapes;
  auto vertex_shape = [&](uint32_t v) -> VertexShape {
    if (vertex_slot[v] < 0) {
      VertexShape vs;
      vs.turn = vertex_turn(v);
      const int w = f.weld[v];
      for (int j = f.nb_first[w]; j < f.nb_first[w + 1]; ++j) {
        const int a = f.vertex_of[w], b = f.vertex_of[f.nb[j]];
        vs.warped += glm::length(guide[b] - guide[a]);
        vs.rest += glm::length(original.positions[b] - original.positions[a]);
      }
      vertex_slot[v] = static_cast<int>(vertex_shapes.size());
      z.vertex_slotted.push_back(v);
      vertex_shapes.push_back(vs);
    }
    return vertex_shapes[vertex_slot[v]];
  };
  auto reshape = [&](uint32_t i) {
    if (slot[i] >= 0) return;
    const glm::uvec3 t = original.triangles[i];
    const VertexShape a = vertex_shape(t.x), b = vertex_shape(t.y), c = vertex_shape(t.z);
    glm::dvec2 r = a.turn + b.turn + c.turn;
    r = glm::length(r) > 0 ? r / glm::length(r) : glm::dvec2(1, 0);
    const double warped = a.warped + b.warped + c.warped, rest = a.rest + b.rest + c.rest;
    slot[i] = static_cast<int>(turn_of.size());
    z.slotted.push_back(i);
    turn_of.push_back(r);
    scale_of.push_back(rest > 0 ? warped / rest : 1.0);
    for (uint32_t v : {t.x, t.y, t.z}) term_at[f.weld[v]] = UINT32_MAX;  // their terms change
  };
  // The energy's terms at each region vertex w, for a round's sweeps: for each of its triangles'
  // edges (u, w), the other end u, the target edge from u to w, and the weight 1 / |rest edge|^2.
  // A vertex's terms are kept from round to round until one of its triangles is reshaped (its
  // target edges change then); a region lives for many rounds and moves little between them.
  struct Term {
    uint32_t u;
    float weight;
    glm::vec3 edge;
  };
  std::vector<Term> terms;                                    // every vertex's, in runs
  std::vector<std::pair<uint32_t, uint32_t>> term_span;       // per region vertex, its run
  // The welded vertices whose terms this vertex has so far (term_weld), and each one's term
  // (term_of, UINT32_MAX elsewhere: set and cleared for each vertex), so that an edge's second
  // triangle finds its term at once (searching the vertex's terms in turn took a sixth of the
  // terms' time on the coarse copy at 104K, whose vertices have more neighbours).
  std::vector<uint32_t> term_weld;
  std::vector<uint32_t>& term_of = z.term_of;
  // Each vertex's terms as the mesh alone sets them, kept in the topology's memo (TermMemo): the
  // other end of each of its edges and, per triangle on that edge, the triangle, the edge's two
  // mesh vertices and its weight, in the order the terms were first found in (so that each
  // repair sums them as before). Finding them was most of a vertex's terms' cost: with them kept
  // from edit to edit, heavy.svg's edit at 104K vertices went from 13.8-14.5 to 13.1-13.5 ms and
  // the mild edit's from 8.1 to 7.7-7.8 (performance.md), the output the same bit for bit.
  // A memo another repair is using (a second StWarp node on the same binding, in another thread)
  // is not waited for: this repair finds its terms in a memo of its own, as it would the first
  // time, with the same outcome.
  std::shared_ptr<TermMemo> kept = f.terms;
  std::unique_lock<std::mutex> hold_memo;
  if (kept) hold_memo = std::unique_lock<std::mutex>(kept->mutex, std::try_to_lock);
  if (!hold_memo.owns_lock()) kept = new_term_memo();
  TermMemo& memo = ready(*kept, f, original);
  auto static_terms = [&](uint32_t w) {
    memo.at[w] = static_cast<uint32_t>(memo.terms.size());
    const size_t first = memo.terms.size();
    std::vector<std::vector<TermMemo::Share>>& runs = memo.scratch;
    size_t used = 0;
    for (uint32_t k = f.tri_first[w]; k < f.tri_first[w + 1]; ++k) {
      const uint32_t i = f.tri_of[k];
      const glm::uvec3 t = original.triangles[i];
      const uint32_t v3[3] = {t.x, t.y, t.z};
      uint32_t a = t.x;
      for (uint32_t v : v3)
        if (f.weld[v] == static_cast<int>(w)) a = v;
      for (uint32_t u : v3) {
        if (f.weld[u] == static_cast<int>(w)) continue;
        const glm::dvec3 rest = glm::dvec3(original.positions[a]) - glm::dvec3(original.positions[u]);
        const double l2 = glm::dot(rest, rest);
        if (l2 <= 0) continue;
        // An edge's two triangles give one term: their weights add, their target edges average.
        const uint32_t uw = static_cast<uint32_t>(f.weld[u]);
        size_t j = term_of[uw];
        if (j == UINT32_MAX) {
          j = used++;
          term_of[uw] = static_cast<uint32_t>(j);
          term_weld.push_back(uw);
          if (runs.size() < used) runs.emplace_back();
          runs[j].clear();
          memo.terms.push_back({u, 0, 0});
        }
        runs[j].push_back({i, a, u, static_cast<float>(1 / l2)});
      }
    }
    for (uint32_t uw : term_weld) term_of[uw] = UINT32_MAX;
    term_weld.clear();
    for (size_t j = 0; j < used; ++j) {
      TermMemo::Term& st = memo.terms[first + j];
      st.first = static_cast<uint32_t>(memo.shares.size()), st.count = static_cast<uint32_t>(runs[j].size());
      memo.shares.insert(memo.shares.end(), runs[j].begin(), runs[j].end());
    }
    memo.end[w] = static_cast<uint32_t>(memo.terms.size());
  };
  auto terms_of = [&](uint32_t w) {
    if (memo.at[w] == UINT32_MAX) static_terms(w);
    const size_t start = terms.size();
    for (uint32_t k = memo.at[w]; k < memo.end[w]; ++k) {
      const TermMemo::Term& st = memo.terms[k];
      Term t{st.u, 0, glm::vec3(0)};
      for (uint32_t c = st.first; c < st.first + st.count; ++c) {
        const TermMemo::Share& q = memo.shares[c];
        glm::dvec3 e;
        if (slot[q.triangle] >= 0) {
          const glm::dvec3 rest = glm::dvec3(original.positions[q.a]) - glm::dvec3(original.positions[q.u]);
          const glm::dvec2 r = turn_of[slot[q.triangle]];
          e = scale_of[slot[q.triangle]] * glm::dvec3(r.x * rest.x - r.y * rest.y, r.y * rest.x + r.x * rest.y, rest.z);
        } else {
          e = glm::dvec3(guide[q.a]) - glm::dvec3(guide[q.u]);
        }
        if (c == st.first) {
          t.weight = q.weight, t.edge = glm::vec3(e);
        } else {
          t.edge = (t.weight * t.edge + q.weight * glm::vec3(e)) / (t.weight + q.weight);
          t.weight += q.weight;
        }
      }
      terms.push_back(t);
    }
    term_at[w] = static_cast<uint32_t>(start), term_end[w] = static_cast<uint32_t>(terms.size());
    z.termed.push_back(w);
  };
  auto gather = [&](const std::vector<uint32_t>& region) {
    term_span.resize(region.size());
    for (size_t k = 0; k < region.size(); ++k) {
      const uint32_t w = region[k];
      if (term_at[w] == UINT32_MAX) terms_of(w);
      term_span[k] = {term_at[w], term_end[w]};
    }
  };
  // Where a vertex may go: an outline vertex (held) keeps its place in the front view; any other
  // stays within the drawing of each part it belongs to (a vertex where two parts' vertices meet
  // belongs to both), or no further beyond it than the warp put it.
  // Each vertex's drawings and how far beyond them the warp put it are found once per repair (the
  // sweeps ask at every step): runs of (drawing, beyond), each ended by a null drawing.
  std::vector<std::pair<const DrawnBound*, double>> bounds;
  auto bound = [&](uint32_t w, glm::vec3 x) {
    if (bounds_at[w] == UINT32_MAX) {
      bounds_at[w] = static_cast<uint32_t>(bounds.size());
      z.bounded.push_back(w);
      for (uint32_t j = f.at_first[w]; j < f.at_first[w + 1]; ++j)
        if (const DrawnBound* d = drawing_at(f, labels, drawn, w, j)) bounds.emplace_back(d, beyond(*d, guide[f.at[j]]));
      bounds.emplace_back(nullptr, 0.0);
    }
    for (uint32_t k = bounds_at[w]; bounds[k].first; ++k) x = within(*bounds[k].first, x, bounds[k].second);
    return x;
  };
  auto constrain = [&](uint32_t w, glm::vec3 x) {
    if (hold[w]) x.x = deformed[f.vertex_of[w]].x, x.y = deformed[f.vertex_of[w]].y;
    else if (!drawn.empty()) x = bound(w, x);
    return x;
  };
  // One Gauss-Seidel step at the k-th region vertex: the weighted mean of its terms' u + edge.
  auto relax = [&](size_t k, uint32_t w) {
    glm::vec3 num(0);
    float den = 0;
    for (uint32_t j = term_span[k].first; j < term_span[k].second; ++j) {
      const Term& e = terms[j];
      num += e.weight * (deformed[e.u] + e.edge);
      den += e.weight;
    }
    if (den <= 0) return;
    if (anchored && outline[w] && !hold[w]) {  // released from its outline, still drawn to it
      num += den * guide[f.vertex_of[w]];
      den += den;
    }
    const glm::vec3 x = constrain(w, num / den);
    for (uint32_t j = f.at_first[w]; j < f.at_first[w + 1]; ++j) deformed[f.at[j]] = x;
  };
  std::vector<std::pair<uint32_t, glm::vec3>> saved;  // warped positions of what the repair moves, for an undo
  size_t fewest = folds.size();
  int stalled = 0;  // rounds since the count last fell
  for (int round = 0; round < rounds && !folds.empty() && stalled < kStall; ++round) {
    for (uint32_t i : folds) {
      reshape(i);
      if (round >= kRingFrom)
        for (uint32_t v : {original.triangles[i].x, original.triangles[i].y, original.triangles[i].z})
          for (uint32_t k = f.tri_first[f.weld[v]]; k < f.tri_first[f.weld[v] + 1]; ++k) reshape(f.tri_of[k]);
      if (how == Unfold::Outline && round >= kUnlockFrom)
        for (uint32_t v : {original.triangles[i].x, original.triangles[i].y, original.triangles[i].z}) hold[f.weld[v]] = 0;
    }
    // The folds' vertices and rings around them, wider as a fold persists.
    ++round_id;
    region.clear();
    frontier.clear();
    for (uint32_t i : folds)
      for (uint32_t v : {original.triangles[i].x, original.triangles[i].y, original.triangles[i].z})
        if (stamp[f.weld[v]] != round_id) stamp[f.weld[v]] = round_id, region.push_back(f.weld[v]), frontier.push_back(f.weld[v]);
    const int rings = std::min(kMaxRings, 1 + round / kRingEvery);
    for (int r = 0; r < rings; ++r) {
      next_ring.clear();
      for (uint32_t w : frontier)
        for (int k = f.nb_first[w]; k < f.nb_first[w + 1]; ++k)
          if (stamp[f.nb[k]] != round_id) stamp[f.nb[k]] = round_id, region.push_back(f.nb[k]), next_ring.push_back(f.nb[k]);
      frontier.swap(next_ring);
    }
    region.erase(std::remove_if(region.begin(), region.end(), [&](uint32_t w) { return pinned[w]; }), region.end());
    for (uint32_t w : region) {
      if (moved[w]) continue;
      moved[w] = 1;
      z.movers.push_back(w);
      for (uint32_t j = f.at_first[w]; j < f.at_first[w + 1]; ++j) saved.emplace_back(f.at[j], deformed[f.at[j]]);
    }
    gather(region);
    for (int sweep = 0; sweep < kSweeps; ++sweep)
      for (size_t k = 0; k < region.size(); ++k) relax(k, region[k]);
    refold();
    if (folds.size() < fewest) fewest = folds.size(), stalled = 0;
    else ++stalled;
  }
  // Last, a local search at each vertex of a fold that is left: the vertex tries the mean of its
  // neighbours, halfway there, and where the warp put it, and takes whichever leaves fewest of
  // its own triangles flipped (the sweeps settle on a compromise a single vertex can leave).
  for (int pass = 0; pass < 8 && !folds.empty(); ++pass) {
    ++round_id;
    region.clear();
    for (uint32_t i : folds)
      for (uint32_t v : {original.triangles[i].x, original.triangles[i].y, original.triangles[i].z})
        if (stamp[f.weld[v]] != round_id && !pinned[f.weld[v]]) stamp[f.weld[v]] = round_id, region.push_back(f.weld[v]);
    bool improved = false;
    for (uint32_t w : region) {
      int best = flipped_around(is_flipped, f, w);
      if (best == 0) continue;
      const glm::vec3 now = deformed[f.vertex_of[w]];
      glm::vec3 mean(0);
      const int n = f.nb_first[w + 1] - f.nb_first[w];
      for (int j = f.nb_first[w]; j < f.nb_first[w + 1]; ++j) mean += deformed[f.vertex_of[f.nb[j]]];
      if (n == 0) continue;
      mean /= float(n);
      glm::vec3 keep = now;
      auto put = [&](glm::vec3 x) {
        for (uint32_t j = f.at_first[w]; j < f.at_first[w + 1]; ++j) deformed[f.at[j]] = x;
      };
      for (const glm::vec3 c : {mean, 0.5f * (now + mean), guide[f.vertex_of[w]]}) {
        const glm::vec3 x = constrain(w, c);
        put(x);
        const int k = flipped_around(is_flipped, f, w);
        if (k < best) best = k, keep = x;
      }
      put(keep);
      if (!moved[w])  // put() wrote every mesh vertex at w, which may not all have been at `now`
        for (uint32_t j = f.at_first[w]; j < f.at_first[w + 1]; ++j) z.written.push_back(f.at[j]);
      if (keep != now) {
        improved = true;
        if (!moved[w]) {
          moved[w] = 1;
          z.movers.push_back(w);
          for (uint32_t j = f.at_first[w]; j < f.at_first[w + 1]; ++j) saved.emplace_back(f.at[j], now);
        }
      }
    }
    refold();
    if (!improved) break;
  }
  for (const auto& moved_by_repair : saved) z.written.push_back(moved_by_repair.first);
  // A repair that made things worse is undone.
  if (folds.size() > before) {
    g.undone = true;
    for (const auto& [v, p] : saved) deformed[v] = p;
    for (const auto& [v, p] : carried) deformed[v] = p;
    folds = folds_before;
    if (near)  // what moved back is no longer as it was last tested
      for (const auto* list : {&saved, &carried})
        for (const auto& moved_back : *list) {
          const int w = f.weld[moved_back.first];
          for (uint32_t k = f.tri_first[w]; k < f.tri_first[w + 1]; ++k) near[f.tri_of[k]] = 1;
        }
    return before;
  }
  return folds.size();
}

// Passes of the last look at the folds left (settle_in_depth), at most, and how far in depth it
// may move a vertex from where the repairs left it: so many of the vertex's mean edge lengths at
// rest, and no more than this share of the mesh's diagonal at rest (5.5 mm on a human 1.8 m tall).
constexpr int kDepthPasses = 8;
constexpr float kDepthReach = 2, kDepthReachOfSize = 0.003f;

// The last look at the folds the repairs left, judged by the parts' final turns: each vertex of
// a fold tries places in depth alone, and keeps the one that leaves fewest of its own triangles
// flipped. Its x and y are kept, so the front view stays as the repairs left it: each part's
// outline, its drawing's bound and the parts' turns (which are taken in the front view) with it.
// The places: its neighbours' mean depth, halfway there, and a quarter to two of its mean edge
// lengths at rest nearer or further than where the repairs left it, never further from there than
// kDepthReach of them or kDepthReachOfSize of the mesh. Up to kDepthPasses passes, while a vertex
// finds a better place. Measured on the four sketches at 15.6K, 60K, 104K and 235K vertices, with
// the judge by the final turns before it: the folds left fall from 23 to 11, where the rounds and
// the look at each fold's vertices had stalled (the judge alone finds the cartoon's one fold left
// at 60K, which this then takes), no vertex moving more than 4.5 mm. Bounded otherwise, it moved
// too far for the folds it took: with steps from where a vertex is now, in its edges as they are
// now, the steps ran away over the passes (on the 1.39M-vertex mesh, whose neck keeps hundreds
// of folds, each step lengthened the neighbours' edges and so their next steps, and a sheet at
// the neck reached 14 cm out in depth); bounded by the edges where the repairs left them, which
// are long at that neck, 3.7 cm; by the rest edges alone, 0.45 of HUMAN.blend's 14 units of
// diagonal, whose arms' long thin triangles then reached out behind the shoulder. As shipped,
// HUMAN.blend's posed sketch keeps 7 folds rather than 12, moved 0.035 at most.
void settle_in_depth(Folding& g, const Mesh& original, const std::vector<uint16_t>& labels, const FoldTopology& f,
                     std::vector<glm::vec3>& deformed) {
  if (g.folds.empty()) return;
  const FlipTest is_flipped(original, deformed, labels, g.turns, &f.rest_normal);
  std::vector<uint8_t> in_region(f.vertex_of.size(), 0);
  std::vector<uint32_t> region, moved, tested;
  // Per welded vertex once looked at: its depth where the repairs left it, and its mean edge
  // length at rest.
  std::vector<float> z_left(f.vertex_of.size(), 0), edge_rest(f.vertex_of.size(), -1);
  const float most = kDepthReachOfSize * glm::length(g.rest_hi - g.rest_lo);
  for (int pass = 0; pass < kDepthPasses && !g.folds.empty(); ++pass) {
    region.clear(), moved.clear();
    for (uint32_t i : g.folds)
      for (uint32_t v : {original.triangles[i].x, original.triangles[i].y, original.triangles[i].z})
        if (!in_region[f.weld[v]] && !g.pinned[f.weld[v]]) in_region[f.weld[v]] = 1, region.push_back(f.weld[v]);
    for (uint32_t w : region) {
      in_region[w] = 0;
      const int n = f.nb_first[w + 1] - f.nb_first[w];
      int best = flipped_around(is_flipped, f, w);
      if (best == 0 || n == 0) continue;
      const glm::vec3 now = deformed[f.vertex_of[w]];
      if (edge_rest[w] < 0) {
        const glm::vec3 at = original.positions[f.vertex_of[w]];
        float edge = 0;
        for (int j = f.nb_first[w]; j < f.nb_first[w + 1]; ++j) edge += glm::length(original.positions[f.vertex_of[f.nb[j]]] - at);
        z_left[w] = now.z, edge_rest[w] = edge / float(n);
      }
      const float z0 = z_left[w], reach = std::min(kDepthReach * edge_rest[w], most);
      float mean_z = 0;
      for (int j = f.nb_first[w]; j < f.nb_first[w + 1]; ++j) mean_z += deformed[f.vertex_of[f.nb[j]]].z;
      mean_z /= float(n);
      auto put = [&](float z) {
        for (uint32_t j = f.at_first[w]; j < f.at_first[w + 1]; ++j) deformed[f.at[j]].z = z;
      };
      float keep = now.z;
      const float steps[] = {0.25f, -0.25f, 0.5f, -0.5f, 1, -1, 2, -2};  // in mean edges
      auto consider = [&](float z) {
        put(std::clamp(z, z0 - reach, z0 + reach));
        const int flipped = flipped_around(is_flipped, f, w);
        if (flipped < best) best = flipped, keep = deformed[f.vertex_of[w]].z;
      };
      consider(mean_z);
      consider(0.5f * (now.z + mean_z));
      for (float step : steps) consider(z0 + step * edge_rest[w]);
      put(keep);
      if (keep != now.z) moved.push_back(w);
    }
    if (moved.empty()) break;
    // The folds again: those there were, and the triangles around what moved.
    tested = g.folds;
    for (uint32_t w : moved)
      for (uint32_t k = f.tri_first[w]; k < f.tri_first[w + 1]; ++k) tested.push_back(f.tri_of[k]);
    std::sort(tested.begin(), tested.end());
    tested.erase(std::unique(tested.begin(), tested.end()), tested.end());
    g.folds.clear();
    for (uint32_t i : tested)
      if (is_flipped(i)) g.folds.push_back(i);
  }
}
}  // namespace

size_t relax_folds(const Mesh& original, const std::vector<uint16_t>& labels, size_t part_count, const FoldTopology& f,
                   const std::vector<uint8_t>& outline, const std::vector<DrawnBound>& drawn, std::vector<glm::vec3>& deformed,
                   Unfold how, const SharesOf& shares_of, const CoarseCopy* coarse) {
  // A repair that leaves folds runs again from where it ended, its rings and reshaped triangles
  // starting afresh around the few folds left, until none is left or one makes things worse (it
  // is undone, and all being as it was, the next would do the same). One that leaves as many
  // folds as it found has still moved them, and the next may take them. Stopping there left, on
  // the mild edit and the heavy, heroic, cartoon and posed sketches, 1, 5, 1, 0 and 0 folds at 60K
  // vertices, 0, 2, 2, 2 and 31 at 104K and 0, 2, 0, 3 and 23 at 235K; going on leaves none at
  // 60K, 0, 0, 0, 2 and 14 at 104K and 0, 0, 0, 3 and 23 at 235K, for 2 ms at most (the posed
  // sketch at 104K). The first stops early: its
  // last rounds crawl over folds that a fresh repair takes quickly (measured at 104K vertices on
  // four sketches: 257 folds left after one repair of 40 rounds, 14 after four, 17 after a first
  // of 12 rounds and three of 40, in three quarters of the time). The repairs after the first
  // start from the folds the last one left, so they cost little (0.2-1.5 ms each at 104K), and up
  // to eleven are run (with three, the cartoon sketch kept a fold at 104K vertices; with seven,
  // the heavy sketch kept 2 there).
  if (how == Unfold::None) return 0;
  Folding g = folding(original, labels, part_count, f, deformed, true);
  if (g.folds.empty()) return 0;  // nothing to repair, and nothing moves
  const bool anchored = how == Unfold::Outline && outline.size() == f.vertex_of.size() && f.vertex_of.size() < kFineMeshVertices;
  size_t left = repair(original, labels, part_count, f, outline, drawn, deformed, how, shares_of, coarse, kFirstRounds, g, anchored);
  // The first repair moves the most (through a coarse copy, much of the mesh), and so the parts'
  // turns, which the folds are judged by: they are taken again after it, and the folds found again.
  if (left > 0) {
    rejudge(g, original, labels, part_count, f, deformed);
    left = g.folds.size();
  }
  for (int again = 1; again < kRepairs && left > 0; ++again) {
    left = repair(original, labels, part_count, f, outline, drawn, deformed, how, shares_of, coarse, kRounds, g);
    if (g.undone) break;  // all is as it was, so another repair would do the same
  }
  // The folds left, as Metrics counts them: judged by the parts' turns where the repairs left
  // them (the repairs after the first judge by the turns after it, and may leave a fold those do
  // not see), and settled in depth.
  rejudge(g, original, labels, part_count, f, deformed);
  settle_in_depth(g, original, labels, f, deformed);
  return g.folds.size();
}

}  // namespace scaffold::deform
