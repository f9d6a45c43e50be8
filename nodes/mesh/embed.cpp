// scaffold — mesh library. SPDX-License-Identifier: MIT
// Landmark embedding. Pinocchio's medial-surface search and CGAL's mean-curvature-flow skeleton
// both need a closed, manifold, single-piece mesh, which the meshes artists have rarely are;
// geodesic distances over the edge graph need nothing of the kind, and no library offers this
// matching of a template to them, so it is written here.
#include "nodes/mesh/embed.h"

#include <algorithm>
#include <array>
#include <cmath>
#include <cstdio>
#include <map>
#include <numeric>
#include <set>
#include <stdexcept>
#include <tuple>

#include <boost/pending/disjoint_sets.hpp>

#include "nodes/mesh/surface.h"

namespace scaffold {

namespace {

// The maxima of `g` that stand out by at least `min_persistence`: sweeping from the highest
// value down, a maximum starts a region and dies when its region meets one with a higher
// maximum; its persistence is how far the sweep went meanwhile (for a limb, its length).
std::map<int, double> persistent_maxima(const Surface& s, const std::vector<double>& g, double min_persistence) {
  const size_t N = g.size();
  std::vector<int> order(N);
  std::iota(order.begin(), order.end(), 0);
  std::sort(order.begin(), order.end(), [&](int a, int b) { return g[a] > g[b]; });
  std::vector<int> up(N, -1), peak(N, -1);  // union-find over swept vertices; peak of each root
  auto find = [&](int v) {
    while (up[v] != v) v = up[v] = up[up[v]];
    return v;
  };
  std::map<int, double> out;  // maximum -> persistence
  for (int v : order) {
    if (!std::isfinite(g[v])) continue;
    up[v] = v, peak[v] = v;
    for (int k = s.first[v]; k < s.first[v + 1]; ++k) {
      const int u = s.adj[k];
      if (up[u] < 0) continue;
      int a = find(u), b = find(v);
      if (a == b) continue;
      if (g[peak[a]] < g[peak[b]]) std::swap(a, b);  // a keeps the higher peak
      if (peak[b] != v && g[peak[b]] - g[v] >= min_persistence) out[peak[b]] = g[peak[b]] - g[v];
      up[b] = a;
    }
  }
  for (size_t v = 0; v < N; ++v)
    if (up[v] == static_cast<int>(v)) out[peak[v]] = g[peak[v]];  // each region's survivor
  return out;
}

// Whether a loop of perimeter `per` is suddenly larger than those before it, `seen` (half as large
// again as their median, after four): up a limb, where it meets the body (the armpit, the crotch).
bool grows_suddenly(const std::vector<double>& seen, double per) {
  if (seen.size() < 4) return false;
  std::vector<double> sorted = seen;
  std::nth_element(sorted.begin(), sorted.begin() + sorted.size() / 2, sorted.end());
  return per > 1.5 * sorted[sorted.size() / 2];
}

// The edges of the surface (by the index of their entry in the compressed rows, lower end first)
// and the triangles on each, so that the pieces of a level set can be told apart.
struct EdgeTriangles {
  std::vector<int> head, next, tri;  // per edge its first triangle slot; slots chain on
  std::vector<std::array<int, 3>> edges_of;  // per triangle
  explicit EdgeTriangles(const Surface& s) : head(s.adj.size(), -1) {
    auto id = [&](int a, int b) {
      if (a > b) std::swap(a, b);
      for (int k = s.first[a]; k < s.first[a + 1]; ++k)
        if (s.adj[k] == b) return k;
      return -1;
    };
    for (size_t t = 0; t < s.triangles.size(); ++t) {
      const auto& w = s.triangles[t];
      edges_of.push_back({id(w.x, w.y), id(w.y, w.z), id(w.z, w.x)});
      for (int e : edges_of.back()) {
        tri.push_back(static_cast<int>(t));
        next.push_back(head[e]);
        head[e] = static_cast<int>(tri.size()) - 1;
      }
    }
  }
};

// The level sets of one geodesic distance: the edges sorted by their lower end, so that the edges
// one level crosses are found by binary search.
class LevelSets {
 public:
  LevelSets(const Surface& s, const EdgeTriangles& et, const std::vector<double>& g) : s_(s), et_(et), mark_(s.adj.size(), -1) {
    for (size_t v = 0; v + 1 < s.first.size(); ++v)
      for (int k = s.first[v]; k < s.first[v + 1]; ++k) {
        const int u = s.adj[k];
        if (u < static_cast<int>(v) || !std::isfinite(g[v]) || !std::isfinite(g[u]) || g[v] == g[u]) continue;
        const bool up = g[v] < g[u];
        edges_.push_back({std::min(g[v], g[u]), std::max(g[v], g[u]), up ? static_cast<int>(v) : u, up ? u : static_cast<int>(v), k});
        longest_ = std::max(longest_, edges_.back().hi - edges_.back().lo);
        highest_ = std::max(highest_, edges_.back().hi);
      }
    std::sort(edges_.begin(), edges_.end(), [](const Edge& a, const Edge& b) { return a.lo < b.lo; });
  }

