// scaffold — deformation library. SPDX-License-Identifier: MIT
#include "nodes/deform/folds.h"

#include "nodes/geometry/hull.h"
#include "nodes/mesh/surface.h"

#include <algorithm>
#include <cmath>
#include <numeric>

namespace scaffold::deform {

std::vector<double> part_turns(const Mesh& original, const std::vector<glm::vec3>& deformed, const std::vector<uint16_t>& labels,
                               size_t P) {
  std::vector<glm::dvec3> c0(P, glm::dvec3(0)), c1(P, glm::dvec3(0));
  std::vector<size_t> n(P, 0);
  for (size_t v = 0; v < original.vertex_count(); ++v)
    c0[labels[v]] += glm::dvec3(original.positions[v]), c1[labels[v]] += glm::dvec3(deformed[v]), ++n[labels[v]];
  for (size_t p = 0; p < P; ++p)
    if (n[p]) c0[p] /= double(n[p]), c1[p] /= double(n[p]);
  std::vector<double> dot(P, 0), cross(P, 0), turn(P, 0);
  for (size_t v = 0; v < original.vertex_count(); ++v) {
    const int p = labels[v];
    const glm::dvec2 a = glm::dvec2(original.positions[v]) - glm::dvec2(c0[p]), b = glm::dvec2(deformed[v]) - glm::dvec2(c1[p]);
    dot[p] += a.x * b.x + a.y * b.y;
    cross[p] += a.x * b.y - a.y * b.x;
  }
  for (size_t p = 0; p < P; ++p) turn[p] = std::atan2(cross[p], dot[p]);
  return turn;
}

namespace {
// The flip test, with each part's turn as its cosine and sine.
struct FlipTest {
  const Mesh& original;
  const std::vector<glm::vec3>& deformed;
  const std::vector<uint16_t>& labels;
  std::vector<double> cs, sn;
  FlipTest(const Mesh& o, const std::vector<glm::vec3>& d, const std::vector<uint16_t>& l, const std::vector<double>& turns)
      : original(o), deformed(d), labels(l) {
    for (double t : turns) cs.push_back(std::cos(t)), sn.push_back(std::sin(t));
  }
  bool operator()(uint32_t i) const {
    const glm::uvec3& t = original.triangles[i];
    const int p = labels[t.x];
    const glm::vec3 a0 = original.positions[t.x], a1 = deformed[t.x];
    const glm::vec3 n0 = glm::cross(original.positions[t.y] - a0, original.positions[t.z] - a0);
    const glm::vec3 n1 = glm::cross(deformed[t.y] - a1, deformed[t.z] - a1);
    const double rx = cs[p] * n0.x - sn[p] * n0.y, ry = sn[p] * n0.x + cs[p] * n0.y;
    return rx * n1.x + ry * n1.y + double(n0.z) * n1.z < 0;
  }
};
}  // namespace

std::vector<uint32_t> flipped_triangles(const Mesh& original, const std::vector<glm::vec3>& deformed, const std::vector<uint16_t>& labels,
                                        const std::vector<double>& turns) {
  const FlipTest is_flipped(original, deformed, labels, turns);
  std::vector<uint32_t> out;
  for (uint32_t i = 0; i < original.triangles.size(); ++i)
    if (is_flipped(i)) out.push_back(i);
  return out;
}

FoldTopology fold_topology(const Mesh& mesh) {
  FoldTopology f;
  // The welded surface segmentation works on: its vertices and edges are the repair's.
  const Surface s = make_surface(mesh);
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
  rows(f.tri_first, f.tri_of, 3 * mesh.triangles.size(), [&](auto&& put) {
    for (size_t i = 0; i < mesh.triangles.size(); ++i)
      for (uint32_t v : {mesh.triangles[i].x, mesh.triangles[i].y, mesh.triangles[i].z}) put(f.weld[v], static_cast<uint32_t>(i));
  });
  return f;
}

size_t relax_folds(const Mesh& original, const std::vector<uint16_t>& labels, size_t part_count, const FoldTopology& f,
                   std::vector<glm::vec3>& deformed, Unfold how, int rounds) {
  if (how == Unfold::None) return 0;
  const std::vector<double> turns = part_turns(original, deformed, labels, part_count);
  const FlipTest is_flipped(original, deformed, labels, turns);
  std::vector<uint32_t> folds = flipped_triangles(original, deformed, labels, turns);
  const size_t before = folds.size();
  if (folds.empty()) return 0;
  // With Unfold::All a persisting fold draws in one more ring of neighbours every 10 rounds, up
  // to 2: wider, and the smoothing starts to move the parts' outlines (measured on four sketches).
  const int kGrow = 10, kMaxReach = how == Unfold::All ? 2 : 0;
  std::vector<std::pair<uint32_t, glm::vec3>> saved;  // warped positions of what the repair moves, for an undo
  const size_t W = f.vertex_of.size();
  std::vector<glm::dvec3> d(W);
  for (size_t w = 0; w < W; ++w) d[w] = glm::dvec3(deformed[f.vertex_of[w]]) - glm::dvec3(original.positions[f.vertex_of[w]]);
  // What the warp left where it was (a part whose target is its source) stays there.
  glm::dvec3 lo(1e300), hi(-1e300);
  for (const auto& p : original.positions) lo = glm::min(lo, glm::dvec3(p)), hi = glm::max(hi, glm::dvec3(p));
  const double still = 1e-6 * glm::length(hi - lo);
  std::vector<bool> pinned(W);
  std::vector<uint8_t> moved(W, 0), on_outline(W, 0);
  for (size_t w = 0; w < W; ++w) pinned[w] = glm::length(d[w]) < still;
  if (how == Unfold::Outline) {
    // The vertices on each part's front-view outline (the convex hull of its warped XY) hold the
    // part's drawn shape: they stay.
    // Only the parts a fold touches need it.
    std::vector<bool> folded(part_count, false);
    for (uint32_t i : folds)
      for (uint32_t v : {original.triangles[i].x, original.triangles[i].y, original.triangles[i].z}) folded[labels[v]] = true;
    std::vector<std::vector<glm::dvec2>> pts(part_count);
    std::vector<std::vector<int>> who(part_count);
    for (size_t w = 0; w < W; ++w) {
      const int v = f.vertex_of[w];
      if (!folded[labels[v]]) continue;
      pts[labels[v]].emplace_back(deformed[v].x, deformed[v].y);
      who[labels[v]].push_back(static_cast<int>(w));
    }
    for (size_t p = 0; p < part_count; ++p) {
      if (pts[p].empty()) continue;
      const auto hull = geometry::convex_hull(pts[p]);
      std::vector<std::pair<double, double>> h;
      for (const auto& q : hull) h.emplace_back(q.x, q.y);
      std::sort(h.begin(), h.end());
      for (size_t i = 0; i < pts[p].size(); ++i)
        if (std::binary_search(h.begin(), h.end(), std::pair{pts[p][i].x, pts[p][i].y})) on_outline[who[p][i]] = 1;
    }
  }
  // How far around each persisting fold the smoothing reaches, growing every few rounds.
  std::vector<uint8_t> reach(kMaxReach > 0 ? original.triangles.size() : 0, 0);
  std::vector<uint32_t> region, stamp(W, 0), seen(original.triangles.size(), 0), frontier, next_ring, next;
  std::vector<glm::dvec3> updated;
  uint32_t round_id = 0;
  size_t fewest = folds.size();
  int stalled = 0;  // rounds since the count last fell: folds held by pinned outlines stay
  for (int round = 0; round < rounds && !folds.empty() && stalled < 10; ++round) {
    ++round_id;
    region.clear();
    for (uint32_t i : folds) {
      const int rings = kMaxReach > 0 ? (round % kGrow == kGrow - 1 && reach[i] < kMaxReach ? ++reach[i] : reach[i]) : 0;
      // The fold's vertices, and `reach` rings around them.
      frontier.clear();
      for (uint32_t v : {original.triangles[i].x, original.triangles[i].y, original.triangles[i].z})
        if (stamp[f.weld[v]] != round_id) stamp[f.weld[v]] = round_id, region.push_back(f.weld[v]), frontier.push_back(f.weld[v]);
      for (int r = 0; r < rings; ++r) {
        next_ring.clear();
        for (uint32_t w : frontier)
          for (int k = f.nb_first[w]; k < f.nb_first[w + 1]; ++k)
            if (stamp[f.nb[k]] != round_id) stamp[f.nb[k]] = round_id, region.push_back(f.nb[k]), next_ring.push_back(f.nb[k]);
        frontier.swap(next_ring);
      }
    }
    region.erase(std::remove_if(region.begin(), region.end(), [&](uint32_t w) { return pinned[w]; }), region.end());
    updated.resize(region.size());
    for (size_t k = 0; k < region.size(); ++k) {
      const uint32_t w = region[k];
      glm::dvec3 mean(0);
      for (int j = f.nb_first[w]; j < f.nb_first[w + 1]; ++j) mean += d[f.nb[j]];
      const int n = f.nb_first[w + 1] - f.nb_first[w];
      updated[k] = n ? 0.5 * d[w] + 0.5 * mean / double(n) : d[w];
      // An outline vertex keeps its place in the front view and moves in depth only.
      if (on_outline[w]) updated[k].x = d[w].x, updated[k].y = d[w].y;
    }
    // Write the region back to every mesh vertex at it, and look again at the triangles on it.
    for (size_t k = 0; k < region.size(); ++k) {
      const uint32_t w = region[k];
      d[w] = updated[k];
      for (uint32_t j = f.at_first[w]; j < f.at_first[w + 1]; ++j) {
        if (!moved[w]) saved.emplace_back(f.at[j], deformed[f.at[j]]);
        deformed[f.at[j]] = glm::vec3(glm::dvec3(original.positions[f.at[j]]) + updated[k]);
      }
      moved[w] = 1;
    }
    next.clear();
    auto recheck = [&](uint32_t i) {
      if (seen[i] == round_id) return;
      seen[i] = round_id;
      if (is_flipped(i)) next.push_back(i);
    };
    for (uint32_t w : region)
      for (uint32_t k = f.tri_first[w]; k < f.tri_first[w + 1]; ++k) recheck(f.tri_of[k]);
    for (uint32_t i : folds) recheck(i);
    folds.swap(next);
    if (folds.size() < fewest) fewest = folds.size(), stalled = 0;
    else ++stalled;
  }
  // A repair that made things worse (a fold spread by smoothing a limb that turns a long way) is
  // undone.
  if (folds.size() > before) {
    for (const auto& [v, p] : saved) deformed[v] = p;
    return before;
  }
  return folds.size();
}

}  // namespace scaffold::deform
