// scaffold — mesh library. SPDX-License-Identifier: MIT
#include "nodes/mesh/surface.h"

#include <algorithm>
#include <cmath>
#include <numeric>
#include <queue>
#include <unordered_map>

namespace scaffold {

namespace {
void build_edges(Surface& s, std::vector<std::pair<int, int>> edges) {
  for (auto& e : edges)
    if (e.first > e.second) std::swap(e.first, e.second);
  std::sort(edges.begin(), edges.end());
  edges.erase(std::unique(edges.begin(), edges.end()), edges.end());
  const size_t N = s.pos.size();
  s.first.assign(N + 1, 0);
  for (const auto& [a, b] : edges) ++s.first[a + 1], ++s.first[b + 1];
  std::partial_sum(s.first.begin(), s.first.end(), s.first.begin());
  s.adj.assign(s.first[N], 0);
  s.length.assign(s.first[N], 0);
  std::vector<int> fill(s.first.begin(), s.first.end() - 1);
  for (const auto& [a, b] : edges) {
    const double l = glm::length(s.pos[a] - s.pos[b]);
    s.adj[fill[a]] = b, s.length[fill[a]++] = l;
    s.adj[fill[b]] = a, s.length[fill[b]++] = l;
  }
}

std::vector<std::pair<int, int>> edge_list(const Surface& s) {
  std::vector<std::pair<int, int>> edges;
  for (size_t v = 0; v + 1 < s.first.size(); ++v)
    for (int k = s.first[v]; k < s.first[v + 1]; ++k)
      if (static_cast<int>(v) < s.adj[k]) edges.emplace_back(static_cast<int>(v), s.adj[k]);
  return edges;
}
}  // namespace

Surface make_surface(const Mesh& mesh) {
  Surface s;
  glm::dvec3 lo(1e300), hi(-1e300);
  for (const auto& p : mesh.positions) lo = glm::min(lo, glm::dvec3(p)), hi = glm::max(hi, glm::dvec3(p));
  if (mesh.positions.empty()) lo = hi = glm::dvec3(0);
  s.height = std::max(hi.y - lo.y, 1e-30);
  s.mid = (lo + hi) / 2.0;
  struct Key {
    int64_t x, y, z;
    bool operator==(const Key& o) const { return x == o.x && y == o.y && z == o.z; }
  };
  struct KeyHash {
    size_t operator()(const Key& k) const { return std::hash<int64_t>()(k.x * 73856093 ^ k.y * 19349663 ^ k.z * 83492791); }
  };
  std::unordered_map<Key, int, KeyHash> at;
  const double q = 1e-7;  // of the height
  s.weld.resize(mesh.vertex_count());
  for (size_t v = 0; v < mesh.vertex_count(); ++v) {
    const glm::dvec3 p = s.to_unit(mesh.positions[v]);
    const Key k{std::llround(p.x / q), std::llround(p.y / q), std::llround(p.z / q)};
    auto [it, fresh] = at.emplace(k, static_cast<int>(s.pos.size()));
    if (fresh) s.pos.push_back(p);
    s.weld[v] = it->second;
  }
  std::vector<std::pair<int, int>> edges;
  for (const auto& t : mesh.triangles) {
    const glm::uvec3 w(s.weld[t.x], s.weld[t.y], s.weld[t.z]);
    const double dbl = glm::length(glm::cross(s.pos[w.y] - s.pos[w.x], s.pos[w.z] - s.pos[w.x]));
    if (!(dbl > 1e-14) || w.x == w.y || w.y == w.z || w.x == w.z) {
      ++s.degenerate;
      continue;
    }
    s.triangles.push_back(w);
    edges.emplace_back(w.x, w.y), edges.emplace_back(w.y, w.z), edges.emplace_back(w.z, w.x);
  }
  build_edges(s, std::move(edges));
  return s;
}

Pieces find_pieces(const Surface& s) {
  Pieces p;
  const size_t N = s.pos.size();
  p.of.assign(N, -1);
  for (size_t v = 0; v < N; ++v) {
    if (p.of[v] >= 0 || s.first[v + 1] == s.first[v]) continue;
    const int c = static_cast<int>(p.members.size());
    p.members.emplace_back();
    std::vector<int> stack{static_cast<int>(v)};
    p.of[v] = c;
    while (!stack.empty()) {
      const int u = stack.back();
      stack.pop_back();
      p.members[c].push_back(u);
      for (int k = s.first[u]; k < s.first[u + 1]; ++k)
        if (p.of[s.adj[k]] < 0) p.of[s.adj[k]] = c, stack.push_back(s.adj[k]);
    }
  }
  p.area.assign(p.members.size(), 0);
  for (const auto& t : s.triangles) p.area[p.of[t.x]] += glm::length(glm::cross(s.pos[t.y] - s.pos[t.x], s.pos[t.z] - s.pos[t.x]));
  return p;
}

size_t Pieces::largest() const { return area.empty() ? 0 : std::max_element(area.begin(), area.end()) - area.begin(); }

size_t bridge_components(Surface& s) {
  const Pieces pieces = find_pieces(s);
  const std::vector<std::vector<int>>& members = pieces.members;
  if (members.size() < 2) return 0;
  // Pieces join like a spanning tree grown from the one with the most surface (the body, not the
  // piece with the most vertices: a spider's eight legs, or a densely modelled hand): each step
  // joins the piece nearest to those already joined, at their closest vertices. Distances between
  // pieces are taken over up to 64 vertices of each (spread through it), and the chosen bridge
  // is then refined against every vertex of the piece it joins. With more than a thousand pieces
  // (hair cards) each joins the largest directly, which keeps the cost linear.
  const size_t P = members.size();
  std::vector<std::vector<int>> sample(P);
  const size_t samples = P > 1000 ? 1 : std::clamp<size_t>(4096 / P, 4, 64);
  for (size_t c = 0; c < P; ++c) {
    const size_t step = std::max<size_t>(1, members[c].size() / samples);
    for (size_t i = 0; i < members[c].size(); i += step) sample[c].push_back(members[c][i]);
  }
  auto closest = [&](const std::vector<int>& a, const std::vector<int>& b) {
    std::pair<double, std::pair<int, int>> best{1e300, {a[0], b[0]}};
    for (int u : a)
      for (int v : b) {
        const glm::dvec3 d = s.pos[u] - s.pos[v];
        best = std::min(best, {glm::dot(d, d), {u, v}});
      }
    return best;
  };
  std::vector<std::pair<int, int>> edges = edge_list(s);
  const size_t seed = pieces.largest();
  if (P > 1000) {
    for (size_t c = 0; c < P; ++c)
      if (c != seed) edges.push_back(closest(sample[c], members[seed]).second);
    build_edges(s, std::move(edges));
    return P - 1;
  }
  std::vector<std::vector<double>> gap(P, std::vector<double>(P, 0));
  for (size_t a = 0; a < P; ++a)
    for (size_t b = a + 1; b < P; ++b) gap[a][b] = gap[b][a] = closest(sample[a], sample[b]).first;
  std::vector<bool> joined(P, false);
  std::vector<double> reach(P, 1e300);
  std::vector<int> via(P, -1);
  joined[seed] = true;
  for (size_t c = 0; c < P; ++c) reach[c] = gap[seed][c], via[c] = static_cast<int>(seed);
  for (size_t step = 1; step < P; ++step) {
    size_t next = P;
    for (size_t c = 0; c < P; ++c)
      if (!joined[c] && (next == P || reach[c] < reach[next])) next = c;
    joined[next] = true;
    edges.push_back(closest(sample[next], members[via[next]]).second);
    for (size_t c = 0; c < P; ++c)
      if (!joined[c] && gap[next][c] < reach[c]) reach[c] = gap[next][c], via[c] = static_cast<int>(next);
  }
  build_edges(s, std::move(edges));
  return P - 1;
}

std::vector<double> geodesic(const Surface& s, const std::vector<int>& sources, std::vector<int>* previous, double limit) {
  std::vector<double> d(s.pos.size(), std::numeric_limits<double>::infinity());
  if (previous) previous->assign(s.pos.size(), -1);
  using Item = std::pair<double, int>;
  std::priority_queue<Item, std::vector<Item>, std::greater<>> queue;
  for (int v : sources) d[v] = 0, queue.emplace(0.0, v);
  while (!queue.empty()) {
    const auto [dv, v] = queue.top();
    queue.pop();
    if (dv > d[v]) continue;
    for (int k = s.first[v]; k < s.first[v + 1]; ++k) {
      const double nd = dv + s.length[k];
      if (nd < d[s.adj[k]] && nd <= limit) {
        d[s.adj[k]] = nd, queue.emplace(nd, s.adj[k]);
        if (previous) (*previous)[s.adj[k]] = v;
      }
    }
  }
  return d;
}

}  // namespace scaffold