  // The centre of the piece of {g = d} that crosses edge (a, b) (a loop around a limb, where a
  // level has loops elsewhere too): where it crosses the edges, weighted by edge length. False
  // if the level crosses nothing.
  bool centre(double d, int a, int b, glm::dvec3& out, double* perimeter = nullptr) const {
    auto it = std::lower_bound(edges_.begin(), edges_.end(), d - longest_, [](const Edge& e, double x) { return e.lo < x; });
    std::vector<const Edge*> crossing;
    for (; it != edges_.end() && it->lo <= d; ++it)
      if (it->hi >= d) mark_[it->id] = static_cast<int>(crossing.size()), crossing.push_back(&*it);
    if (crossing.empty()) return false;
    // Flood the piece from the edge (a, b) through the triangles its crossings share.
    int seed = -1;
    for (size_t i = 0; i < crossing.size() && seed < 0; ++i)
      if ((crossing[i]->a == a && crossing[i]->b == b) || (crossing[i]->a == b && crossing[i]->b == a)) seed = static_cast<int>(i);
    glm::dvec3 sum(0);
    double weight = 0;
    std::vector<bool> seen(crossing.size(), false);
    std::vector<int> stack;
    if (seed >= 0) stack.push_back(seed), seen[seed] = true;
    auto cross = [&](const Edge& e) { return glm::mix(s_.pos[e.a], s_.pos[e.b], (d - e.lo) / (e.hi - e.lo)); };
    double length = 0;
    while (!stack.empty()) {
      const Edge& e = *crossing[stack.back()];
      stack.pop_back();
      const double l = s_.length[e.id];
      const glm::dvec3 p = cross(e);
      sum += l * p;
      weight += l;
      for (int slot = et_.head[e.id]; slot >= 0; slot = et_.next[slot])
        for (int f : et_.edges_of[et_.tri[slot]]) {
          if (f < 0 || f == e.id || mark_[f] < 0) continue;
          length += glm::length(cross(*crossing[mark_[f]]) - p) / 2;  // each piece of the loop seen from both ends
          if (!seen[mark_[f]]) seen[mark_[f]] = true, stack.push_back(mark_[f]);
        }
    }
    if (perimeter) *perimeter = length;
    for (const Edge* e : crossing) mark_[e->id] = -1;
    if (weight > 0) out = sum / weight;
    return weight > 0;
  }
  double highest() const { return highest_; }

