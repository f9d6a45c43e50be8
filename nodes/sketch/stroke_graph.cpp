// scaffold — sketch library. SPDX-License-Identifier: MIT
#include "nodes/sketch/stroke_graph.h"

#include "nodes/geometry/hull.h"

#include <algorithm>
#include <cmath>
#include <functional>
#include <limits>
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
  // Zhang-Suen leaves the centreline two pixels thick in places: on a staircase, and where two
  // strokes cross at a shallow angle, as a blob in which no pixel has three branches around it,
  // so the crossing was no junction (a hand's outline across a forearm's side). So every simple
  // pixel that is not a line's end goes too, in order (removing a simple pixel keeps the ink
  // around it connected and the paper around it one piece): the centreline is then one pixel
  // wide, and a crossing is a pixel with three or four branches.
  for (bool changed = true; changed;) {
    changed = false;
    for (int y = 0; y < h; ++y)
      for (int x = 0; x < w; ++x) {
        if (!img[static_cast<size_t>(y) * w + x]) continue;
        int p[8], n = 0;
        for (int k = 0; k < 8; ++k) n += p[k] = at(x + kDx[k], y + kDy[k]);
        if (n < 2) continue;
        // Ink around it: runs of the ring, where two edge neighbours (N, E, S, W: even k) with
        // a corner between them also touch; paper around it: runs of the ring that hold an
        // edge neighbour.
        int ink = 0, paper = 0;
        for (int k = 0; k < 8; ++k) {
          const int before = (k + 7) % 8;
          if (p[k] && !p[before] && !(k % 2 == 0 && p[(k + 6) % 8])) ++ink;
          if (!p[k] && p[before]) {
            bool edge = false;
            for (int j = k; !p[j]; j = (j + 1) % 8) {
              edge |= j % 2 == 0;
              if ((j + 1) % 8 == k) break;
            }
            paper += edge;
          }
        }
        if (ink == 0) ink = 1;  // all eight: one piece
        if (ink == 1 && paper == 1) img[static_cast<size_t>(y) * w + x] = 0, changed = true;
      }
  }
  return img;
}

