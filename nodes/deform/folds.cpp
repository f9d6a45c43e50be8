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
  // Flipped under the turn of every part its vertices belong to: a triangle between an arm that
  // turned and a chest that did not may turn with either.
  bool operator()(uint32_t i) const {
    const glm::uvec3& t = original.triangles[i];
    const glm::vec3 a0 = original.positions[t.x], a1 = deformed[t.x];
    const glm::vec3 n0 = glm::cross(original.positions[t.y] - a0, original.positions[t.z] - a0);
    const glm::vec3 n1 = glm::cross(deformed[t.y] - a1, deformed[t.z] - a1);
    const int ps[3] = {labels[t.x], labels[t.y], labels[t.z]};
    for (int k = 0; k < 3; ++k) {
      const int p = ps[k];
      if ((k == 1 && p == ps[0]) || (k == 2 && (p == ps[0] || p == ps[1]))) continue;
      const double rx = cs[p] * n0.x - sn[p] * n0.y, ry = sn[p] * n0.x + cs[p] * n0.y;
      if (rx * n1.x + ry * n1.y + double(n0.z) * n1.z >= 0) return false;
    }
    return true;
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

// A direction's place around the square |x| + |y| = 1, from 0 to 4 counter-clockwise from +x:
// monotonic in the angle and free of trigonometry (the repair asks at every step).
double DrawnBound::around(glm::dvec2 d) {
  const double s = std::abs(d.x) + std::abs(d.y);
  if (s <= 0) return 0;
  const double x = d.x / s, y = d.y / s;
  if (y >= 0) return x >= 0 ? y : 1 - x;
  return x < 0 ? 2 - y : 3 + x;
}

glm::dvec2 DrawnBound::direction(double a) {
  a = std::fmod(a, 4.0);
  if (a < 1) return {1 - a, a};
  if (a < 2) return {1 - a, 2 - a};
  if (a < 3) return {a - 3, 2 - a};
  return {a - 3, a - 4};
}

double DrawnBound::reach_toward(glm::dvec2 p) const {
  const double x = around(p - centre) / 4 * kAngles;
  const int i = static_cast<int>(x) % kAngles;
  const double f = x - std::floor(x);
  return (1 - f) * radius[i] + f * radius[(i + 1) % kAngles];
}

size_t relax_folds(const Mesh& original, const std::vector<uint16_t>& labels, size_t part_count, const FoldTopology& f,
                   const std::vector<uint8_t>& outline, const std::vector<DrawnBound>& drawn, std::vector<glm::vec3>& deformed,
                   Unfold how, const SharesOf& shares_of) {
  if (how == Unfold::None) return 0;
  const std::vector<double> turns = part_turns(original, deformed, labels, part_count);
  const FlipTest is_flipped(original, deformed, labels, turns);
  std::vector<uint32_t> folds = flipped_triangles(original, deformed, labels, turns);
  const size_t before = folds.size();
  if (folds.empty()) return 0;
  // Measured on four sketches: each round is a few Gauss-Seidel sweeps over the folds and rings
  // around them, which widen as a fold persists; a fold still there after kRingFrom rounds has its
  // neighbouring triangles reshaped too, and with Unfold::Outline a fold still there after the
  // first round frees its outline vertices.
  const int kRounds = 40, kSweeps = 4, kRingFrom = 4, kUnlockFrom = 1, kMaxRings = 6, kStall = 4, kRingEvery = 2;
  const size_t W = f.vertex_of.size(), T = original.triangles.size();
  const std::vector<glm::vec3> guide = deformed;  // the warp, whose edges the repair keeps where it can
  // What the warp left where it was (a part whose target is its source) stays there.
  glm::dvec3 lo(1e300), hi(-1e300);
  for (const auto& p : original.positions) lo = glm::min(lo, glm::dvec3(p)), hi = glm::max(hi, glm::dvec3(p));
  const double still = 1e-6 * glm::length(hi - lo);
  std::vector<uint8_t> pinned(W);
  for (size_t w = 0; w < W; ++w) pinned[w] = glm::length(guide[f.vertex_of[w]] - original.positions[f.vertex_of[w]]) < still;
  // Vertices whose x and y are held: with Unfold::Outline, the parts' outlines, until a fold
  // there persists.
  std::vector<uint8_t> hold = how == Unfold::Outline && outline.size() == W ? outline : std::vector<uint8_t>(W, 0);
  // The triangles the repair reshapes, each toward its rest shape turned as its vertices' parts
  // turned (by their shares in the warp) and scaled as the warp scaled around it.
  std::vector<int> slot(T, -1);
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
  auto reshape = [&](uint32_t i) {
    if (slot[i] >= 0) return;
    const glm::uvec3 t = original.triangles[i];
    glm::dvec2 r = vertex_turn(t.x) + vertex_turn(t.y) + vertex_turn(t.z);
    r = glm::length(r) > 0 ? r / glm::length(r) : glm::dvec2(1, 0);
    double warped = 0, rest = 0;
    for (uint32_t v : {t.x, t.y, t.z}) {
      const int w = f.weld[v];
      for (int j = f.nb_first[w]; j < f.nb_first[w + 1]; ++j) {
        const int a = f.vertex_of[w], b = f.vertex_of[f.nb[j]];
        warped += glm::length(guide[b] - guide[a]);
        rest += glm::length(original.positions[b] - original.positions[a]);
      }
    }
    slot[i] = static_cast<int>(turn_of.size());
    turn_of.push_back(r);
    scale_of.push_back(rest > 0 ? warped / rest : 1.0);
  };
  // The energy's terms at each region vertex w, for a round's sweeps: for each of its triangles'
  // edges (u, w), the other end u, the target edge from u to w, and the weight 1 / |rest edge|^2.
  struct Term {
    uint32_t u;
    float weight;
    glm::vec3 edge;
  };
  std::vector<uint32_t> term_first;
  std::vector<Term> terms;
  auto gather = [&](const std::vector<uint32_t>& region) {
    term_first.assign(1, 0);
    terms.clear();
    for (uint32_t w : region) {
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
          glm::dvec3 e;
          if (slot[i] >= 0) {
            const glm::dvec2 r = turn_of[slot[i]];
            e = scale_of[slot[i]] * glm::dvec3(r.x * rest.x - r.y * rest.y, r.y * rest.x + r.x * rest.y, rest.z);
          } else {
            e = glm::dvec3(guide[a]) - glm::dvec3(guide[u]);
          }
          terms.push_back({u, static_cast<float>(1 / l2), glm::vec3(e)});
        }
      }
      term_first.push_back(static_cast<uint32_t>(terms.size()));
    }
  };
  // Where a vertex may go: an outline vertex (held) keeps its place in the front view; any other
  // stays within the drawing of each part it belongs to (a vertex where two parts' vertices meet
  // belongs to both), or no further out than the warp put it.
  auto bound = [&](uint32_t w, glm::vec3 x) {
    for (uint32_t j = f.at_first[w]; j < f.at_first[w + 1]; ++j) {
      const int p = labels[f.at[j]];
      if (p >= static_cast<int>(drawn.size()) || drawn[p].radius.empty() || (j > f.at_first[w] && p == labels[f.at[j - 1]])) continue;
      const DrawnBound& d = drawn[p];
      const glm::dvec2 to(x.x - d.centre.x, x.y - d.centre.y);
      const double r = glm::length(to);
      if (r <= d.inner) continue;
      const glm::vec3 warped = guide[f.at[j]];
      const double limit = std::max(d.reach_toward(glm::dvec2(x.x, x.y)), glm::length(glm::dvec2(warped.x, warped.y) - d.centre));
      if (r > limit) x.x = static_cast<float>(d.centre.x + to.x * limit / r), x.y = static_cast<float>(d.centre.y + to.y * limit / r);
    }
    return x;
  };
  auto constrain = [&](uint32_t w, glm::vec3 x) {
    const glm::vec3 now = deformed[f.vertex_of[w]];
    if (hold[w]) x.x = now.x, x.y = now.y;
    else if (!drawn.empty()) x = bound(w, x);
    return x;
  };
  // One Gauss-Seidel step at the k-th region vertex: the weighted mean of its terms' u + edge.
  auto relax = [&](size_t k, uint32_t w) {
    glm::vec3 num(0);
    float den = 0;
    for (uint32_t j = term_first[k]; j < term_first[k + 1]; ++j) {
      const Term& e = terms[j];
      num += e.weight * (deformed[e.u] + e.edge);
      den += e.weight;
    }
    if (den <= 0) return;
    const glm::vec3 x = constrain(w, num / den);
    for (uint32_t j = f.at_first[w]; j < f.at_first[w + 1]; ++j) deformed[f.at[j]] = x;
  };
  std::vector<std::pair<uint32_t, glm::vec3>> saved;  // warped positions of what the repair moves, for an undo
  std::vector<uint8_t> moved(W, 0);
  std::vector<uint32_t> region, stamp(W, 0), seen(T, 0), frontier, next_ring, next;
  uint32_t round_id = 0;
  // The folds after moving `region`: its triangles and the folds before, looked at again.
  auto refold = [&] {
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
  };
  size_t fewest = folds.size();
  int stalled = 0;  // rounds since the count last fell
  for (int round = 0; round < kRounds && !folds.empty() && stalled < kStall; ++round) {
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
  auto flipped_around = [&](uint32_t w) {
    int n = 0;
    for (uint32_t k = f.tri_first[w]; k < f.tri_first[w + 1]; ++k) n += is_flipped(f.tri_of[k]);
    return n;
  };
  for (int pass = 0; pass < 8 && !folds.empty(); ++pass) {
    ++round_id;
    region.clear();
    for (uint32_t i : folds)
      for (uint32_t v : {original.triangles[i].x, original.triangles[i].y, original.triangles[i].z})
        if (stamp[f.weld[v]] != round_id && !pinned[f.weld[v]]) stamp[f.weld[v]] = round_id, region.push_back(f.weld[v]);
    bool improved = false;
    for (uint32_t w : region) {
      int best = flipped_around(w);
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
        const int k = flipped_around(w);
        if (k < best) best = k, keep = x;
      }
      put(keep);
      if (keep != now) {
        improved = true;
        if (!moved[w]) {
          moved[w] = 1;
          for (uint32_t j = f.at_first[w]; j < f.at_first[w + 1]; ++j) saved.emplace_back(f.at[j], now);
        }
      }
    }
    refold();
    if (!improved) break;
  }
  // A repair that made things worse is undone.
  if (folds.size() > before) {
    for (const auto& [v, p] : saved) deformed[v] = p;
    return before;
  }
  return folds.size();
}

}  // namespace scaffold::deform
