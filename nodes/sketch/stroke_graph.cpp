// scaffold — sketch library. SPDX-License-Identifier: MIT
#include "nodes/sketch/stroke_graph.h"

#include <algorithm>
#include <cmath>
#include <functional>
#include <map>
#include <numeric>
#include <tuple>

namespace scaffold::sketch {
namespace {
using shape::Vec2;

// Neighbours in the order P2..P9 of Zhang-Suen: N, NE, E, SE, S, SW, W, NW.
constexpr int kDx[8] = {0, 1, 1, 1, 0, -1, -1, -1};
constexpr int kDy[8] = {-1, -1, 0, 1, 1, 1, 0, -1};

struct Edge {
  std::vector<int> px;  // pixel indices, from end 0 to end 1
  int node[2] = {-1, -1};  // junction cluster at each end, -1 for a free end
  bool alive = true;
};

double cross2(Vec2 a, Vec2 b) { return a.x * b.y - a.y * b.x; }

}  // namespace

std::vector<uint8_t> thin(std::vector<uint8_t> img, int w, int h) {
  auto at = [&](int x, int y) -> int { return x < 0 || y < 0 || x >= w || y >= h ? 0 : img[static_cast<size_t>(y) * w + x]; };
  std::vector<size_t> del;
  for (bool changed = true; changed;) {
    changed = false;
    for (int pass = 0; pass < 2; ++pass) {
      del.clear();
      for (int y = 0; y < h; ++y)
        for (int x = 0; x < w; ++x) {
          if (!img[static_cast<size_t>(y) * w + x]) continue;
          int p[8], n = 0, t = 0;
          for (int k = 0; k < 8; ++k) n += p[k] = at(x + kDx[k], y + kDy[k]);
          for (int k = 0; k < 8; ++k) t += !p[k] && p[(k + 1) % 8];
          if (n < 2 || n > 6 || t != 1) continue;
          if (pass == 0 && ((p[0] && p[2] && p[4]) || (p[2] && p[4] && p[6]))) continue;
          if (pass == 1 && ((p[0] && p[2] && p[6]) || (p[0] && p[4] && p[6]))) continue;
          del.push_back(static_cast<size_t>(y) * w + x);
        }
      for (size_t i : del) img[i] = 0;
      changed |= !del.empty();
    }
  }
  return img;
}

StrokeGraph::StrokeGraph(const std::vector<uint8_t>& sk, int w, int h, double stroke) {
  const size_t N = sk.size();
  auto on = [&](int x, int y) { return x >= 0 && y >= 0 && x < w && y < h && sk[static_cast<size_t>(y) * w + x]; };
  auto xy = [&](int i) { return Vec2{i % w + 0.5, i / w + 0.5}; };
  // A junction pixel has three or more branches around it (counting runs of neighbours, so that
  // the corner of a staircase is not one).
  std::vector<int> cluster(N, -1);
  std::vector<uint8_t> junction(N, 0);
  for (int y = 0; y < h; ++y)
    for (int x = 0; x < w; ++x) {
      if (!on(x, y)) continue;
      int p[8], n = 0, runs = 0;
      for (int k = 0; k < 8; ++k) n += p[k] = on(x + kDx[k], y + kDy[k]);
      for (int k = 0; k < 8; ++k) runs += p[k] && !p[(k + 7) % 8];
      if (n >= 3 && runs >= 3) junction[static_cast<size_t>(y) * w + x] = 1;
    }
  // Clusters: touching junction pixels are one junction.
  int clusters = 0;
  for (size_t i = 0; i < N; ++i) {
    if (!junction[i] || cluster[i] >= 0) continue;
    std::vector<int> st{static_cast<int>(i)};
    cluster[i] = clusters;
    while (!st.empty()) {
      const int c = st.back();
      st.pop_back();
      for (int k = 0; k < 8; ++k) {
        const int nx = c % w + kDx[k], ny = c / w + kDy[k];
        if (!on(nx, ny)) continue;
        const int j = ny * w + nx;
        if (junction[j] && cluster[j] < 0) cluster[j] = clusters, st.push_back(j);
      }
    }
    ++clusters;
  }

  // Pieces between junctions (or free ends), each pixel in exactly one piece.
  std::vector<uint8_t> used(N, 0);
  std::vector<Edge> edges;
  auto trace = [&](int first, int from_cluster) {
    Edge e;
    e.node[0] = from_cluster;
    int cur = first, prev = -1;
    while (true) {
      e.px.push_back(cur);
      used[cur] = 1;
      int next = -1;
      // Straight (4-connected) neighbours first, so that a staircase is walked, not cut.
      for (int pass = 0; pass < 2 && next < 0; ++pass)
        for (int k = pass; k < 8; k += 2) {
          const int nx = cur % w + kDx[k], ny = cur / w + kDy[k];
          if (!on(nx, ny)) continue;
          const int j = ny * w + nx;
          if (j == prev) continue;
          if (junction[j]) {
            if (cluster[j] == from_cluster && e.px.size() < 3) continue;  // not straight back
            e.node[1] = cluster[j];
            return e;
          }
          if (!used[j]) {
            next = j;
            break;
          }
        }
      if (next < 0) return e;  // a free end
      prev = cur;
      cur = next;
    }
  };
  for (size_t i = 0; i < N; ++i) {
    if (!junction[i]) continue;
    for (int k = 0; k < 8; ++k) {
      const int nx = static_cast<int>(i % w) + kDx[k], ny = static_cast<int>(i / w) + kDy[k];
      if (!on(nx, ny)) continue;
      const int j = ny * w + nx;
      if (!junction[j] && !used[j]) edges.push_back(trace(j, cluster[i]));
    }
  }
  // What is left: strokes with no junction at all. Lines are traced from a free end (a pixel
  // with one neighbour), so they come out whole; then loops, from anywhere.
  auto neighbours = [&](int i) {
    int n = 0;
    for (int k = 0; k < 8; ++k) n += on(i % w + kDx[k], i / w + kDy[k]);
    return n;
  };
  for (size_t i = 0; i < N; ++i)
    if (sk[i] && !used[i] && !junction[i] && neighbours(static_cast<int>(i)) == 1) edges.push_back(trace(static_cast<int>(i), -1));
  for (size_t i = 0; i < N; ++i) {
    if (!sk[i] || used[i] || junction[i]) continue;
    Edge e = trace(static_cast<int>(i), -1);
    if (e.px.size() > 8 && glm::length(xy(e.px.front()) - xy(e.px.back())) < 1.5) {
      std::vector<Vec2> loop;
      for (int p : e.px) loop.push_back(xy(p));
      closed_.push_back(std::move(loop));
    } else {
      edges.push_back(std::move(e));
    }
  }

  // Spurs (short pieces from a junction to nowhere, left by thinning a thick line's corner) go,
  // and so do very short pieces between two junctions, which join the two into one (thinning
  // an X crossing of thick lines gives two nearby junctions).
  // An X crossing of lines w wide at angle a thins into two junctions about w / sin(a) apart.
  const double spur = 2.5 * stroke + 2, bridge = 4 * stroke + 3;
  std::vector<int> parent(clusters);
  std::iota(parent.begin(), parent.end(), 0);
  std::function<int(int)> root = [&](int c) { return parent[c] == c ? c : parent[c] = root(parent[c]); };
  for (auto& e : edges) {
    const double len = static_cast<double>(e.px.size());
    if ((e.node[0] < 0) != (e.node[1] < 0) && len < spur) e.alive = false;
    if (e.node[0] >= 0 && e.node[1] >= 0 && len < bridge) {
      e.alive = false;
      parent[root(e.node[0])] = root(e.node[1]);
    }
  }
  for (auto& e : edges)
    for (int& n : e.node)
      if (n >= 0) n = root(n);

  // Pair the piece ends at each junction by good continuation: every pairing tried up to this
  // many ends (10,395 pairings at 12; a crossing of two strokes has 4, of three 6).
  constexpr size_t kMostEndsPairedExactly = 12;
  struct End {
    int edge, side;  // side 0: the piece's first pixel; 1: its last
    Vec2 dir;        // leaving the junction
    Vec2 far;        // a point further along, for telling sides apart at a tangency
  };
  std::map<int, std::vector<End>> ends;
  std::map<int, Vec2> centre;
  std::map<int, int> centre_n;
  for (size_t i = 0; i < N; ++i)
    if (junction[i]) centre[root(cluster[i])] += xy(static_cast<int>(i)), ++centre_n[root(cluster[i])];
  for (auto& [c, v] : centre) v /= double(centre_n[c]);
  const int reach = std::max(3, static_cast<int>(std::lround(4 * stroke)));
  for (size_t ei = 0; ei < edges.size(); ++ei) {
    const Edge& e = edges[ei];
    if (!e.alive) continue;
    for (int side = 0; side < 2; ++side) {
      if (e.node[side] < 0) continue;
      const int n = static_cast<int>(e.px.size());
      const int k = std::min(reach, n - 1), k2 = std::min(3 * reach, n - 1);
      const Vec2 o = centre[e.node[side]];
      const Vec2 p = xy(side == 0 ? e.px[k] : e.px[n - 1 - k]);
      const Vec2 q = xy(side == 0 ? e.px[k2] : e.px[n - 1 - k2]);
      Vec2 d = p - o;
      if (glm::length(d) < 1e-9) d = xy(side == 0 ? e.px.back() : e.px.front()) - o;
      ends[e.node[side]].push_back({static_cast<int>(ei), side, glm::length(d) > 0 ? glm::normalize(d) : Vec2{1, 0}, q});
    }
  }
  // partner[(edge, side)] = (edge, side) it continues into.
  std::map<std::pair<int, int>, std::pair<int, int>> partner;
  for (auto& [c, list] : ends) {
    const size_t k = list.size();
    if (k < 2) continue;
    // Where two strokes only touch, all their ends run along one line; a crossing has two lines.
    Vec2 axis{0, 0};
    {
      double sxx = 0, sxy = 0, syy = 0;
      for (const auto& e : list) sxx += e.dir.x * e.dir.x, sxy += e.dir.x * e.dir.y, syy += e.dir.y * e.dir.y;
      const double phi = 0.5 * std::atan2(2 * sxy, sxx - syy);
      axis = {std::cos(phi), std::sin(phi)};
    }
    bool tangent = k >= 4;
    for (const auto& e : list) tangent &= std::abs(cross2(axis, e.dir)) < 0.26;  // within 15 degrees of one line
    // The best pairing by brute force (k is small): straight on through crossings; at a tangency,
    // opposite directions on the same side of the common line.
    auto score = [&](const End& a, const End& b) {
      double s = -glm::dot(a.dir, b.dir);
      if (tangent) {
        // Which side of the common line each end bends to: above, below, or along it (a
        // straight edge lying on the line). Ends on the same side belong to one stroke.
        auto side = [&](const End& e) {
          const Vec2 d = e.far - centre[c];
          const double k = cross2(axis, d), len = glm::length(d);
          return std::abs(k) < 0.15 * len ? 0 : (k > 0 ? 1 : -1);
        };
        s += side(a) == side(b) ? 1.0 : -1.0;
      }
      return s;
    };
    std::vector<int> best_pair(k, -1);
    if (k > kMostEndsPairedExactly) {
      // A tangle of many strokes thinned into one junction (a scribbled-over scan): the pairings
      // are too many to try ((k - 1)!! of them: 2 million at 16 ends; 654 million at 20 took 19 s,
      // and a scribble of 24 ran past five minutes). Best pairs first instead.
      std::vector<std::tuple<double, int, int>> pairs;
      for (size_t i = 0; i < k; ++i)
        for (size_t j = i + 1; j < k; ++j) pairs.emplace_back(score(list[i], list[j]), static_cast<int>(i), static_cast<int>(j));
      std::stable_sort(pairs.begin(), pairs.end(), [](const auto& a, const auto& b) { return std::get<0>(a) > std::get<0>(b); });
      for (const auto& [_, i, j] : pairs)
        if (best_pair[i] < 0 && best_pair[j] < 0) best_pair[i] = j, best_pair[j] = i;
    } else {
      std::vector<int> cur(k, -1);
      double best = -1e300;
      std::function<void(double)> search = [&](double acc) {
        int i = 0;
        while (i < static_cast<int>(k) && cur[i] != -1) ++i;
        if (i == static_cast<int>(k)) {
          if (acc > best) best = acc, best_pair = cur;
          return;
        }
        // Leave i unpaired only when the count is odd.
        if (k % 2 == 1) {
          cur[i] = -2;
          search(acc - 0.5);
          cur[i] = -1;
        }
        for (int j = i + 1; j < static_cast<int>(k); ++j) {
          if (cur[j] != -1) continue;
          cur[i] = j, cur[j] = i;
          search(acc + score(list[i], list[j]));
          cur[i] = cur[j] = -1;
        }
      };
      search(0);
    }
    for (size_t i = 0; i < k; ++i)
      if (best_pair[i] >= 0) partner[{list[i].edge, list[i].side}] = {list[best_pair[i]].edge, list[best_pair[i]].side};
  }

  // Where one shape's corner lies on another's line, the two share a stretch of it: the shape
  // ends at a T-junction, runs along the other's line, and leaves at a second T. An end left
  // unpaired at a junction therefore continues along the shortest piece there that leads to
  // another junction with an unpaired end; that piece is walked by both strokes.
  std::map<std::pair<int, int>, bool> paired_end;
  for (const auto& [a, b] : partner) paired_end[a] = true;
  struct Shared {
    int piece;
    bool reverse;                // walk the piece from its last pixel to its first
    std::pair<int, int> into;    // the unpaired end the stroke continues into
  };
  std::map<std::pair<int, int>, Shared> shared;
  const double max_shared = 25 * stroke + 10;
  for (auto& [c, list] : ends)
    for (const auto& u : list) {
      if (paired_end.count({u.edge, u.side})) continue;
      double best = 1e300;
      for (const auto& v : list) {
        if (v.edge == u.edge) continue;
        const Edge& pe = edges[v.edge];
        const int other = pe.node[1 - v.side];
        if (other < 0 || other == c || static_cast<double>(pe.px.size()) > max_shared) continue;
        for (const auto& u2 : ends[other]) {
          if (paired_end.count({u2.edge, u2.side}) || u2.edge == v.edge) continue;
          if (static_cast<double>(pe.px.size()) < best) {
            best = static_cast<double>(pe.px.size());
            shared[{u.edge, u.side}] = {v.edge, v.side == 1, {u2.edge, u2.side}};
          }
        }
      }
    }

  // Walk the pairs into whole strokes; every piece belongs to one stroke, or two where shared.
  std::vector<uint8_t> walked(edges.size(), 0);
  for (size_t s = 0; s < edges.size(); ++s) {
    if (!edges[s].alive || walked[s]) continue;
    // Forward from (s, side 1), then backward from (s, side 0) if the stroke is open.
    std::vector<Vec2> path;
    auto append = [&](int ei, bool reverse) {
      const auto& px = edges[ei].px;
      if (reverse)
        for (auto it = px.rbegin(); it != px.rend(); ++it) path.push_back(xy(*it));
      else
        for (int p : px) path.push_back(xy(p));
    };
    walked[s] = 1;
    append(static_cast<int>(s), false);
    bool closed = false;
    std::pair<int, int> at{static_cast<int>(s), 1};
    while (true) {
      std::pair<int, int> next;
      if (auto it = partner.find(at); it != partner.end()) {
        next = it->second;
      } else if (auto sh = shared.find(at); sh != shared.end()) {
        append(sh->second.piece, sh->second.reverse);  // the stretch both strokes share
        next = sh->second.into;
      } else {
        break;
      }
      const auto [ne, nside] = next;
      if (ne == static_cast<int>(s) && nside == 0) {
        closed = true;
        break;
      }
      if (walked[ne]) break;
      walked[ne] = 1;
      append(ne, nside == 1);
      at = {ne, 1 - nside};
    }
    if (!closed) {
      std::vector<Vec2> front;
      std::pair<int, int> back{static_cast<int>(s), 0};
      while (true) {
        auto it = partner.find(back);
        if (it == partner.end()) break;
        const auto [ne, nside] = it->second;
        if (walked[ne]) break;
        walked[ne] = 1;
        const auto& px = edges[ne].px;
        std::vector<Vec2> seg;
        if (nside == 0)
          for (auto r = px.rbegin(); r != px.rend(); ++r) seg.push_back(xy(*r));
        else
          for (int p : px) seg.push_back(xy(p));
        // seg runs toward the junction; put it in front.
        front.insert(front.begin(), seg.begin(), seg.end());
        back = {ne, 1 - nside};
      }
      path.insert(path.begin(), front.begin(), front.end());
    }
    if (path.size() < 3) continue;
    if (closed) closed_.push_back(std::move(path));
    else open_.push_back(std::move(path));
  }
}

}  // namespace scaffold::sketch
