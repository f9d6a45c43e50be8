// scaffold — sketch library. SPDX-License-Identifier: MIT
#include "nodes/sketch/sketch.h"

#include <algorithm>
#include <iterator>
#include <array>
#include <cctype>
#include <cmath>
#include <map>
#include <optional>
#include <set>
#include <stdexcept>

#include "graph/atomic_file.h"
#include "graph/diagnostics.h"
#include "nodes/shape/fit.h"
#include "nodes/sketch/stroke_graph.h"
#include "nodes/sketch/svg.h"

namespace scaffold::sketch {
namespace {

// The ends of a stroke, where an overshoot or gap is looked for: this fraction of its length.
constexpr double kEndWindow = 0.25;

double diagonal(const std::vector<Vec2>& p) {
  Vec2 lo(1e300), hi(-1e300);
  for (const auto& q : p) lo = glm::min(lo, q), hi = glm::max(hi, q);
  return glm::length(hi - lo);
}

double seg_dist(Vec2 p, Vec2 a, Vec2 b) {
  const Vec2 ab = b - a;
  const double l = glm::dot(ab, ab);
  const double t = l > 0 ? std::clamp(glm::dot(p - a, ab) / l, 0.0, 1.0) : 0.0;
  return glm::length(p - (a + t * ab));
}

// Distance between two outlines; 0 when they touch or overlap.
double gap(const std::vector<Vec2>& a, const std::vector<Vec2>& b) {
  if (inside_polygon(a[0], b) || inside_polygon(b[0], a)) return 0;
  double best = 1e300;
  for (int pass = 0; pass < 2; ++pass) {
    const auto& p = pass ? b : a;
    const auto& q = pass ? a : b;
    for (const auto& v : p)
      for (size_t i = 0; i < q.size(); ++i) best = std::min(best, seg_dist(v, q[i], q[(i + 1) % q.size()]));
  }
  return best;
}

// Cuts out the small loops a pen's tremor makes where a stroke doubles back over itself for a
// point or two, each at its crossing: a loop enclosing under 1% of the outline's area. A larger
// one (two shapes drawn as one stroke) stays, for the outline to be refused as crossing itself.
// A tremor's loop is local, so each edge is tested against those within a twentieth of the
// outline's points after it (a 5,000-point outline with a loop every few points, restarted after
// each cut over every pair, took 9 s), once from the outline's start and once from halfway
// round, for a loop through the start.
void cut_small_loops(std::vector<Vec2>& ring) {
  const double whole = std::abs(shape::polygon_area(ring));
  auto pass = [&](std::vector<Vec2>& r) {
    bool any = false;
    for (size_t i = 0; i + 2 < r.size();) {
      const size_t n = r.size(), reach = std::min(n - 1, i + n / 20 + 8);
      bool cut = false;
      for (size_t j = i + 2; j <= reach && !cut; ++j) {
        if (i == 0 && j == n - 1) continue;  // neighbours through the closing edge
        const auto x = shape::segment_crossing(r[i], r[i + 1], r[j], r[(j + 1) % n]);
        if (!x) continue;
        std::vector<Vec2> loop{*x};  // from the crossing through r[i + 1 .. j]
        loop.insert(loop.end(), r.begin() + static_cast<ptrdiff_t>(i + 1), r.begin() + static_cast<ptrdiff_t>(j + 1));
        if (std::abs(shape::polygon_area(loop)) >= 0.01 * whole) continue;
        r.erase(r.begin() + static_cast<ptrdiff_t>(i + 1), r.begin() + static_cast<ptrdiff_t>(j + 1));
        r.insert(r.begin() + static_cast<ptrdiff_t>(i + 1), *x);
        cut = any = true;
      }
      if (!cut) ++i;  // else test edge i, now ending at the crossing, again
    }
    return any;
  };
  pass(ring);
  std::vector<Vec2> turned(ring);
  std::rotate(turned.begin(), turned.begin() + static_cast<ptrdiff_t>(turned.size() / 2), turned.end());
  if (pass(turned)) ring.swap(turned);
}

// How far across an outline is: the median, over points round it, of the distance to the
// nearest part of the outline a quarter of its points or more away along it. A brush's or
// calligraphy pen's stroke is saved as a filled shape of its edges (Inkscape's calligraphy tool,
// Illustrator's blob brush), out along one side of the stroke and back along the other, so that
// is across the stroke; for a part's outline, across the part (on the shipped sketches, at least
// 0.22 of its size: the posed figure's raised upper arm).
double ribbon_width(const std::vector<Vec2>& ring) {
  const size_t n = ring.size(), apart = std::max<size_t>(2, n / 4), step = std::max<size_t>(1, n / 100);
  std::vector<double> nearest;
  for (size_t i = 0; i < n; i += step) {
    double best = 1e300;
    for (size_t k = 0; k < n; ++k) {
      const size_t gap = std::min((k + n - i) % n, (i + n - k) % n);
      if (gap < apart || (k + 1) % n == i) continue;
      best = std::min(best, seg_dist(ring[i], ring[k], ring[(k + 1) % n]));
    }
    if (best < 1e300) nearest.push_back(best);
  }
  if (nearest.empty()) return 1e300;
  std::nth_element(nearest.begin(), nearest.begin() + static_cast<ptrdiff_t>(nearest.size() / 2), nearest.end());
  return nearest[nearest.size() / 2];
}

// Strokes drawn end to end as one outline (a part drawn in two or more strokes, the pen lifted
// partway round, as a tablet draws). Open strokes are joined where an end of one lies less than
// half as far from an end of another as each stroke's own two ends lie from each other, and
// within a fifth of the larger stroke's size (the gap one stroke may close across by itself),
// nearest pairs first, a chain never to itself. A chain is kept if close_stroke closes it, and
// tighter than any of its strokes closes by itself (the gap left is where the pen was lifted, not
// the rest of a shape); else its joins were of neighbouring parts' strokes that happen to end
// near each other: they are not made, and the strokes joined again without them.
std::vector<Drawn> join_strokes(std::vector<Drawn> drawn) {
  std::vector<size_t> open;
  for (size_t i = 0; i < drawn.size(); ++i)
    if (!drawn[i].closed && drawn[i].points.size() >= 2) open.push_back(i);
  if (open.size() < 2) return drawn;
  auto end_point = [&](size_t k, bool last) { return last ? drawn[k].points.back() : drawn[k].points.front(); };
  auto own_gap = [&](size_t k) { return glm::length(end_point(k, false) - end_point(k, true)); };
  struct Join {
    double d;
    size_t a, b;        // strokes
    bool a_end, b_end;  // which of each one's ends: its last point, or its first
  };
  std::vector<Join> joins;
  for (size_t x = 0; x < open.size(); ++x)
    for (size_t y = x + 1; y < open.size(); ++y)
      for (bool ea : {false, true})
        for (bool eb : {false, true}) {
          const size_t a = open[x], b = open[y];
          const double d = glm::length(end_point(a, ea) - end_point(b, eb));
          if (d <= kMostGap * std::max(diagonal(drawn[a].points), diagonal(drawn[b].points)) && d < 0.5 * own_gap(a) && d < 0.5 * own_gap(b))
            joins.push_back({d, a, b, ea, eb});
        }
  if (joins.empty()) return drawn;
  std::sort(joins.begin(), joins.end(), [](const Join& p, const Join& q) { return p.d < q.d; });
  // A chain: its strokes in order, each with whether it runs reversed.
  using Chain = std::vector<std::pair<size_t, bool>>;
  auto points_of = [&](const Chain& c) {
    std::vector<Vec2> pts;
    for (const auto& [k, reversed] : c) {
      const auto& q = drawn[k].points;
      if (reversed) pts.insert(pts.end(), q.rbegin(), q.rend());
      else pts.insert(pts.end(), q.begin(), q.end());
    }
    return pts;
  };
  auto closes = [&](const Chain& c) {
    double own = 1e300;
    for (const auto& e : c) own = std::min(own, own_gap(e.first));
    const std::vector<Vec2> pts = points_of(c);
    if (!(glm::length(pts.front() - pts.back()) < 0.5 * own)) return false;
    try {
      (void)close_stroke(pts);
      return true;
    } catch (const std::invalid_argument&) {
      return false;
    }
  };
  std::vector<uint8_t> forbidden(joins.size(), 0);
  std::vector<Chain> chains;
  for (int attempt = 0; attempt < 8; ++attempt) {
    std::vector<Chain> chain(drawn.size());
    std::vector<std::vector<size_t>> made(drawn.size());  // per chain, the joins that made it
    std::vector<size_t> head(drawn.size());
    for (size_t i : open) chain[i] = {{i, false}}, head[i] = i;
    std::vector<std::array<bool, 2>> used(drawn.size(), {false, false});
    for (size_t j = 0; j < joins.size(); ++j) {
      const Join& p = joins[j];
      if (forbidden[j] || used[p.a][p.a_end] || used[p.b][p.b_end] || head[p.a] == head[p.b]) continue;
      used[p.a][p.a_end] = used[p.b][p.b_end] = true;
      // A free end of a stroke is an end of its chain: the last where the chain's last stroke
      // runs out through it. Chain a is turned to end there and chain b to start there.
      const size_t ca = head[p.a], cb = head[p.b];
      auto at_last = [&](size_t c, size_t k, bool e) { return chain[c].back().first == k && e == !chain[c].back().second; };
      auto turn = [](Chain& c) {
        std::reverse(c.begin(), c.end());
        for (auto& e : c) e.second = !e.second;
      };
      if (!at_last(ca, p.a, p.a_end)) turn(chain[ca]);
      if (at_last(cb, p.b, p.b_end)) turn(chain[cb]);
      chain[ca].insert(chain[ca].end(), chain[cb].begin(), chain[cb].end());
      made[ca].insert(made[ca].end(), made[cb].begin(), made[cb].end());
      made[ca].push_back(j);
      chain[cb].clear(), made[cb].clear();
      for (const auto& e : chain[ca]) head[e.first] = ca;
    }
    bool again = false;
    chains.clear();
    for (size_t i : open) {
      if (chain[i].size() < 2) continue;
      if (closes(chain[i])) chains.push_back(chain[i]);
      else
        for (size_t j : made[i]) forbidden[j] = 1, again = true;
    }
    if (!again) break;
  }
  // Each chain takes the place of its first stroke in the document (outline_N counts in
  // document order); its other strokes' places go.
  std::vector<int> chain_at(drawn.size(), -1);  // per stroke, its chain; -2 if not its first
  for (size_t c = 0; c < chains.size(); ++c) {
    size_t first = drawn.size();
    for (const auto& e : chains[c]) first = std::min(first, e.first), chain_at[e.first] = -2;
    chain_at[first] = static_cast<int>(c);
  }
  std::vector<Drawn> out;
  for (size_t i = 0; i < drawn.size(); ++i) {
    if (chain_at[i] == -1) {
      out.push_back(std::move(drawn[i]));
      continue;
    }
    if (chain_at[i] < 0) continue;
    const Chain& c = chains[static_cast<size_t>(chain_at[i])];
    Drawn d;
    d.points = points_of(c);
    for (size_t e = 0; e < c.size(); ++e) {
      const Drawn& k = drawn[c[e].first];
      d.labels.insert(d.labels.end(), k.labels.begin(), k.labels.end());
      if (d.id.empty()) d.id = k.id;
      if (d.advice.empty()) d.advice = k.advice;
      d.origin += (e == 0 ? "" : e + 1 == c.size() ? " and " : ", ") + k.origin;
    }
    d.origin += " (drawn end to end)";
    out.push_back(std::move(d));
  }
  return out;
}

}  // namespace

namespace {
bool straight_line(const std::vector<Vec2>& pts) {
  if (pts.size() < 2) return false;
  // Along the two points furthest apart (from the first, then from that one), every point within
  // a fiftieth of their distance of the line through them.
  auto furthest = [&](Vec2 from) {
    return *std::max_element(pts.begin(), pts.end(), [&](Vec2 a, Vec2 b) { return glm::length(a - from) < glm::length(b - from); });
  };
  const Vec2 a = furthest(pts.front()), b = furthest(a);
  const double length = glm::length(b - a);
  if (!(length > 0)) return false;
  const Vec2 along = (b - a) / length;
  return std::all_of(pts.begin(), pts.end(), [&](Vec2 p) { return std::abs(along.x * (p - a).y - along.y * (p - a).x) <= 0.02 * length; });
}
}  // namespace

std::vector<Drawn> combined_outlines(const std::vector<Polyline>& subpaths, const std::string& origin, const std::string& how,
                                     const std::string& id, std::vector<std::string>& warnings) {
  const std::vector<const Polyline*> apart = combined_shapes(subpaths);
  if (apart.empty()) return {};
  warnings.push_back(origin + ": has " + std::to_string(subpaths.size()) + " subpaths, " + how + ": each of the " + std::to_string(apart.size()) +
                     " apart from the others is read as an outline of its own, identified from the layout" +
                     (apart.size() < subpaths.size() ? " (the rest, too small to be parts, are left out)" : ""));
  std::vector<Drawn> out;
  for (size_t k = 0; k < apart.size(); ++k) {
    Drawn d;
    d.points = apart[k]->points;
    d.closed = apart[k]->closed;
    if (!id.empty()) d.id = id + "_" + std::to_string(k + 1);
    d.origin = origin + " (its subpath " + std::to_string(k + 1) + " of " + std::to_string(apart.size()) + ")";
    out.push_back(std::move(d));
  }
  return out;
}

std::vector<Vec2> close_stroke(const std::vector<Vec2>& pts) {
  const size_t n = pts.size();
  if (n < 3) throw std::invalid_argument("the stroke has fewer than three points");
  std::vector<double> len(n, 0);
  for (size_t i = 1; i < n; ++i) len[i] = len[i - 1] + glm::length(pts[i] - pts[i - 1]);
  const double total = len.back();
  size_t head = 0, tail = n - 1;
  while (head + 1 < n && len[head + 1] <= kEndWindow * total) ++head;
  while (tail > 0 && len[tail - 1] >= (1 - kEndWindow) * total) --tail;
  // An overshoot: the stroke's end runs on past its start and crosses it. Trimmed at the
  // crossing that keeps the smallest loop, so that no other crossing of the two ends is left in
  // it (a pen's end retracing the start, a little off it, crosses it back and forth).
  std::optional<std::pair<size_t, size_t>> inner;
  Vec2 at{0, 0};
  for (size_t i = 0; i <= head && i + 1 < n; ++i)
    for (size_t j = std::max(tail, i + 2); j + 1 < n; ++j)
      if (const auto x = shape::segment_crossing(pts[i], pts[i + 1], pts[j], pts[j + 1]); x && (!inner || j - i < inner->second - inner->first))
        inner = {i, j}, at = *x;
  if (inner) {
    std::vector<Vec2> out{at};
    out.insert(out.end(), pts.begin() + static_cast<ptrdiff_t>(inner->first + 1), pts.begin() + static_cast<ptrdiff_t>(inner->second + 1));
    return out;
  }
  // Else the closest pair between the stroke's two ends: the ends themselves across a gap, or
  // where an overshoot that does not cross its start comes nearest it.
  double best = 1e300;
  size_t bi = 0, bj = n - 1;
  for (size_t i = 0; i <= head; ++i)
    for (size_t j = tail; j < n; ++j) {
      if (j <= i + 2) continue;
      const double d = glm::length(pts[i] - pts[j]);
      if (d < best - 1e-12 * total) best = d, bi = i, bj = j;
    }
  const double diag = diagonal(pts);
  if (best > kMostGap * diag) {
    throw std::invalid_argument("the stroke is open and its ends are " + graph::brief_number(best) + " apart, too wide a gap to close (at most " +
                                graph::brief_number(kMostGap * diag) + ", " + graph::brief_number(kMostGap * 100) + "% of its size)");
  }
  std::vector<Vec2> out(pts.begin() + static_cast<ptrdiff_t>(bi), pts.begin() + static_cast<ptrdiff_t>(bj) + 1);
  if (glm::length(out.front() - out.back()) < 1e-12 * diag) out.pop_back();
  return out;
}

std::vector<int> identify_parts(const anatomy::Anatomy& a, const std::vector<std::vector<Vec2>>& outlines,
                                const std::vector<int>& fixed, const std::vector<std::string>& origins) {
  const size_t P = a.parts.size(), O = outlines.size();
  std::vector<std::string> missing;
  size_t free_parts = 0, free_outlines = O;
  for (size_t p = 0; p < P; ++p) {
    if (fixed[p] >= 0) --free_outlines;
    else ++free_parts;
  }
  if (free_outlines < free_parts) {
    std::vector<std::string> names;
    for (size_t p = 0; p < P; ++p)
      if (fixed[p] < 0) names.push_back(a.parts[p].name);
    const bool one = names.size() == 1;
    if (free_outlines == 0)
      throw std::runtime_error("the sketch has no outline for the part" + std::string(one ? " " : "s ") + anatomy::listed(names) +
                               ": anatomy '" + a.name + "' takes one closed outline for each of its parts; draw " + (one ? "it" : "them"));
    throw std::runtime_error("the sketch has " + std::to_string(free_outlines) + " unlabelled outline" + (free_outlines == 1 ? "" : "s") +
                             " for the " + std::to_string(free_parts) + " parts still unnamed (" + anatomy::listed(names) +
                             "); label them or draw the missing ones");
  }
  if (free_outlines > free_parts) {
    std::vector<bool> used(O, false);
    for (int f : fixed)
      if (f >= 0) used[f] = true;
    // The first few by name: a page of 2,000 shapes made a message of 67,000 characters.
    std::string extra;
    size_t named = 0;
    for (size_t o = 0; o < O; ++o)
      if (!used[o] && named++ < 8) extra += (extra.empty() ? "" : ", ") + origins[o];
    if (named > 8) extra += " and " + std::to_string(named - 8) + " more";
    throw std::runtime_error("the sketch has more outlines than the anatomy '" + a.name + "' has parts: " + std::to_string(free_outlines) +
                             " unlabelled for " + std::to_string(free_parts) + " unnamed parts (" + extra + ")");
  }

  std::vector<Vec2> c(O);
  std::vector<double> size(O);
  for (size_t o = 0; o < O; ++o) c[o] = shape::polygon_centroid(outlines[o]), size[o] = std::sqrt(std::abs(shape::polygon_area(outlines[o])));
  std::vector<std::vector<double>> join(O, std::vector<double>(O, 0));
  for (size_t i = 0; i < O; ++i)
    for (size_t j = i + 1; j < O; ++j) join[i][j] = join[j][i] = gap(outlines[i], outlines[j]) / std::min(size[i], size[j]);

  // Parts in breadth-first order from the root, so that each part's parent (and the spine part
  // its side is judged against) is placed before it.
  std::vector<int> order{a.root()};
  for (size_t k = 0; k < order.size(); ++k)
    for (int ch : a.parts[order[k]].children) order.push_back(ch);

  // Cost of putting part p on outline o, given the parts placed so far.
  auto cost = [&](const std::vector<int>& at, int p, int o) {
    double k = 0;
    const auto& part = a.parts[p];
    if (part.parent >= 0) {
      const int po = at[part.parent];
      k += join[o][po];  // parts that hang together touch
      if (part.stand == anatomy::Stand::Above && c[o].y > c[po].y) k += 1;  // SVG y points down
      if (part.stand == anatomy::Stand::Below && c[o].y < c[po].y) k += 1;
    }
    if (part.side != anatomy::Side::Center) {
      const int s = a.spine_of(p);
      if (s >= 0) {
        // A front view shows the character's left on the viewer's right: larger x.
        const double dx = (c[o].x - c[at[s]].x) / size[at[s]];
        if (part.side == anatomy::Side::Left && dx < 0) k += 2 + std::min(-dx, 2.0);
        if (part.side == anatomy::Side::Right && dx > 0) k += 2 + std::min(dx, 2.0);
      }
    }
    return k;
  };

  struct State {
    std::vector<int> at;
    std::vector<bool> used;
    double cost = 0;
  };
  constexpr size_t kBeam = 400;  // partial assignments kept per step; 16 parts x 400 x 16 is instant
  std::vector<State> beam(1);
  beam[0].at.assign(P, -1);
  beam[0].used.assign(O, false);
  for (size_t p = 0; p < P; ++p)
    if (fixed[p] >= 0) beam[0].used[fixed[p]] = true;
  for (int p : order) {
    std::vector<State> next;
    for (const State& s : beam) {
      if (fixed[p] >= 0) {
        State t = s;
        t.at[p] = fixed[p];
        t.cost += cost(t.at, p, fixed[p]);
        next.push_back(std::move(t));
        continue;
      }
      for (size_t o = 0; o < O; ++o) {
        if (s.used[o]) continue;
        State t = s;
        t.at[p] = static_cast<int>(o);
        t.used[o] = true;
        t.cost += cost(t.at, p, static_cast<int>(o));
        next.push_back(std::move(t));
      }
    }
    std::sort(next.begin(), next.end(), [](const State& x, const State& y) { return x.cost < y.cost; });
    if (next.size() > kBeam) next.resize(kBeam);
    beam = std::move(next);
  }
  return beam.front().at;
}

std::shared_ptr<shape::Outlines> build_outlines(std::vector<Drawn> drawn, const SketchOptions& opt, std::vector<std::string>& warnings) {
  if (drawn.empty()) throw std::runtime_error("the sketch has no shapes");
  drawn = join_strokes(std::move(drawn));
  // A straight line left open (a ground line, a centre line, a mark at each head's height, as
  // figure drawings are measured) encloses nothing and is no part's outline: left out, and said.
  // A part drawn in straight strokes end to end was joined into one outline above. (It had been
  // an error: "the stroke has fewer than three points", or a gap too wide to close.)
  // Past a few, one warning for all (a Grease Pencil sketch with thousands of stray strokes gave
  // a line each).
  constexpr size_t kGuidesNamed = 3;
  std::vector<std::string> guides;
  std::erase_if(drawn, [&](const Drawn& d) {
    if (d.closed || !straight_line(d.points)) return false;
    guides.push_back(d.origin);
    return true;
  });
  if (guides.size() <= kGuidesNamed) {
    for (const std::string& g : guides) warnings.push_back(g + ": a straight line, not an outline (a guide?), is left out");
  } else {
    std::string named;
    for (size_t k = 0; k < kGuidesNamed; ++k) named += (k ? ", " : "") + guides[k];
    warnings.push_back(std::to_string(guides.size()) + " straight lines, not outlines (guides? stray strokes?), are left out: " + named +
                       " and " + std::to_string(guides.size() - kGuidesNamed) + " more");
  }
  if (drawn.empty()) throw std::runtime_error("the sketch has only straight lines, no outline of a part");
  const anatomy::Anatomy* an = opt.anatomy;
  // Close, check and name every stroke.
  std::vector<std::vector<Vec2>> polys;
  std::vector<int> part_of;  // per outline: the labelled part, or -1
  std::vector<std::pair<std::string, std::string>> unmatched;  // labels that name no part: the warning, the label
  for (size_t i = 0; i < drawn.size(); ++i) {
    Drawn& d = drawn[i];
    int part = -1;
    std::string label_used;
    if (an)
      for (const auto& l : d.labels)
        if (!l.empty() && (part = anatomy::match_part(*an, l)) >= 0) {
          label_used = l;
          break;
        }
    // A label that names no part but is a typo away from one (or any data-part, which is only
    // ever a label) was most likely meant as that part: said, since the layout then decides.
    if (an && part < 0) {
      std::vector<std::string> names;
      for (const auto& p : an->parts) names.push_back(p.name);
      for (size_t k = 0; k < d.labels.size(); ++k) {
        const std::string norm = anatomy::part_name_of(d.labels[k]);
        if (norm.empty()) continue;
        const std::string near = graph::nearest(norm, names);
        if (k > 0 && near.empty()) continue;  // an id or label far from every part's name is no label
        unmatched.push_back({d.origin + ": '" + d.labels[k] + "' names no part of " + an->path +
                                 (near.empty() ? "." : "; did you mean '" + near + "'?") + " It is identified from the layout instead",
                             d.labels[k]});
        break;
      }
    }
    const std::string who = d.origin + (part >= 0 ? " (part '" + an->parts[part].name + "')" : "");
    std::vector<Vec2> pts;
    try {
      pts = d.closed ? d.points : close_stroke(d.points);
    } catch (const std::invalid_argument& e) {
      throw std::runtime_error(who + ": " + e.what() + d.advice);
    }
    std::vector<Vec2> clean;
    for (const auto& q : pts)
      if (clean.empty() || glm::length(q - clean.back()) > 0) clean.push_back(q);
    while (clean.size() > 1 && clean.front() == clean.back()) clean.pop_back();
    const double diag = clean.size() >= 2 ? diagonal(clean) : 0;
    if (clean.size() < 3 || std::abs(shape::polygon_area(clean)) <= 1e-9 * diag * diag)
      throw std::runtime_error(who + ": the outline encloses no area");
    // Only an outline that crosses itself has loops to cut, and is looked at again.
    const bool crossed = shape::self_intersects(clean);
    if (crossed) cut_small_loops(clean);
    const double across = ribbon_width(clean);
    const bool ribbon = across < 0.04 * diag;
    if (crossed && shape::self_intersects(clean))
      throw std::runtime_error(who + ": the outline crosses itself; draw each part as one simple closed shape" +
                               (ribbon ? " (it is a thin ribbon, as a brush or calligraphy stroke is saved: its edges, not its line; draw the "
                                         "part with a pen, pencil or shape tool)"
                                       : "") +
                               d.advice);
    if (ribbon)
      warnings.push_back(who + ": the outline is a thin ribbon (" + graph::brief_number(100 * across / diag) +
                         "% of its size across), as a brush or calligraphy stroke is saved: its edges, not its line. It is read as "
                         "drawn; if it is a line, draw the part with a pen, pencil or shape tool");
    polys.push_back(std::move(clean));
    part_of.push_back(part);
  }

  // Three or more labels that name no part are a sketch labelled for another anatomy (heavy.svg
  // read with spider8 said so of each of its twelve labels in turn): said once.
  if (unmatched.size() >= 3) {
    std::string list;
    for (size_t k = 0; k < unmatched.size(); ++k) list += (k ? ", '" : "'") + unmatched[k].second + "'";
    warnings.push_back(std::to_string(unmatched.size()) + " labels name no part of " + an->path + " (" + list +
                       "): is the sketch labelled for another anatomy? Its outlines are identified from the layout instead");
  } else {
    for (const auto& [warning, label] : unmatched) warnings.push_back(warning);
  }
  auto out = std::make_shared<shape::Outlines>();
  std::vector<int> outline_of_part;
  if (an) {
    std::vector<int> fixed(an->parts.size(), -1);
    for (size_t i = 0; i < polys.size(); ++i) {
      const int p = part_of[i];
      if (p < 0) continue;
      if (fixed[p] >= 0)
        throw std::runtime_error(drawn[i].origin + ": part '" + an->parts[p].name + "' is already drawn by " + drawn[fixed[p]].origin +
                                 "; each part takes one outline");
      fixed[p] = static_cast<int>(i);
    }
    std::vector<std::string> origins;
    for (const auto& d : drawn) origins.push_back(d.origin);
    outline_of_part = identify_parts(*an, polys, fixed, origins);
    // Limbs labelled for the viewer's sides ("left" on the viewer's left) are drawn across the
    // body from where the mesh has them: the warp pulls each arm and leg through the chest and
    // the other leg (found drawing heavy.svg so: 87 folds, and nothing said why). A pose can take
    // a limb or two across; most of them across is the labels.
    std::vector<double> x(an->parts.size(), std::nan(""));
    std::vector<bool> labelled(an->parts.size(), false);
    for (size_t p = 0; p < an->parts.size(); ++p)
      if (outline_of_part[p] >= 0) x[p] = shape::polygon_centroid(polys[outline_of_part[p]]).x;  // SVG x: the viewer's right
    for (int p : part_of)
      if (p >= 0) labelled[p] = true;
    if (const std::vector<std::string> across = anatomy::limbs_across(*an, x, labelled); !across.empty()) {
      throw std::runtime_error("the parts labelled " + anatomy::listed(across) + " are each on the other side of the body from where the anatomy '" +
                               an->name + "' has them: its left side is the character's left, which a front view shows on the viewer's " +
                               "right, and these labels follow the viewer's. Swap each left part's label for the right one's and right " +
                               "for left, or leave the limbs unlabelled (the layout then names them)");
    }
  }

  // Sketch space to mesh space.
  double scale = 1, sx = 0, sy = 0, mx = 0, my = 0;  // X = mx + (x - sx) s, Y = my + (sy - y) s
  std::string fit = opt.fit;
  if (fit == "height" && !opt.target_mesh) {
    warnings.push_back("fit = \"height\" needs a target_mesh; the sketch is left in its own units, y up (as fit = \"none\")");
    fit = "none";
  }
  if (fit == "height") {
    // The body's top, bottom and centre from the anatomy's fit parts, on the sketch or on the mesh.
    auto extent = [&](bool sketch_side, double& top, double& bottom, double& cx) -> bool {
      Vec2 lo(1e300), hi(-1e300);
      double xlo = 1e300, xhi = -1e300;
      bool any_top = false, any_bottom = false, any_center = false;
      auto visit = [&](const std::vector<int>& list, int which) {
        for (int p : list) {
          if (sketch_side) {
            for (const auto& q : polys[outline_of_part[p]]) {
              if (which == 0) lo.y = std::min(lo.y, q.y), any_top = true;
              if (which == 1) hi.y = std::max(hi.y, q.y), any_bottom = true;
              if (which == 2) xlo = std::min(xlo, q.x), xhi = std::max(xhi, q.x), any_center = true;
            }
          } else if (opt.target_parts) {
            const auto& tp = *opt.target_parts;
            auto it = std::find(tp.names.begin(), tp.names.end(), an->parts[p].name);
            if (it == tp.names.end()) continue;
            const auto label = static_cast<uint16_t>(it - tp.names.begin());
            for (size_t v = 0; v < tp.labels.size() && v < opt.target_mesh->positions.size(); ++v) {
              if (tp.labels[v] != label || tp.on_prop(v)) continue;  // a prop held high is not the top of the figure
              const auto& q = opt.target_mesh->positions[v];
              if (which == 0) hi.y = std::max(hi.y, double(q.y)), any_top = true;
              if (which == 1) lo.y = std::min(lo.y, double(q.y)), any_bottom = true;
              if (which == 2) xlo = std::min(xlo, double(q.x)), xhi = std::max(xhi, double(q.x)), any_center = true;
            }
          }
        }
      };
      if (an) {
        visit(an->fit_top, 0);
        visit(an->fit_bottom, 1);
        visit(an->fit_center, 2);
      }
      if (!(any_top && any_bottom && any_center)) return false;
      if (sketch_side) top = lo.y, bottom = hi.y;
      else top = hi.y, bottom = lo.y;
      cx = (xlo + xhi) / 2;
      return true;
    };
    double s_top, s_bottom, s_cx, m_top, m_bottom, m_cx;
    if (!extent(true, s_top, s_bottom, s_cx)) {  // no anatomy, or it names no fit parts: the bounding box
      Vec2 lo(1e300), hi(-1e300);
      for (const auto& p : polys)
        for (const auto& q : p) lo = glm::min(lo, q), hi = glm::max(hi, q);
      s_top = lo.y, s_bottom = hi.y, s_cx = (lo.x + hi.x) / 2;
    }
    if (!(opt.target_parts && an && extent(false, m_top, m_bottom, m_cx))) {
      if (opt.target_parts && an) warnings.push_back("target_parts has none of the anatomy's fit parts; using the mesh's bounding box");
      glm::vec3 lo(1e30f), hi(-1e30f);
      for (const auto& q : opt.target_mesh->positions) lo = glm::min(lo, q), hi = glm::max(hi, q);
      m_top = hi.y, m_bottom = lo.y, m_cx = (lo.x + hi.x) / 2;
    }
    if (!(s_bottom - s_top > 0)) throw std::runtime_error("the sketch has no height to fit to the mesh");
    scale = (m_top - m_bottom) / (s_bottom - s_top);
    sx = s_cx, sy = s_bottom, mx = m_cx, my = m_bottom;
    out->space = "mesh";
  } else {
    out->space = opt.units;
  }
  auto map = [&](Vec2 q) { return Vec2{mx + (q.x - sx) * scale, my + (sy - q.y) * scale}; };

  auto emit = [&](size_t i, const std::string& name, std::optional<Vec2> dir) {
    shape::Outline o;
    o.name = name;
    o.origin = drawn[i].origin;
    for (const auto& q : polys[i]) o.points.push_back(map(q));
    if (dir) o.direction = Vec2{dir->x, -dir->y};  // y flips; the scale is positive
    out->items.push_back(std::move(o));
  };
  if (!an) {
    std::set<std::string> names;
    for (size_t i = 0; i < polys.size(); ++i) {
      std::string name = drawn[i].id.empty() ? "outline_" + std::to_string(i + 1) : drawn[i].id;
      if (!names.insert(name).second) throw std::runtime_error(drawn[i].origin + ": a second outline with the id '" + name + "'");
      emit(i, name, std::nullopt);
    }
    return out;
  }
  // Anatomical directions, in sketch space (y flips when they are emitted).
  std::vector<Vec2> centre(an->parts.size());
  for (size_t p = 0; p < an->parts.size(); ++p) centre[p] = shape::polygon_centroid(polys[outline_of_part[p]]);
  const std::vector<Vec2> dirs = anatomy::anatomical_directions(*an, centre);
  for (size_t p = 0; p < an->parts.size(); ++p) {
    std::optional<Vec2> dir;
    if (glm::length(dirs[p]) > 0) dir = glm::normalize(dirs[p]);
    emit(static_cast<size_t>(outline_of_part[p]), an->parts[p].name, dir);
  }
  return out;
}

namespace {

// An id as Illustrator writes a name it was given: each character other than a letter, a digit or
// a space as _xHH_ (hex; "upper_arm_l" is "upper_x5F_arm_x5F_l"), and a name given twice with _N_
// after it ("hand_l_1_"). The name again; any other id as it is.
std::string illustrator_name(const std::string& id) {
  std::string out;
  for (size_t i = 0; i < id.size(); ++i) {
    if (i + 4 < id.size() && id.compare(i, 2, "_x") == 0 && id[i + 4] == '_' &&
        std::isxdigit(static_cast<unsigned char>(id[i + 2])) && std::isxdigit(static_cast<unsigned char>(id[i + 3]))) {
      out += static_cast<char>(std::stoi(id.substr(i + 2, 2), nullptr, 16));
      i += 4;
    } else {
      out += id[i];
    }
  }
  // A copy's number: _digits_ at the end.
  if (size_t end = out.size(); end >= 3 && out[end - 1] == '_') {
    size_t k = end - 1;
    while (k > 0 && std::isdigit(static_cast<unsigned char>(out[k - 1]))) --k;
    if (k < end - 1 && k > 1 && out[k - 1] == '_') out.erase(k - 1);
  }
  return out;
}

}  // namespace

std::vector<Drawn> drawn_from_svg(const std::string& path, std::vector<std::string>& warnings) {
  std::string text = graph::read_file(path);
  if (is_svgz(text)) text = svgz_to_svg(text, path);
  const SvgDocument doc = parse_svg(text, path);
  // Blender's Grease Pencil exporter writes each stroke as its line only with "Normalize"
  // thickness; without it, as a filled shape of the stroke's edges, which is no outline (a
  // stroke's two sides and its ends, crossing where the stroke's ends overlap).
  if (doc.grease_pencil)
    for (const auto& s : doc.shapes)
      if (s.filled_unstroked)
        throw std::runtime_error(path + ":" + std::to_string(s.line) + " " + s.element() +
                                 ": Blender's Grease Pencil exported this stroke as a filled shape, its edges, not its line: export "
                                 "again with File > Export > Grease Pencil as SVG and \"Normalize\" thickness on, which writes each "
                                 "stroke as its line");
  std::vector<Drawn> out;
  for (const auto& s : doc.shapes) {
    const std::string origin = path + ":" + std::to_string(s.line) + " " + s.element();
    if (s.subpaths.empty()) {
      warnings.push_back(origin + ": empty shape ignored");
      continue;
    }
    // A rectangle that is the page (Figma exports a frame's fill so) is its background.
    if (s.tag == "rect" && doc.width > 0 && doc.height > 0) {
      Vec2 lo(s.subpaths[0].points[0]), hi(lo);
      for (const auto& q : s.subpaths[0].points) lo = glm::min(lo, q), hi = glm::max(hi, q);
      const double tol = 1e-6 * std::max(doc.width, doc.height);
      if (glm::length(lo - Vec2(doc.x, doc.y)) <= tol && glm::length(hi - Vec2(doc.x + doc.width, doc.y + doc.height)) <= tol) {
        warnings.push_back(origin + ": covers the whole page; taken for its background, not an outline");
        continue;
      }
    }
    // Shapes joined into one path (Inkscape's Path > Combine): each an outline of its own,
    // identified from the layout (heavy.svg so combined had lost fifteen of its sixteen parts,
    // "only the largest is used").
    if (std::vector<Drawn> apart = combined_outlines(s.subpaths, origin, "as Inkscape's Path > Combine joins shapes",
                                                     s.id.empty() ? "path" : s.id, warnings);
        !apart.empty()) {
      std::move(apart.begin(), apart.end(), std::back_inserter(out));
      continue;
    }
    const Polyline& best = outline_subpath(s.subpaths);
    if (s.subpaths.size() > 1)
      warnings.push_back(origin + ": has " + std::to_string(s.subpaths.size()) + " subpaths; only the largest is used");
    Drawn d;
    d.points = best.points;
    d.closed = best.closed;
    d.labels = {s.data_part, s.label, illustrator_name(s.id)};
    if (s.group) d.labels.insert(d.labels.end(), {s.group->data_part, s.group->label, illustrator_name(s.group->id)});
    d.id = s.id.empty() && s.group ? s.group->id : s.id;  // no id of its own: its lone group's
    d.origin = origin;
    out.push_back(std::move(d));
  }
  if (out.empty() && !doc.hidden.empty()) {
    std::string which = doc.hidden[0].element;
    if (doc.hidden.size() > 1) which += " and " + std::to_string(doc.hidden.size() - 1) + " more";
    throw std::runtime_error(path + ": nothing in the SVG is drawn: " + which + (doc.hidden.size() > 1 ? " are" : " is") + " hidden (" +
                             doc.hidden[0].why + "; in Inkscape or Illustrator, a layer or object turned off): show it and save again");
  }
  if (out.empty() && !doc.pictures.empty())
    throw std::runtime_error(path + ": the SVG has no shapes, only a picture (" + doc.pictures[0] +
                             "): draw the outlines over it (Inkscape's Path > Trace Bitmap traces one), or load the picture itself as the "
                             "sketch");
  if (out.empty()) throw std::runtime_error(path + ": the SVG has no shapes (path, polygon, polyline, rect, circle or ellipse)");
  for (const auto& h : doc.hidden) warnings.push_back(path + ": " + h.element + " is hidden (" + h.why + "), so its shapes are not read");
  for (const auto& r : doc.unread_rules)
    warnings.push_back(path + ":" + std::to_string(r.line) + ": the <style> rule `" + r.selector +
                       "` sets display or visibility, but scaffold reads only selectors of tags, .classes and #ids, so what it hides is read as drawn");
  return out;
}

}  // namespace scaffold::sketch