StrokeGraph::StrokeGraph(const std::vector<uint8_t>& sk, int w, int h, double stroke, size_t shapes) {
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
      // Or it lies in a square of four: where two strokes cross, thinning can leave their
      // crossing as such a square, in which no pixel has three branches.
      const bool square = (p[0] && p[1] && p[2]) || (p[2] && p[3] && p[4]) || (p[4] && p[5] && p[6]) || (p[6] && p[7] && p[0]);
      if (n >= 3 && (runs >= 3 || square)) junction[static_cast<size_t>(y) * w + x] = 1;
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
  auto touches = [&](int j, int c) {
    for (int k = 0; k < 8; ++k) {
      const int nx = j % w + kDx[k], ny = j / w + kDy[k];
      if (on(nx, ny) && junction[static_cast<size_t>(ny) * w + nx] && cluster[static_cast<size_t>(ny) * w + nx] == c) return true;
    }
    return false;
  };
  auto trace = [&](int first, int from_cluster) {
    Edge e;
    e.node[0] = from_cluster;
    int cur = first, prev = -1;
    while (true) {
      e.px.push_back(cur);
      used[cur] = 1;
      int next = -1, beside = -1;
      // Straight (4-connected) neighbours first, so that a staircase is walked, not cut. Leaving
      // a junction, a pixel that still touches it comes last: where the skeleton is two pixels
      // thick beside a junction, stepping along it first ended the piece at once, cut off from
      // the rest of its line (an arm's side going on below a forearm's corner on it).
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
          if (used[j]) continue;
          if (from_cluster >= 0 && e.px.size() < 3 && touches(j, from_cluster)) {
            if (beside < 0) beside = j;
            continue;
          }
          next = j;
          break;
        }
      if (next < 0) next = beside;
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
  // A loop that meets nothing is a shape already; it is kept apart (`loops`) unless a free end is
  // carried onto it (below).
  std::vector<std::vector<int>> loops;
  for (size_t i = 0; i < N; ++i) {
    if (!sk[i] || used[i] || junction[i]) continue;
    Edge e = trace(static_cast<int>(i), -1);
    if (e.px.size() > 8 && glm::length(xy(e.px.front()) - xy(e.px.back())) < 1.5) loops.push_back(std::move(e.px));
    else edges.push_back(std::move(e));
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

  // Gaps a hand left: two pieces' free ends near each other (ten strokes' widths at most), each
  // pointing toward the other within some 70 degrees (at a corner left open, their lines meet just
  // beyond both), are one line, bridged straight across. Closest and straightest pairs first, each
  // piece bridged once a pass, passes while one bridges. A piece's own two ends are not:
  // close_stroke closes that gap, on the walked stroke. (Left apart, a shape broken in two places
  // was walked as two open strokes, each closed by close_stroke across a piece of its neighbour.)
  struct Free {
    int edge, side;
    Vec2 at, dir;  // the end pixel, and the direction the piece leaves it in (outward)
  };
  // A piece's end with no junction, as the bridges and the carrying on below see it: none for a
  // spur, a piece at a junction there, or one too short to point anywhere.
  const int lever = std::max(3, static_cast<int>(std::lround(4 * stroke)));
  auto free_end = [&](size_t ei, int side, Free& f) {
    const Edge& e = edges[ei];
    if (!e.alive || e.node[side] >= 0 || static_cast<double>(e.px.size()) < spur) return false;
    const int n = static_cast<int>(e.px.size());
    const Vec2 at = xy(side == 0 ? e.px.front() : e.px.back());
    const Vec2 back = xy(side == 0 ? e.px[std::min(lever, n - 1)] : e.px[n - 1 - std::min(lever, n - 1)]);
    if (glm::length(at - back) < 1e-9) return false;
    f = {static_cast<int>(ei), side, at, glm::normalize(at - back)};
    return true;
  };
  for (bool bridging = true; bridging;) {
    bridging = false;
    std::vector<Free> free_ends;
    for (size_t ei = 0; ei < edges.size(); ++ei)
      for (int side = 0; side < 2; ++side)
        if (Free f; free_end(ei, side, f)) free_ends.push_back(f);
    const double reach_across = 10 * stroke + 4;
    std::vector<std::tuple<double, size_t, size_t>> bridges;
    for (size_t a = 0; a < free_ends.size(); ++a)
      for (size_t b = a + 1; b < free_ends.size(); ++b) {
        const Free &fa = free_ends[a], &fb = free_ends[b];
        if (fa.edge == fb.edge) continue;
        const Vec2 g = fb.at - fa.at;
        const double d = glm::length(g);
        if (d > reach_across || d < 1e-9) continue;
        const double ca = glm::dot(fa.dir, g) / d, cb = -glm::dot(fb.dir, g) / d;
        if (ca < 0.3 || cb < 0.3) continue;
        bridges.emplace_back(d * (3 - ca - cb), a, b);
      }
    std::sort(bridges.begin(), bridges.end());
    std::vector<uint8_t> bridged(free_ends.size(), 0), changed(edges.size(), 0);
    for (const auto& [score, a, b] : bridges) {
      const Free &fa = free_ends[a], &fb = free_ends[b];
      if (bridged[a] || bridged[b] || changed[fa.edge] || changed[fb.edge]) continue;
      bridged[a] = bridged[b] = 1, changed[fa.edge] = changed[fb.edge] = 1;
      // a's pixels toward its free end, the line across, b's from its free end on.
      Edge joined;
      std::vector<int> pa = edges[fa.edge].px, pb = edges[fb.edge].px;
      if (fa.side == 0) std::reverse(pa.begin(), pa.end());
      if (fb.side == 1) std::reverse(pb.begin(), pb.end());
      joined.node[0] = edges[fa.edge].node[1 - fa.side];
      joined.node[1] = edges[fb.edge].node[1 - fb.side];
      joined.px = pa;
      const int steps = static_cast<int>(std::ceil(glm::length(fb.at - fa.at)));
      for (int k = 1; k < steps; ++k) {
        const Vec2 q = fa.at + (fb.at - fa.at) * (double(k) / steps);
        const int x = std::clamp(static_cast<int>(q.x), 0, w - 1), y = std::clamp(static_cast<int>(q.y), 0, h - 1);
        if (y * w + x != joined.px.back()) joined.px.push_back(y * w + x);
      }
      joined.px.insert(joined.px.end(), pb.begin(), pb.end());
      edges[fa.edge].alive = edges[fb.edge].alive = false;
      edges.push_back(std::move(joined));
      bridging = true;
    }
  }

  // A free end left stopping just short of another line (a shape's corner left open beside its
  // neighbour's side, a neck's sides stopping short of the chest's top) is carried on to it: along
  // its direction, up to six strokes' widths, to the first pixel of another piece, which is split
  // there at a new junction; the shapes then share that line as where a corner lies on it.
  // Measured on the three sketches drawn with every outline left open by 2% of its length: 14 of
  // 18 drawings read, against 9 with the bridges alone.
  std::vector<uint8_t> loop_taken(loops.size(), 0);
  {
    // Per skeleton pixel, the piece it is on, or -2 - i for loop i.
    std::vector<int> owner(N, -1);
    for (size_t ei = 0; ei < edges.size(); ++ei)
      if (edges[ei].alive)
        for (int p : edges[ei].px) owner[p] = static_cast<int>(ei);
    for (size_t li = 0; li < loops.size(); ++li)
      for (int p : loops[li]) owner[p] = -2 - static_cast<int>(li);
    const double reach_on = 6 * stroke + 4;
    const size_t before = edges.size();
    for (size_t ei = 0; ei < before; ++ei) {
      for (int side = 0; side < 2; ++side) {
        Free f;
        if (!free_end(ei, side, f)) continue;
        const Vec2 at = f.at, dir = f.dir;
        int hit = -1;
        std::vector<int> ray;
        for (double t = 1; t <= reach_on && hit < 0; t += 0.5) {
          const Vec2 q = at + t * dir;
          const int x = static_cast<int>(q.x), y = static_cast<int>(q.y);
          if (x < 0 || y < 0 || x >= w || y >= h) break;
          const int i = y * w + x;
          if (ray.empty() || ray.back() != i) ray.push_back(i);
          for (int k = -1; k < 8 && hit < 0; ++k) {
            const int nx = x + (k < 0 ? 0 : kDx[k]), ny = y + (k < 0 ? 0 : kDy[k]);
            if (nx < 0 || ny < 0 || nx >= w || ny >= h) continue;
            const int j = ny * w + nx;
            if ((owner[j] >= 0 && owner[j] != static_cast<int>(ei) && edges[owner[j]].alive) || (owner[j] <= -2 && !loop_taken[-2 - owner[j]]))
              hit = j;
          }
        }
        if (hit < 0) continue;
        // Split the piece hit at its pixel, at a new junction there (a loop becomes one piece
        // from the junction round to it).
        const int pe = owner[hit];
        const std::vector<int> px = pe >= 0 ? edges[pe].px : loops[-2 - pe];
        const size_t k = static_cast<size_t>(std::find(px.begin(), px.end(), hit) - px.begin());
        if (pe >= 0 && (k == 0 || k + 1 >= px.size())) continue;  // at a piece's end: leave it
        const int c = clusters++;
        parent.push_back(c);
        junction[hit] = 1, cluster[hit] = c;
        Edge first, second;
        if (pe >= 0) {
          first.px.assign(px.begin(), px.begin() + static_cast<long>(k));
          second.px.assign(px.begin() + static_cast<long>(k) + 1, px.end());
          first.node[0] = edges[pe].node[0], first.node[1] = c;
          second.node[0] = c, second.node[1] = edges[pe].node[1];
          edges[pe].alive = false;
        } else {
          first.px.assign(px.begin() + static_cast<long>(k) + 1, px.end());
          first.px.insert(first.px.end(), px.begin(), px.begin() + static_cast<long>(k));
          first.node[0] = first.node[1] = c;
          second.alive = false;
          loop_taken[-2 - pe] = 1;
        }
        // The free end's piece runs on along the ray to the junction.
        Edge& me = edges[ei];
        if (side == 0) {
          std::vector<int> lead(ray.rbegin(), ray.rend());
          lead.erase(std::remove(lead.begin(), lead.end(), hit), lead.end());
          me.px.insert(me.px.begin(), lead.begin(), lead.end());
        } else {
          for (int r : ray)
            if (r != hit) me.px.push_back(r);
        }
        me.node[side] = c;
        for (int p : first.px) owner[p] = static_cast<int>(edges.size());
        edges.push_back(std::move(first));
        if (second.alive) {
          for (int p : second.px) owner[p] = static_cast<int>(edges.size());
          edges.push_back(std::move(second));
        }
      }
    }
  }
  for (size_t li = 0; li < loops.size(); ++li)
    if (!loop_taken[li]) {
      std::vector<Vec2> loop;
      for (int p : loops[li]) loop.push_back(xy(p));
      closed_.push_back(std::move(loop));
    }

  // The piece ends at each junction, each leaving it in a direction. Junctions of more ends than
  // this (many strokes through one point) are paired differently, below.
  constexpr size_t kMostEndsPairedExactly = 12;  // 10,395 pairings at 12
  struct End {
    int edge, side;  // side 0: the piece's first pixel; 1: its last
    Vec2 dir;        // leaving the junction
    Vec2 far;        // a point further along, for telling sides apart at a tangency
    Vec2 from_centre;  // the direction from the junction's centre, where many strokes meet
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
      auto along = [&](int k) { return xy(side == 0 ? e.px[std::min(k, n - 1)] : e.px[n - 1 - std::min(k, n - 1)]); };
      // Two directions: along the piece itself, from a stroke's width out of the junction's blob
      // (thinning bends the first pixels) to `reach` beyond; and from the junction's centre to
      // `reach` along the piece. Where a few strokes meet, the first: from the centre, a junction
      // joined from a crossing and a corner nearby (an arm's line over the chest's corner and the
      // abdomen's just below it) tilted every end by the distance between the two. Where more
      // than kMostEndsPairedExactly ends meet at one point, the second: there the pieces start well out from the point, and along
      // a curved stroke its two ends' own directions are no longer opposite (fourteen circles
      // through one point).
      const int skip = std::min(static_cast<int>(std::ceil(stroke)), n / 3);
      Vec2 d = along(skip + reach) - along(skip), from_centre = along(reach) - centre[e.node[side]];
      if (glm::length(d) < 1e-9) d = along(n - 1) - centre[e.node[side]];
      if (glm::length(from_centre) < 1e-9) from_centre = along(n - 1) - centre[e.node[side]];
      auto unit = [](Vec2 v) { return glm::length(v) > 0 ? glm::normalize(v) : Vec2{1, 0}; };
      ends[e.node[side]].push_back({static_cast<int>(ei), side, unit(d), along(3 * reach), unit(from_centre)});
    }
  }

  // Each junction's ways of pairing its ends, best first by good continuation. A pair's cost is
  // the square root of how far the stroke turns through it (0 straight on), so that one stroke
  // going straight through and another turning a corner there (an arm's line across the chest's
  // corner) costs less than two strokes bending halfway each, which smooth strokes seldom do at
  // one point. Past a right angle the cost climbs steeply, since a stroke seldom turns back on
  // itself (the chest's side going on into the abdomen's, just below it, would leave the chest's
  // bottom and the abdomen's top as one hairpin). At a tangency, ends on opposite sides of the
  // common line are not one stroke. An end left unpaired (an odd junction: a shape's side ending
  // on another's line) costs a right angle's turn.
  constexpr size_t kKept = 12;                   // pairings kept per junction for the search below
  struct Pairing {
    std::vector<int> with;  // per end, the end it pairs with; -2: unpaired
    double cost = 0;
  };
  std::vector<int> junctions;                     // the junctions with two ends or more, in order
  std::vector<const std::vector<End>*> ends_of;   // per junction above
  std::vector<std::vector<Pairing>> options;      // per junction above, best first
  for (auto& junction : ends) {
    const auto& c = junction.first;
    auto& list = junction.second;  // not a structured binding: clang 14 cannot capture one
    const size_t k = list.size();
    if (k < 2) continue;
    if (k > kMostEndsPairedExactly)
      for (auto& e : list) e.dir = e.from_centre;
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
    const Vec2 o = centre[c];
    auto cost = [&](const End& a, const End& b) {
      const double turn = M_PI - std::acos(std::clamp(glm::dot(a.dir, b.dir), -1.0, 1.0));
      double s = std::sqrt(turn) + (turn > M_PI / 2 ? 1.5 * (turn - M_PI / 2) * (turn - M_PI / 2) : 0.0);
      if (tangent) {
        // Which side of the common line each end bends to: above, below, or along it (a
        // straight edge lying on the line). Ends on the same side belong to one stroke.
        auto side = [&](const End& e) {
          const Vec2 d = e.far - o;
          const double x = cross2(axis, d), len = glm::length(d);
          return std::abs(x) < 0.15 * len ? 0 : (x > 0 ? 1 : -1);
        };
        s += side(a) == side(b) ? 0.0 : 1.5;
      }
      return s;
    };
    const double unpaired = std::sqrt(M_PI / 2);
    std::vector<Pairing> found;
    if (k > kMostEndsPairedExactly) {
      // A tangle of many strokes thinned into one junction (a scribbled-over scan): the pairings
      // are too many to try ((k - 1)!! of them: 2 million at 16 ends; 654 million at 20 took 19 s,
      // and a scribble of 24 ran past five minutes). Cheapest pairs first instead; and, for the
      // search below, the cheapest few of that pairing with two of its pairs swapped (a, b and
      // c, d as a, d and c, b, or as a, c and b, d).
      std::vector<std::tuple<double, int, int>> pairs;
      for (size_t i = 0; i < k; ++i)
        for (size_t j = i + 1; j < k; ++j) pairs.emplace_back(cost(list[i], list[j]), static_cast<int>(i), static_cast<int>(j));
      std::stable_sort(pairs.begin(), pairs.end(), [](const auto& a, const auto& b) { return std::get<0>(a) < std::get<0>(b); });
      Pairing p{std::vector<int>(k, -2), 0};
      for (const auto& [c2, i, j] : pairs)
        if (p.with[i] < 0 && p.with[j] < 0) p.with[i] = j, p.with[j] = i, p.cost += c2;
      for (int w : p.with) p.cost += w < 0 ? unpaired : 0;
      found.push_back(p);
      std::vector<std::tuple<double, int, int, int>> swaps;  // the cost after, the two pairs' first ends, which way
      for (size_t a = 0; a < k; ++a)
        for (size_t c2 = a + 1; c2 < k; ++c2) {
          const int b = p.with[a], d = p.with[c2];
          if (b < static_cast<int>(a) || d < static_cast<int>(c2) || b == static_cast<int>(c2)) continue;  // each pair once, as (a, b) with a < b
          const double was = cost(list[a], list[b]) + cost(list[c2], list[d]);
          swaps.emplace_back(p.cost + cost(list[a], list[d]) + cost(list[c2], list[b]) - was, static_cast<int>(a), static_cast<int>(c2), 0);
          swaps.emplace_back(p.cost + cost(list[a], list[c2]) + cost(list[b], list[d]) - was, static_cast<int>(a), static_cast<int>(c2), 1);
        }
      const size_t keep = std::min(swaps.size(), kKept - 1);
      std::partial_sort(swaps.begin(), swaps.begin() + static_cast<long>(keep), swaps.end());
      for (size_t i = 0; i < keep; ++i) {
        const auto [c3, a, c2, way] = swaps[i];
        const int b = p.with[a], d = p.with[c2];
        Pairing q = p;
        if (way == 0) q.with[a] = d, q.with[d] = a, q.with[c2] = b, q.with[b] = c2;
        else q.with[a] = c2, q.with[c2] = a, q.with[b] = d, q.with[d] = b;
        q.cost = c3;
        found.push_back(std::move(q));
      }
    } else {
      std::vector<int> cur(k, -1);
      std::function<void(double)> search = [&](double acc) {
        size_t i = 0;
        while (i < k && cur[i] != -1) ++i;
        if (i == k) {
          found.push_back({cur, acc});
          return;
        }
        // Leave one end unpaired, only when the count is odd.
        if (k % 2 == 1 && std::count(cur.begin(), cur.end(), -2) == 0) {
          cur[i] = -2;
          search(acc + unpaired);
          cur[i] = -1;
        }
        for (size_t j = i + 1; j < k; ++j) {
          if (cur[j] != -1) continue;
          cur[i] = static_cast<int>(j), cur[j] = static_cast<int>(i);
          search(acc + cost(list[i], list[j]));
          cur[i] = cur[j] = -1;
        }
      };
      search(0);
      std::stable_sort(found.begin(), found.end(), [](const Pairing& a, const Pairing& b) { return a.cost < b.cost; });
      if (found.size() > kKept) found.resize(kKept);
    }
    junctions.push_back(c);
    ends_of.push_back(&list);
    options.push_back(std::move(found));
  }

  // Where one shape's corner lies on another's line, the two share a stretch of it: the shape
  // ends at a T-junction, runs along the other's line, and leaves at a second T. An end left
  // unpaired at a junction therefore continues along the shortest piece there that leads to
  // another junction with an unpaired end; that piece is walked by both strokes.
  const double max_shared = 25 * stroke + 10;
  const size_t J = junctions.size();
  std::map<int, size_t> index_of;  // junction -> its place in `junctions`
  for (size_t j = 0; j < J; ++j) index_of[junctions[j]] = j;
  // Per piece end (2 * piece + side): the end it continues into, or -1.
  std::vector<int> partner(2 * edges.size(), -1);
  struct Shared {
    int piece = -1;
    bool reverse = false;  // walk the piece from its last pixel to its first
    int into = -1;         // the unpaired end the stroke continues into
  };
  std::vector<Shared> shared(2 * edges.size());
  std::vector<size_t> choice(J, 0);
  auto apply = [&] {
    std::fill(partner.begin(), partner.end(), -1);
    for (size_t j = 0; j < J; ++j) {
      const auto& list = *ends_of[j];
      const auto& with = options[j][choice[j]].with;
      for (size_t i = 0; i < list.size(); ++i)
        if (with[i] >= 0) partner[2 * list[i].edge + list[i].side] = 2 * list[with[i]].edge + list[with[i]].side;
    }
    std::fill(shared.begin(), shared.end(), Shared{});
    for (size_t j = 0; j < J; ++j)
      for (const auto& u : *ends_of[j]) {
        if (partner[2 * u.edge + u.side] >= 0) continue;
        double best = 1e300;
        for (const auto& v : *ends_of[j]) {
          if (v.edge == u.edge) continue;
          const Edge& pe = edges[v.edge];
          const int other = pe.node[1 - v.side];
          if (other < 0 || other == junctions[j] || static_cast<double>(pe.px.size()) > max_shared) continue;
          for (const auto& u2 : ends[other]) {
            if (partner[2 * u2.edge + u2.side] >= 0 || u2.edge == v.edge) continue;
            if (static_cast<double>(pe.px.size()) < best) {
              best = static_cast<double>(pe.px.size());
              shared[2 * u.edge + u.side] = {v.edge, v.side == 1, 2 * u2.edge + u2.side};
            }
          }
        }
      }
  };

  // The pairs walked into strokes: every piece belongs to one stroke, or two where shared. A
  // stroke is a list of pieces, each walked forward or in reverse; `through` counts how often it
  // passes each junction.
  struct Walked {
    std::vector<std::pair<int, bool>> pieces;
    bool closed = false, simple = true;
    bool closable = false;  // open, but its ends as close as a hand-drawn stroke's that closes
    bool sliver = false;    // closed (or closable), but far thinner than any shape drawn as a part
    double concave = 0;     // closed (or closable): the share of its convex hull's area it leaves out
    // A shape: closed, or closable, passing no junction twice, and no sliver.
    bool good() const { return (closed || closable) && simple && !sliver; }
  };
  // Per piece: its length, and twice the area its pixels sweep about the origin (the shoelace
  // terms), for a closed stroke's area without walking its pixels.
  std::vector<double> piece_length(edges.size(), 0), piece_sweep(edges.size(), 0);
  std::vector<Vec2> piece_lo(edges.size(), Vec2(1e300)), piece_hi(edges.size(), Vec2(-1e300));
  for (size_t e = 0; e < edges.size(); ++e) {
    for (size_t i = 1; i < edges[e].px.size(); ++i) {
      const Vec2 a = xy(edges[e].px[i - 1]), b = xy(edges[e].px[i]);
      piece_length[e] += glm::length(b - a), piece_sweep[e] += cross2(a, b);
    }
    for (int p : edges[e].px) piece_lo[e] = glm::min(piece_lo[e], xy(p)), piece_hi[e] = glm::max(piece_hi[e], xy(p));
  }
  // A closed stroke thinner than this (4 pi area over perimeter squared: 1 for a circle, 0.5 for
  // a rectangle four times as long as wide, 0.14 at twenty) is taken for the sliver between two
  // shapes' nearly parallel lines walked as one stroke (the chest's bottom and the abdomen's top
  // just below it), not for a shape: a decomposition that makes one is worse.
  constexpr double kThinnest = 0.15;
  // And per piece, the convex hull of its pixels: a closed stroke's hull is the hull of its
  // pieces' hulls, for how concave it is.
  std::vector<std::vector<Vec2>> piece_hull(edges.size());
  size_t hull_points_in_all = 0;
  for (size_t e = 0; e < edges.size(); ++e) {
    std::vector<Vec2> pts;
    for (int p : edges[e].px) pts.push_back(xy(p));
    piece_hull[e] = geometry::convex_hull(pts);
    hull_points_in_all += piece_hull[e].size();
  }
  std::vector<Vec2> hull_points;
  auto thinness = [&](Walked& w) {
    double sweep = 0, length = 0;
    hull_points.clear();
    for (size_t i = 0; i < w.pieces.size(); ++i) {
      const auto [e, reverse] = w.pieces[i];
      const auto [f, next_reverse] = w.pieces[(i + 1) % w.pieces.size()];
      sweep += reverse ? -piece_sweep[e] : piece_sweep[e];
      length += piece_length[e];
      const Vec2 last = xy(reverse ? edges[e].px.front() : edges[e].px.back());
      const Vec2 first = xy(next_reverse ? edges[f].px.back() : edges[f].px.front());
      sweep += cross2(last, first), length += glm::length(first - last);
      hull_points.insert(hull_points.end(), piece_hull[e].begin(), piece_hull[e].end());
    }
    w.sliver = length > 0 && 4 * M_PI * 0.5 * std::abs(sweep) / (length * length) < kThinnest;
    {
      const std::vector<Vec2> hull = geometry::convex_hull(hull_points);
      double hull_area = 0;
      for (size_t i = 0; i < hull.size(); ++i) hull_area += cross2(hull[i], hull[(i + 1) % hull.size()]);
      hull_area = 0.5 * std::abs(hull_area);
      w.concave = hull_area > 0 ? std::max(0.0, 1 - 0.5 * std::abs(sweep) / hull_area) : 0;
    }
  };
  std::vector<uint8_t> walked(edges.size());
  std::vector<uint32_t> through(J, 0);
  uint32_t stamp = 0;
  auto walk_all = [&](std::vector<Walked>& out) {
    out.clear();
    std::fill(walked.begin(), walked.end(), 0);
    for (size_t s = 0; s < edges.size(); ++s) {
      if (!edges[s].alive || walked[s]) continue;
      Walked w;
      ++stamp;
      auto pass = [&](int edge, int side) {  // through the junction at this end
        const int c = edges[edge].node[side];
        if (c < 0) return;
        const auto it = index_of.find(c);
        if (it == index_of.end()) return;
        if (through[it->second] == stamp) w.simple = false;
        through[it->second] = stamp;
      };
      walked[s] = 1;
      w.pieces.push_back({static_cast<int>(s), false});
      // Forward from (s, side 1), then backward from (s, side 0) if the stroke is open.
      int at = 2 * static_cast<int>(s) + 1;
      while (true) {
        int next = partner[at];
        pass(at / 2, at % 2);
        if (next < 0) {
          const Shared& sh = shared[at];
          if (sh.piece < 0) break;
          w.pieces.push_back({sh.piece, sh.reverse});  // the stretch both strokes share
          pass(sh.piece, sh.reverse ? 0 : 1);
          next = sh.into;
        }
        const int ne = next / 2, nside = next % 2;
        if (ne == static_cast<int>(s) && nside == 0) {
          w.closed = true;
          break;
        }
        if (walked[ne]) {
          w.simple = false;
          break;
        }
        walked[ne] = 1;
        w.pieces.push_back({ne, nside == 1});
        at = 2 * ne + (1 - nside);
      }
      if (!w.closed) {
        std::vector<std::pair<int, bool>> front;
        int back = 2 * static_cast<int>(s);
        while (true) {
          const int next = partner[back];
          if (next < 0) break;
          pass(back / 2, back % 2);
          const int ne = next / 2, nside = next % 2;
          if (walked[ne]) break;
          walked[ne] = 1;
          front.push_back({ne, nside == 0});  // walked toward the junction
          back = 2 * ne + (1 - nside);
        }
        w.pieces.insert(w.pieces.begin(), front.rbegin(), front.rend());
      }
      if (!w.closed && w.simple) {
        // Drawn by hand, a stroke may stop short of where it began: it is a shape if build_outlines
        // would close it (close_stroke: the gap under kMostGap of its box's diagonal).
        Vec2 lo(1e300), hi(-1e300);
        for (const auto& [piece, reverse] : w.pieces) lo = glm::min(lo, piece_lo[piece]), hi = glm::max(hi, piece_hi[piece]);
        const auto [e0, r0] = w.pieces.front();
        const auto [e1, r1] = w.pieces.back();
        const Vec2 first = xy(r0 ? edges[e0].px.back() : edges[e0].px.front()), last = xy(r1 ? edges[e1].px.front() : edges[e1].px.back());
        w.closable = glm::length(last - first) <= kMostGap * glm::length(hi - lo);
      }
      if (w.closed || w.closable) thinness(w);
      out.push_back(std::move(w));
    }
  };

  // The pairing at every junction on its own can still join two shapes into one stroke, or leave
  // one open: where a shape's corner lies on another's line and a third's line runs on past it
  // nearly straight (an arm's side past the chest's and the abdomen's corners), good continuation
  // alone cannot tell which line goes on. So the junctions' pairings are chosen together: fewest
  // strokes that are open, pass a junction twice or are slivers; then as many good strokes as
  // the drawing has shapes, when that is known (else as many as can be); then fewest open; then
  // least turning and least concavity. (Two shapes crossing twice are also two good strokes when
  // both crossings turn corners: their union's outline and their overlap's, which the count of
  // shapes tells apart where the turning does not.) From each junction's best, the junctions on troubled strokes
  // try their other pairings, one junction at a time and then two a piece joins, taking the
  // change that does best while one does better; then every junction not at its best tries its
  // other pairings the same way, so that a change made on the way is undone where another does
  // as well at less turning.
  // A part is an affine blend of circle, triangle and square, all convex: a stroke that leaves
  // out a twentieth of its convex hull costs as much as a right-angle turn. (Where a forearm's
  // bottom corners lie on the hand's outline, the turns at the two corners cost alike both ways,
  // and the forearm took the hand's top, bulging into it, for its bottom: the hand at IoU 0.87.)
  constexpr double kConcave = 25;
  // A stroke left open across a gap costs a little, so that a way through that closes it wins.
  constexpr double kGap = 0.5;
  std::vector<Walked> strokes;
  struct Score {
    int bad = 0, open = 0;  // strokes open, passing a junction twice, or slivers; and those open
    long miss = 0;          // how far the good strokes' count is from `shapes` (unknown: minus the count)
    double cost = 0;
    bool operator<(const Score& o) const {  // worse
      if (bad != o.bad) return bad > o.bad;
      if (miss != o.miss) return miss > o.miss;
      if (open != o.open) return open > o.open;
      return cost > o.cost + 1e-9;
    }
  };
  auto score = [&] {
    apply();
    walk_all(strokes);
    Score sc;
    long good = 0;
    for (const auto& w : strokes) {
      const bool ok = w.good();
      sc.bad += !ok, sc.open += !w.closed && !w.closable, good += ok;
    }
    sc.miss = shapes ? std::abs(good - static_cast<long>(shapes)) : -good;
    for (size_t j = 0; j < J; ++j) sc.cost += options[j][choice[j]].cost;
    for (const auto& w : strokes)
      if (w.good()) sc.cost += kConcave * w.concave + (w.closable ? kGap : 0.0);
    return sc;
  };
  Score best = score();
  // Each choice tried walks every piece, and the search walks this many pieces at most: the
  // shipped sketches walk 5,000-210,000 (60-1,900 choices of 90-110 pieces), and a page of forty
  // ellipses scribbled over each other took 135 million (109,000 choices of 1,231 pieces, two
  // seconds; eighty ellipses, twelve seconds). Past it, what was best so far stands.
  constexpr double kMostWalked = 3e7;
  const long most_tries =
      std::max(1000L, static_cast<long>(kMostWalked / static_cast<double>(std::max<size_t>(1, edges.size() + hull_points_in_all))));
  long tries = 0;
  auto try_choice = [&] {
    if (++tries > most_tries) {
      Score worst;
      worst.bad = std::numeric_limits<int>::max();
      return worst;
    }
    return score();
  };
  // The junctions on strokes that are open, pass a junction twice or are slivers.
  auto troubled = [&] {
    std::vector<uint8_t> on(J, 0);
    for (const auto& w : strokes) {
      if (w.good()) continue;
      for (const auto& [piece, reverse] : w.pieces)
        for (int n : edges[piece].node)
          if (n >= 0)
            if (auto it = index_of.find(n); it != index_of.end()) on[it->second] = 1;
    }
    std::vector<size_t> out;
    for (size_t j = 0; j < J; ++j)
      if (on[j] && options[j].size() > 1) out.push_back(j);
    return out;
  };
  // Junctions a piece joins: a change at one often needs one at the other (the two crossings of
  // two shapes, the two ends of a sliver).
  std::vector<std::vector<size_t>> joined(J);
  for (const Edge& e : edges) {
    if (!e.alive || e.node[0] < 0 || e.node[1] < 0) continue;
    const auto a = index_of.find(e.node[0]), b = index_of.find(e.node[1]);
    if (a == index_of.end() || b == index_of.end() || a->second == b->second) continue;
    joined[a->second].push_back(b->second), joined[b->second].push_back(a->second);
  }
  for (auto& j : joined) std::sort(j.begin(), j.end()), j.erase(std::unique(j.begin(), j.end()), j.end());
  // The best change of one junction among `which`, or of two that a piece joins, kept if it does
  // better than `best`; whether one was.
  auto step = [&](const std::vector<size_t>& which, bool two) {
    Score top = best;
    std::vector<std::pair<size_t, size_t>> change;
    std::vector<uint8_t> among(J, 0);
    for (size_t j : which) among[j] = 1;
    for (size_t j1 : which) {
      const size_t was1 = choice[j1];
      for (size_t a = 0; a < options[j1].size(); ++a) {
        if (a == was1) continue;
        choice[j1] = a;
        if (!two) {
          if (const Score sc = try_choice(); top < sc) top = sc, change = {{j1, a}};
          continue;
        }
        for (size_t j2 : joined[j1]) {
          if (j2 < j1 || !among[j2]) continue;
          const size_t was2 = choice[j2];
          for (size_t b = 0; b < options[j2].size(); ++b) {
            if (b == was2) continue;
            choice[j2] = b;
            if (const Score sc = try_choice(); top < sc) top = sc, change = {{j1, a}, {j2, b}};
          }
          choice[j2] = was2;
        }
      }
      choice[j1] = was1;
    }
    for (const auto& [j, a] : change) choice[j] = a;
    if (change.empty()) return false;
    best = top;
    return true;
  };
  constexpr int kMostSteps = 40;
  for (int n = 0; n < kMostSteps; ++n) {
    const std::vector<size_t> trouble = troubled();
    if (trouble.empty() || !(step(trouble, false) || step(trouble, true))) break;
  }
  for (int n = 0; n < kMostSteps; ++n) {
    std::vector<size_t> off_best;
    for (size_t j = 0; j < J; ++j)
      if (choice[j] != 0) off_best.push_back(j);
    const std::vector<size_t> trouble = troubled();
    std::vector<size_t> both = off_best;
    both.insert(both.end(), trouble.begin(), trouble.end());
    std::sort(both.begin(), both.end());
    both.erase(std::unique(both.begin(), both.end()), both.end());
    if (off_best.empty() || !(step(both, false) || step(both, true))) break;
  }
  score();  // the strokes of the choice kept
  for (const Walked& w : strokes) {
    std::vector<Vec2> path;
    for (const auto& [piece, reverse] : w.pieces) {
      const auto& px = edges[piece].px;
      if (reverse)
        for (auto it = px.rbegin(); it != px.rend(); ++it) path.push_back(xy(*it));
      else
        for (int p : px) path.push_back(xy(p));
    }
    if (path.size() < 3) continue;
    if (!w.closed) open_.push_back(std::move(path));
    else if (w.simple) closed_.push_back(std::move(path));
    else tangled_.push_back(std::move(path));
  }
}

}  // namespace scaffold::sketch