 private:
  struct Edge {
    double lo, hi;
    int a, b;  // the ends at lo and at hi
    int id;
  };
  const Surface& s_;
  const EdgeTriangles& et_;
  std::vector<Edge> edges_;
  mutable std::vector<int> mark_;  // per edge, its place among the current level's crossings
  double longest_ = 0, highest_ = 0;
};

}  // namespace

std::map<std::string, glm::vec3> embed_skeleton(const Mesh& mesh, const anatomy::Anatomy& an, std::vector<std::string>& warnings,
                                                const std::map<std::string, glm::vec3>& given) {
  if (an.skeleton.empty()) throw std::runtime_error(an.path + ": the anatomy has no skeleton template ('bone' lines) to embed");
  // The template as a tree of joints.
  std::vector<std::string> names;
  std::map<std::string, int> index;
  for (const auto& b : an.skeleton)
    for (const std::string* j : {&b.from, &b.to})
      if (!index.count(*j)) index[*j] = static_cast<int>(names.size()), names.push_back(*j);
  const size_t J = names.size();
  std::vector<int> parent(J, -1), child_count(J, 0);
  for (const auto& b : an.skeleton) parent[index[b.to]] = index[b.from], ++child_count[index[b.from]];
  std::vector<glm::dvec3> rest(J);
  for (size_t j = 0; j < J; ++j) {
    const auto it = an.rest.find(names[j]);
    if (it == an.rest.end())
      throw std::runtime_error(an.path + ": joint '" + names[j] + "' has no rest position; embedding needs a 'rest " + names[j] + " X Y Z' line for every joint");
    rest[j] = {it->second.x, it->second.y, it->second.z};
  }
  int root = -1;
  for (size_t j = 0; j < J && root < 0; ++j)
    if (parent[j] < 0) root = static_cast<int>(j);
  std::vector<int> tips;
  for (size_t j = 0; j < J; ++j)
    if (child_count[j] == 0) tips.push_back(static_cast<int>(j));

  Surface s = make_surface(mesh);
  if (s.triangles.empty()) throw std::runtime_error(mesh.source + ": the mesh has no triangles to embed a skeleton in");
  bridge_components(s);

  // The rest pose at the mesh's size: the template's longest extent against the mesh's along the
  // same axis, the boxes' centres together.
  glm::dvec3 rlo(1e300), rhi(-1e300), mlo(1e300), mhi(-1e300);
  for (const auto& r : rest) rlo = glm::min(rlo, r), rhi = glm::max(rhi, r);
  for (const auto& p : s.pos) mlo = glm::min(mlo, p), mhi = glm::max(mhi, p);
  const glm::dvec3 rext = rhi - rlo, mext = mhi - mlo;
  const int axis = rext.x >= rext.y && rext.x >= rext.z ? 0 : rext.y >= rext.z ? 1 : 2;
  const double scale = mext[axis] / std::max(rext[axis], 1e-12);
  const glm::dvec3 rmid = (rlo + rhi) / 2.0, mmid = (mlo + mhi) / 2.0;
  auto placed_rest = [&](int j) { return mmid + scale * (rest[j] - rmid); };
  // Only vertices on the surface's edges take part (a stray vertex on no triangle is unreachable).
  auto on_surface = [&](size_t v) { return s.first[v + 1] > s.first[v]; };
  auto nearest_vertex = [&](const glm::dvec3& p) {
    int best = 0;
    double bd = 1e300;
    for (size_t v = 0; v < s.pos.size(); ++v)
      if (const double d = glm::length(s.pos[v] - p); d < bd && on_surface(v)) bd = d, best = static_cast<int>(v);
    return best;
  };

  // 1. Extremities. A tip on the rest pose's midline (the top of the head) is the mesh's farthest
  // vertex in its direction among those on the midline, so that horns, ears or a ponytail do not
  // stand in for it. The others are matched greedily, nearest pair first, to the persistent
  // maxima of geodesic distance from where the root joint sits and to the farthest vertex in each
  // tip's direction; then each moves to the farthest of the extremities near it (a fingertip, not
  // the thumb beside it).
  const int root_vertex = nearest_vertex(placed_rest(root));
  const std::vector<double> from_root = geodesic(s, {root_vertex});
  std::vector<int> candidates;
  for (const auto& [v, _] : persistent_maxima(s, from_root, 0.04 * scale)) candidates.push_back(v);
  std::vector<int> tip_vertex(J, -1);
  std::vector<int> side_tips;
  for (int t : tips)  // where the caller put it
    if (const auto it = given.find(names[t]); it != given.end()) tip_vertex[t] = nearest_vertex(s.to_unit(it->second));
  for (int t : tips) {
    if (tip_vertex[t] >= 0) continue;
    const glm::dvec3 dir = placed_rest(t) - placed_rest(root);
    const bool central = std::abs(rest[t].x - rmid.x) < 1e-6;
    auto farthest = [&](bool on_midline) {
      int best = -1;
      double bd = -1e300;
      for (size_t v = 0; v < s.pos.size(); ++v) {
        if (!on_surface(v) || (on_midline && std::abs(s.pos[v].x - mmid.x) > 0.02 * scale)) continue;
        if (const double d = glm::dot(s.pos[v] - placed_rest(root), dir); d > bd) bd = d, best = static_cast<int>(v);
      }
      return best;
    };
    // A mesh with no vertex on its midline (a few dozen vertices, or nothing like the anatomy)
    // gives a central tip the farthest vertex in its direction anywhere.
    int best = central ? farthest(true) : -1;
    if (best < 0) best = farthest(false);
    if (best < 0)  // no vertex lies any way at all from the root: the rest pose is not finite
      throw std::runtime_error(mesh.source + ": no vertex lies toward joint '" + names[t] + "' of anatomy '" + an.name + "'s rest pose");
    if (central) tip_vertex[t] = best;
    else candidates.push_back(best), side_tips.push_back(t);
  }
  std::sort(candidates.begin(), candidates.end());
  candidates.erase(std::unique(candidates.begin(), candidates.end()), candidates.end());
  if (candidates.size() < side_tips.size())
    throw std::runtime_error(mesh.source + ": found " + std::to_string(candidates.size()) + " extremities for the " +
                             std::to_string(side_tips.size()) + " limbs of anatomy '" + an.name + "'s skeleton; give Segment a joints file");
  struct Pair {
    double cost;
    int tip, candidate;
  };
  std::vector<Pair> pairs;
  for (int t : side_tips)
    for (int c : candidates) pairs.push_back({glm::length(s.pos[c] - placed_rest(t)), t, c});
  std::sort(pairs.begin(), pairs.end(), [](const Pair& a, const Pair& b) { return a.cost < b.cost; });
  // An extremity has maxima of its own (a foot's toe and heel, a hand's fingers and thumb), and
  // the tip that takes one takes them all: each candidate within a quarter of the height of it,
  // over the surface. Else two tips could share one foot (MD2/sydney.md2 stands with her legs
  // crossed, her feet nearer each other than the rest pose's; both toes were matched to her left
  // foot's toe and heel). A tip already placed (on the midline, or by the joints file) claims its
  // extremity so too. A Dijkstra bounded so costs what the extremity covers.
  std::map<int, int> owner;  // candidate -> the tip whose extremity it is
  auto claim = [&](int t, int v) {
    const std::vector<double> near = geodesic(s, {v}, nullptr, 0.25 * scale);
    for (int c : candidates)
      if (std::isfinite(near[c])) owner.emplace(c, t);
    owner[v] = t;
  };
  for (int t : tips)
    if (tip_vertex[t] >= 0) claim(t, tip_vertex[t]);
  for (const auto& p : pairs)
    if (tip_vertex[p.tip] < 0 && !owner.count(p.candidate)) tip_vertex[p.tip] = p.candidate, claim(p.tip, p.candidate);
  for (int t : side_tips) {
    int& v = tip_vertex[t];
    if (v < 0)
      throw std::runtime_error(mesh.source + ": found no extremity for joint '" + names[t] + "' of anatomy '" + an.name +
                               "'s skeleton that another limb did not take; give Segment a joints file");
    for (int c : candidates) {
      const auto o = owner.find(c);
      if ((o == owner.end() || o->second == t) && glm::length(s.pos[c] - s.pos[v]) < 0.15 * scale && from_root[c] > from_root[v] + 0.05 * scale)
        v = c, owner[c] = t;
    }
    if (glm::length(s.pos[v] - placed_rest(t)) > 0.6 * scale)
      warnings.push_back("embedding: the extremity taken for joint '" + names[t] + "' is far from where the rest pose puts it; check the picture, or give a joints file");
  }

  // 2. Along each limb, from its tip up to the joint where it meets other limbs. A limb's joints
  // come from the level sets of geodesic distance from its tip, each the loop that the tip's
  // shortest path to the root crosses, so that a loop reaching round onto the body beside the
  // limb (an arm hanging against the chest) is left out. Distances between joints are the rest
  // pose's bone lengths, measured straight (geodesic length over a rounded end, such as the
  // skull, is longer).
  const EdgeTriangles edge_triangles(s);
  std::vector<glm::dvec3> at(J);
  std::vector<bool> placed(J, false);
  // One limb, from tip t up: places its joints and returns the joint where it meets the others.
  auto walk = [&](const int t) {
    at[t] = s.pos[tip_vertex[t]];
    placed[t] = true;
    std::vector<int> previous;
    const std::vector<double> g = geodesic(s, {tip_vertex[t]}, &previous);
    int target = root_vertex;  // the farthest other tip: its path crosses the body
    for (const int o : tips)
      if (o != t && g[tip_vertex[o]] > g[target]) target = tip_vertex[o];
    std::vector<int> path{target};  // from there back to the tip
    while (previous[path.back()] >= 0) path.push_back(previous[path.back()]);
    std::reverse(path.begin(), path.end());
    const LevelSets levels(s, edge_triangles, g);
    auto centre = [&](double d, glm::dvec3& out, double* perimeter = nullptr) {
      const auto it = std::lower_bound(path.begin(), path.end(), d, [&](int v, double x) { return g[v] < x; });
      if (it == path.begin() || it == path.end()) return false;
      return levels.centre(d, *(it - 1), *it, out, perimeter);
    };
    // The limb's length: the rest pose's, unless the level sets show where the limb meets the
    // body, where the loop around it suddenly grows (the armpit, the crotch). Only limbs of two
    // bones or more are measured so: a head's loops grow and shrink over the skull and jaw.
    double rest_length = 0;
    int bones = 0;
    for (int j = t; parent[j] >= 0 && parent[j] != root && child_count[parent[j]] == 1; j = parent[j], ++bones)
      rest_length += scale * glm::length(rest[j] - rest[parent[j]]);
    double k = 1;
    if (bones >= 2) {
      std::vector<double> seen;
      for (double d = 0.25 * rest_length; d < 1.8 * rest_length; d += rest_length / 40) {
        glm::dvec3 c;
        double per = 0;
        if (!centre(d, c, &per)) continue;
        if (d >= 0.5 * rest_length && grows_suddenly(seen, per)) {
          // Where the loop jumps says the limb's length to within about a tenth (the crotch lies
          // below the hip joint, the armpit about level with the shoulder's), so within a tenth
          // the rest pose is trusted and beyond it the mesh.
          const double measured = std::clamp(d / rest_length, 0.6, 1.6);
          k = 1 + std::copysign(std::max(0.0, std::abs(measured - 1) - 0.1), measured - 1);
          break;
        }
        seen.push_back(per);
      }
    }
    // A joint the limb goes on beyond (the limb's root, where it meets the body, is the last).
    auto inner = [&](int joint) { return parent[joint] >= 0 && parent[joint] != root && child_count[parent[joint]] == 1; };
    // Where a limb held bent (a leg stepping back, an arm bent at the elbow) bends. The rest pose's
    // proportions place such a joint only as well as the character's own match them:
    // MD2/sydney.md2's right leg steps back, and her shin, a quarter longer than the rest pose's,
    // put her knee three units (0.06 of her height) below where the leg bends. The bend is the
    // centre of a loop within 30% of the bone's length from `from` (the joint before), where the
    // loops' centres run straight from `from` to it and on from it for most of the next bone
    // (within 0.06 of the bone, root mean square), turning by 30 to 90 degrees, and lie at least
    // three times as far off the one line from `from` to where they end. Below 30 degrees a limb
    // is as good as straight; past a right angle (sydney's raised left arm, folded at the elbow)
    // the loops about the fold cut across both bones, and their centres are no guide. The centres
    // are followed only up to where the limb meets the body. Returns the loop's level and puts
    // its centre in `out`; -1 where the limb runs straight.
    //
    // Measured: sydney's right knee and elbow move to their bends; under StWarp, on the four
    // sketches, her right shin's IoU goes from 0.27-0.42 to 0.98, her right upper arm's from
    // 0.45-0.59 to 0.85-0.87, her mean from 0.75-0.77 to 0.81-0.84. human.zae's elbows come to
    // 0.013 of its height from the hand-placed ones, from 0.022 (every pipeline's mean part IoU up
    // 0.002-0.011); the other meshes of assimp-testmodels embed as before.
    auto bend = [&](const glm::dvec3& from, double bone, double next, double start, glm::dvec3& out) {
      std::vector<std::pair<double, glm::dvec3>> cs;  // (level, centre), up the limb
      const double step = bone / 16;
      std::vector<double> perimeters;
      for (double d = start + step; d <= levels.highest(); d += step) {
        glm::dvec3 m;
        double per = 0;
        if (!centre(d, m, &per)) continue;
        if (grows_suddenly(perimeters, per)) break;  // the body: the centres beyond veer toward it
        perimeters.push_back(per);
        cs.emplace_back(d, m);
        if (glm::length(m - from) > 1.4 * bone + next) break;
      }
      // The root mean square distance of the centres a..b from the line through p and q.
      auto off = [&](size_t a, size_t b, const glm::dvec3& p, const glm::dvec3& q) {
        const glm::dvec3 u = glm::normalize(q - p);
        double sum = 0;
        for (size_t i = a; i <= b; ++i) {
          const glm::dvec3 r = cs[i].second - p;
          sum += glm::dot(r, r) - glm::dot(r, u) * glm::dot(r, u);
        }
        return std::sqrt(sum / double(b - a + 1));
      };
      double best = 1e300, best_level = -1;
      for (size_t i = 1; i < cs.size(); ++i) {
        const glm::dvec3& knee = cs[i].second;
        const double r = glm::length(knee - from);
        if (r < 0.7 * bone || r > 1.3 * bone) continue;
        size_t m = i + 1;
        while (m < cs.size() && glm::length(cs[m].second - knee) < 0.8 * next) ++m;
        if (m >= cs.size()) continue;
        const double turn = glm::dot(glm::normalize(knee - from), glm::normalize(cs[m].second - knee));  // its cosine
        if (turn > std::cos(glm::radians(30.0)) || turn < 0) continue;
        const double e = std::max(off(0, i, from, knee), off(i, m, knee, cs[m].second));
        if (e < best && e <= 0.06 * bone && off(0, m, from, cs[m].second) >= 3 * e) best = e, best_level = cs[i].first, out = knee;
      }
      return best_level;
    };
    double level = 0;  // about the level of the joint before
    double shortened = 0;  // what a bend added to the bone before, taken off this one
    int j = t;
    while (inner(j)) {
      const double bone = k * scale * glm::length(rest[j] - rest[parent[j]]) - shortened;
      const glm::dvec3 from = at[j];
      const double from_level = level;
      shortened = 0;
      // The first level whose centre lies 0.6 of the bone from the joint before: a clean ring
      // around the limb, short of where it meets the body; the joint is on the line from the
      // joint before through that centre, at the bone's length.
      const double want = 0.6 * bone, step = bone / 16, last = std::min(level + 3 * bone, levels.highest());
      double lo = level, hi = -1;
      glm::dvec3 c = from, m;
      for (double d = level + step; d <= last; d += step) {
        if (!centre(d, m)) continue;
        if (glm::length(m - from) >= want) {
          hi = d;
          c = m;
          break;
        }
        lo = d;
      }
      if (hi < 0) {  // the limb ends short of the bone: as far as it goes
        centre(last, c);
        hi = last;
      } else {
        for (int it = 0; it < 12; ++it) {
          const double mid = (lo + hi) / 2;
          if (!centre(mid, m)) break;
          (glm::length(m - from) < want ? lo : hi) = mid;
          if (glm::length(m - from) >= want) c = m;
        }
      }
      const glm::dvec3 dir = glm::length(c - from) > 1e-12 ? glm::normalize(c - from) : glm::dvec3(0);
      level = hi + 0.4 * bone;
      const int before = j;
      j = parent[j];
      at[j] = from + bone * dir;
      placed[j] = true;
      // Only a joint between two long bones bends so (a knee, an elbow): not one next to the tip
      // (an ankle's bend is the foot's own shape), nor the limb's root.
      if (before != t && inner(j)) {
        const double next = k * scale * glm::length(rest[j] - rest[parent[j]]);
        glm::dvec3 knee;
        if (const double at_level = bend(from, bone, next, from_level, knee); at_level >= 0) {
          // A bend never takes the limb's root further than the rest pose's length does: what
          // the bone before gained the next gives back (a knee above the rest length leaves the
          // hip where the crotch puts it), but it does not grow by what that bone lost (an elbow
          // short of the rest length leaves the shoulder at the upper arm's rest length from it:
          // grown, sydney's hanging right arm took her shoulder up onto her neck).
          shortened = std::clamp(glm::length(knee - from) - bone, 0.0, 0.5 * next);
          at[j] = knee;
          level = at_level;
        }
      }
    }
    return j;
  };
  std::vector<int> limb_roots;
  auto walk_all = [&] {
    limb_roots.clear();
    for (const int t : tips) limb_roots.push_back(walk(t));
  };
  walk_all();
  // Limbs come in mirrored pairs, and wherever a pose puts the hands or feet, the pair's roots
  // (shoulders, hips) stand about mirrored. A pair whose roots do not took the wrong extremity for
  // one of them: sydney.md2 holds her left hand up by her head, and the end of her ponytail, at
  // her back, lies nearer where the rest pose puts that hand; walked up from there, her "left
  // shoulder" is on her neck. Such a pair tries the nearest few extremities no limb took for each
  // of its two tips, and keeps the one that leaves its roots most nearly mirrored, if that
  // mirrors them and halves how far they were from it.
  double midline = mmid.x;  // the central limbs' roots (the head's), else the box's middle
  {
    double sum = 0;
    int n = 0;
    for (size_t i = 0; i < tips.size(); ++i)
      if (std::abs(rest[tips[i]].x - rmid.x) < 1e-6) sum += at[limb_roots[i]].x, ++n;
    if (n) midline = sum / n;
  }
  auto asymmetry = [&](int a, int b) {
    return glm::length(glm::dvec3(at[a].x + at[b].x - 2 * midline, at[a].y - at[b].y, at[a].z - at[b].z));
  };
  const double kAsymmetric = 0.08 * scale;
  bool changed = false;
  for (size_t i = 0; i < tips.size(); ++i)
    for (size_t k = i + 1; k < tips.size(); ++k) {
      const int a = tips[i], b = tips[k];
      if (given.count(names[a]) || given.count(names[b]) || std::abs(rest[a].x - rmid.x) < 1e-6 ||
          glm::length(glm::dvec3(rest[a].x + rest[b].x - 2 * rmid.x, rest[a].y - rest[b].y, rest[a].z - rest[b].z)) > 1e-6)
        continue;
      const double found = asymmetry(limb_roots[i], limb_roots[k]);
      if (found <= kAsymmetric) continue;
      double best = found;
      int best_tip = -1, best_vertex = -1;
      for (const auto& [t, other] : {std::pair{a, k}, std::pair{b, i}}) {
        std::vector<std::pair<double, int>> free;
        for (int c : candidates)
          if (!owner.count(c)) free.emplace_back(glm::length(s.pos[c] - placed_rest(t)), c);
        std::sort(free.begin(), free.end());
        const int was = tip_vertex[t];
        for (size_t f = 0; f < free.size() && f < 3; ++f) {
          tip_vertex[t] = free[f].second;
          const double now = asymmetry(walk(t), limb_roots[other]);
          if (now < best) best = now, best_tip = t, best_vertex = free[f].second;
        }
        tip_vertex[t] = was;
        walk(t);
      }
      // Only a clear mend is taken: a pose may hold the roots apart (a dwarf's shoulder raised by
      // the axe he holds up, a spider's legs spread unevenly), and then nothing mends it.
      if (best_tip >= 0 && best <= kAsymmetric && best <= 0.5 * found) {
        tip_vertex[best_tip] = best_vertex;
        for (auto o = owner.begin(); o != owner.end();) o = o->second == best_tip ? owner.erase(o) : std::next(o);
        claim(best_tip, best_vertex);
        changed = true;
      }
    }
  if (changed) walk_all();

  // 3. The rest: the rest pose scaled and moved per axis onto the limbs' roots.
  glm::dvec3 a(0), b(0);
  std::vector<bool> determined(3, false);
  for (int k = 0; k < 3; ++k) {
    double mr = 0, mm = 0;
    for (int j : limb_roots) mr += rest[j][k], mm += at[j][k];
    mr /= double(limb_roots.size()), mm /= double(limb_roots.size());
    double srr = 0, srm = 0;
    for (int j : limb_roots) srr += (rest[j][k] - mr) * (rest[j][k] - mr), srm += (rest[j][k] - mr) * (at[j][k] - mm);
    if (srr > 1e-6) a[k] = srm / srr, determined[k] = true;
    b[k] = mm - a[k] * mr;  // refitted below for an undetermined axis
  }
  for (int k = 0; k < 3; ++k)
    if (!determined[k]) {
      // The limbs' roots do not spread along this axis (a flat rest pose): scale it as the others.
      double sum = 0;
      int n = 0;
      for (int o = 0; o < 3; ++o)
        if (determined[o]) sum += a[o], ++n;
      a[k] = n ? sum / n : scale;
      double mr = 0, mm = 0;
      for (int j : limb_roots) mr += rest[j][k], mm += at[j][k];
      b[k] = (mm - a[k] * mr) / double(limb_roots.size());
    }
  for (size_t j = 0; j < J; ++j)
    if (!placed[j]) at[j] = a * rest[j] + b;

  std::map<std::string, glm::vec3> out;
  for (size_t j = 0; j < J; ++j) out[names[j]] = s.to_mesh(at[j]);
  return out;
}

namespace {
// How many separate pieces of the surface lie within the mesh's top (or bottom) twelfth, counting
// those at least a third the size of the biggest there (two feet, not a head's eyes and brows).
// Vertices at one place (a UV seam) are one; only the band's vertices are looked at, so that the
// check costs little beside the embedding (a whole welded surface for it took as long as making
// the embedding's own, 42 ms at 115K triangles).
int pieces_at_end(const Mesh& mesh, double lo, double hi, bool top) {
  const double edge = top ? hi - (hi - lo) / 12 : lo + (hi - lo) / 12;
  const size_t V = mesh.vertex_count();
  auto in = [&](uint32_t v) { return top ? mesh.positions[v].y >= edge : mesh.positions[v].y <= edge; };
  boost::disjoint_sets_with_storage<> sets(V);
  for (const auto& t : mesh.triangles)
    for (int k = 0; k < 3; ++k)
      if (in(t[k]) && in(t[(k + 1) % 3])) sets.union_set(t[k], t[(k + 1) % 3]);
  std::vector<uint32_t> band;
  for (uint32_t v = 0; v < V; ++v)
    if (in(v)) band.push_back(v);
  auto place = [&](uint32_t v) { return std::tuple(mesh.positions[v].x, mesh.positions[v].y, mesh.positions[v].z); };
  std::sort(band.begin(), band.end(), [&](uint32_t a, uint32_t b) { return place(a) < place(b); });
  for (size_t k = 1; k < band.size(); ++k)
    if (place(band[k]) == place(band[k - 1])) sets.union_set(band[k], band[k - 1]);
  std::map<size_t, size_t> sizes;  // piece -> its vertices
  for (uint32_t v : band) ++sizes[sets.find_set(v)];
  size_t biggest = 0;
  for (const auto& [piece, n] : sizes) biggest = std::max(biggest, n);
  return static_cast<int>(std::count_if(sizes.begin(), sizes.end(), [&](const auto& p) { return 3 * p.second >= biggest; }));
}

// The standard deviation of the surface's area along each axis (each triangle's area at its centroid).
glm::dvec3 area_spread(const Mesh& mesh) {
  auto each = [&](auto&& take) {
    for (const auto& t : mesh.triangles) {
      const glm::dvec3 a(mesh.positions[t.x]), b(mesh.positions[t.y]), c(mesh.positions[t.z]);
      take(glm::length(glm::cross(b - a, c - a)), (a + b + c) / 3.0);
    }
  };
  glm::dvec3 sum(0), squares(0);
  double total = 0;
  each([&](double area, glm::dvec3 centre) { sum += area * centre, total += area; });
  if (total <= 0) return glm::dvec3(0);
  const glm::dvec3 mean = sum / total;  // then the deviations from it, which keep their digits far from the origin
  each([&](double area, glm::dvec3 centre) { squares += area * (centre - mean) * (centre - mean); });
  return glm::sqrt(squares / total);
}

// The standard deviation of the vertices along each axis.
glm::dvec3 vertex_spread(const Mesh& mesh) {
  glm::dvec3 mean(0), squares(0);
  for (const auto& p : mesh.positions) mean += glm::dvec3(p);
  mean /= double(mesh.positions.size());
  for (const auto& p : mesh.positions) squares += (glm::dvec3(p) - mean) * (glm::dvec3(p) - mean);
  return glm::sqrt(squares / double(mesh.positions.size()));
}

// check_orientation's checks: the first that finds the mesh otherwise than the rest pose warns.
void check_axes(const Mesh& mesh, const anatomy::Anatomy& an, std::vector<std::string>& warnings) {
  if (an.rest.empty() || mesh.positions.empty()) return;
  glm::dvec3 rlo(1e300), rhi(-1e300), mlo(1e300), mhi(-1e300);
  for (const auto& [name, r] : an.rest) rlo = glm::min(rlo, glm::dvec3(r.x, r.y, r.z)), rhi = glm::max(rhi, glm::dvec3(r.x, r.y, r.z));
  for (const auto& p : mesh.positions) mlo = glm::min(mlo, glm::dvec3(p)), mhi = glm::max(mhi, glm::dvec3(p));
  const glm::dvec3 rest = rhi - rlo, box = mhi - mlo;
  if (box.x <= 0 || box.y <= 0 || box.z <= 0) return;
  auto times = [](double a, double b) {
    char buf[32];
    std::snprintf(buf, sizeof buf, "%.1f", a / b);
    return std::string(buf);
  };
  // Upright: the rest pose is clearly taller than it is broad or deep. A mesh lying down is then
  // much longer along x or z than along y (a T-pose's arm span can match its height, so the bound
  // is loose: measured on Debian's test meshes, a standing figure is at least 0.78 times as tall
  // as its longest other extent, a Z-up one read as Y-up 0.15).
  const double across = std::max(box.x, box.z);
  // A prop held up (COB/dwarf.cob's axe) can make a figure lying down as tall as it is long, so
  // the surface's spread is asked too: the standard deviation of its area along each axis. The
  // body is most of the area, and a standing figure's spreads furthest up: measured on Debian's
  // test meshes, 1.36-3.9 times as far along y as along x or z (a T-pose 1.46, a squat dwarf with
  // his axe 1.36), lying down 0.16-0.74.
  const glm::dvec3 spread = area_spread(mesh);
  const double spread_across = std::max(spread.x, spread.z);
  const bool long_box = box.y < 0.5 * across, spread_out = spread.y < spread_across;
  if (rest.y > 1.2 * std::max(rest.x, rest.z) && (long_box || spread_out)) {
    const bool along_z = long_box ? box.z >= box.x : spread.z >= spread.x;
    const std::string how = long_box ? "the mesh is " + times(across, box.y) + " times as long along " + (along_z ? "z" : "x") +
                                           " as it is tall along y"
                                     : "the mesh's surface spreads " + times(spread_across, spread.y) + " times as far along " +
                                           (along_z ? "z" : "x") + " as along y (a prop held up may make it as tall as it is long)";
    warnings.push_back(mesh.source + ": " + how + ", where anatomy '" + an.name + "' stands upright: it may be lying down. Give LoadMesh "
                       "the file's up axis (" + (along_z ? "up = \"+z\" or \"-z\"; Blender's Z-up files: up = \"+z\", forward = \"-y\""
                                                          : "up = \"+x\" or \"-x\"") + ") and check the before picture");
    return;
  }
  // Upside down: the box is the same, so count what stands at the top and at the bottom. The rest
  // pose's tips (joints no bone leaves from: a head's top, toes) within its top and bottom tenth,
  // against the separate pieces of the surface within the mesh's top and bottom twelfth (a head;
  // two feet). A humanoid read upside down shows two pieces at the top and one at the bottom; one
  // with raised arms still shows two feet at the bottom, and one in a robe one piece at each end.
  if (!an.skeleton.empty()) {
    std::set<std::string> from;
    for (const auto& b : an.skeleton) from.insert(b.from);
    int rest_top = 0, rest_bottom = 0;
    for (const auto& [name, r] : an.rest) {
      if (from.count(name)) continue;
      rest_top += r.y >= rhi.y - 0.1 * rest.y;
      rest_bottom += r.y <= rlo.y + 0.1 * rest.y;
    }
    if (rest_top != rest_bottom) {
      const int top = pieces_at_end(mesh, mlo.y, mhi.y, true), bottom = pieces_at_end(mesh, mlo.y, mhi.y, false);
      if (top == rest_bottom && bottom == rest_top) {
        warnings.push_back(mesh.source + ": the mesh shows " + std::to_string(top) + " piece" + (top == 1 ? "" : "s") + " at its top and " +
                           std::to_string(bottom) + " at its bottom, where anatomy '" + an.name + "' has " + std::to_string(rest_top) +
                           " and " + std::to_string(rest_bottom) + ": it may be upside down. Give LoadMesh the file's up axis with the other "
                           "sign (up = \"-y\" for a Y-down file) and check the before picture");
        return;
      }
    }
  }
  // Facing: the rest pose's breadth (x) against its depth (z), and the mesh's. Joints lie inside
  // the body, so a rest pose is flatter than its mesh; only opposite proportions are told.
  // A prop held forward (the dwarf's axe, read with his right axes) makes the box deep, so the
  // vertices' spread has to agree: measured on Debian's test meshes, it is on the box's side of 1
  // for every one read side-on (0.21-0.69 where the box is 0.28-0.78), and 1.03 for the dwarf
  // standing, whose box is 0.75. (The area's spread, which tells a figure lying down, says 0.96
  // for the spider read side-on: its legs are most of its vertices and little of its area.)
  const double rest_aspect = rest.z > 0 ? rest.x / rest.z : 1e9, aspect = box.x / box.z;
  const glm::dvec3 vertices = vertex_spread(mesh);
  const double spread_aspect = vertices.z > 0 ? vertices.x / vertices.z : 1e9;
  if ((rest_aspect > 1.2 && aspect < 1 / 1.1 && spread_aspect < 1) || (rest_aspect < 1 / 1.2 && aspect > 1.1 && spread_aspect > 1)) {
    const bool deeper = aspect < 1;
    warnings.push_back(mesh.source + ": the mesh is " + (deeper ? times(box.z, box.x) + " times as deep (z) as it is broad (x)"
                                                                 : times(box.x, box.z) + " times as broad (x) as it is deep (z)") +
                       ", where anatomy '" + an.name + "' is " + (deeper ? "broader than deep" : "deeper than broad") +
                       ": it may face along x in its file. Give LoadMesh forward = \"+x\" or \"-x\" (the way the character faces) and "
                       "check the before picture");
  }
}
}  // namespace

bool check_orientation(const Mesh& mesh, const anatomy::Anatomy& an, std::vector<std::string>& warnings) {
  const size_t told = warnings.size();
  check_axes(mesh, an, warnings);
  return warnings.size() > told;
}

void check_facing(const Mesh& mesh, const anatomy::Anatomy& an, std::vector<std::string>& warnings) {
  if (an.rest.empty() || mesh.positions.empty()) return;
  double rlo = 1e300, rhi = -1e300;
  for (const auto& [name, r] : an.rest) rlo = std::min(rlo, r.y), rhi = std::max(rhi, r.y);
  std::set<std::string> from;
  for (const auto& b : an.skeleton) from.insert(b.from);
  // (scaffold's own test of a mesh against its anatomy, as check_orientation's: no library knows
  // which way a creature's feet point.) The rest pose's tips near the ground whose bones point
  // mostly along z (a humanoid's toes, forward of the ankles): each side's, with the height of the
  // joint it leaves from.
  struct Tip {
    double side;     // the tip's x: which side of the mesh it stands on
    double ahead;    // +1: the tip lies forward of its joint, -1: behind it
    double joint;    // the joint's height, as a share of the rest pose's
    std::string part;
  };
  std::vector<Tip> tips;
  for (const auto& b : an.skeleton) {
    const auto at = an.rest.find(b.from), to = an.rest.find(b.to);
    if (from.count(b.to) || at == an.rest.end() || to == an.rest.end() || rhi <= rlo) continue;
    const glm::dvec3 d(to->second.x - at->second.x, to->second.y - at->second.y, to->second.z - at->second.z);
    const double joint = (at->second.y - rlo) / (rhi - rlo);
    if ((to->second.y - rlo) / (rhi - rlo) > 0.1 || std::abs(d.z) < 0.7 * glm::length(d) || to->second.x == 0 || joint <= 0) continue;
    tips.push_back({to->second.x, d.z > 0 ? 1.0 : -1.0, joint, an.parts[b.part].name});
  }
  if (tips.empty()) return;
  glm::vec3 lo(std::numeric_limits<float>::max()), hi(-std::numeric_limits<float>::max());
  for (const auto& p : mesh.positions) lo = glm::min(lo, p), hi = glm::max(hi, p);
  const double height = hi.y - lo.y, middle = 0.5 * (lo.x + hi.x);
  if (height <= 0) return;
  // On each tip's side of the mesh, how far the surface below the joint's height reaches along z
  // past the surface above it (from twice to three times that height: the limb over the joint),
  // each by its area's mean depth. A foot's sole lies ahead of the shin over it on a figure
  // facing +z (measured on Debian's test meshes: 0.011-0.064 of the height on each side, facing
  // the viewer; the same with the other sign facing away; HUMAN.blend's feet, which point down,
  // 0.006 either way).
  struct Depth {
    double below = 0, below_z = 0, above = 0, above_z = 0;  // areas, and their sums of z
  };
  std::vector<Depth> depth(tips.size());
  const double highest = 3 * std::max_element(tips.begin(), tips.end(), [](const Tip& a, const Tip& b) { return a.joint < b.joint; })->joint;
  for (const auto& t : mesh.triangles) {
    const glm::dvec3 a(mesh.positions[t.x]), b(mesh.positions[t.y]), c(mesh.positions[t.z]);
    const glm::dvec3 centre = (a + b + c) / 3.0;
    const double up = (centre.y - lo.y) / height;
    if (up >= highest) continue;
    const double area = glm::length(glm::cross(b - a, c - a));
    for (size_t k = 0; k < tips.size(); ++k) {
      if ((centre.x - middle) * tips[k].side <= 0) continue;
      if (up < tips[k].joint) depth[k].below += area, depth[k].below_z += area * centre.z;
      else if (up > 2 * tips[k].joint && up < 3 * tips[k].joint) depth[k].above += area, depth[k].above_z += area * centre.z;
    }
  }
  std::vector<double> reach;
  for (size_t k = 0; k < tips.size(); ++k) {
    const Depth& d = depth[k];
    if (d.below <= 0 || d.above <= 0) return;
    reach.push_back(tips[k].ahead * (d.below_z / d.below - d.above_z / d.above) / height);
  }
  // Every tip behind, by a fiftieth of the height on average: a pose may set one foot back
  // (sydney's right, 0.011 ahead), and feet that point down tell nothing.
  double mean = 0;
  for (double r : reach) {
    if (r >= 0) return;
    mean += r / double(reach.size());
  }
  if (mean > -0.02) return;
  std::vector<std::string> parts;
  bool forward = true;  // every tip ahead of its joint at rest, as a humanoid's toes
  for (const Tip& tip : tips) {
    if (std::find(parts.begin(), parts.end(), tip.part) == parts.end()) parts.push_back(tip.part);
    forward = forward && tip.ahead > 0;
  }
  const bool one = parts.size() == 1;
  const std::string how = forward ? std::string(one ? " reaches" : " reach") + " back (-z) from what stands over " + (one ? "it" : "them") +
                                        ", where anatomy '" + an.name + "' has " + (one ? "it" : "them") + " reach forward (+z)"
                                  : std::string(one ? " reaches" : " reach") + " the other way along z from what stands over " +
                                        (one ? "it" : "them") + " than anatomy '" + an.name + "' has " + (one ? "it" : "them") + " reach";
  warnings.push_back(mesh.source + ": the mesh's " + anatomy::listed(parts) + how +
                     ": it may face away from +z, as a character seen from behind, and a sketch (a front view) would then reshape its "
                     "back. Give LoadMesh the axis it faces (forward with the other sign: \"-z\" for a file whose character faces -z) "
                     "and check the before picture");
}

}  // namespace scaffold
