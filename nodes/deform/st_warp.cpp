// scaffold — deformation library. SPDX-License-Identifier: MIT
#include "nodes/deform/st_warp.h"

#include <algorithm>
#include <array>
#include <cmath>
#include <limits>
#include <map>
#include <queue>
#include <span>
#include <stdexcept>

#include <Eigen/Dense>

#include "graph/diagnostics.h"
#include "nodes/deform/props.h"
#include "nodes/geometry/hull.h"
#include "nodes/mesh/surface.h"
#include "nodes/shape/st_space.h"

namespace scaffold::deform {
namespace {
using shape::Cage;
using shape::ShapeVector;
using shape::Vec2;

using shape::wrap8;

double smoothstep(double x) {
  x = std::clamp(x, 0.0, 1.0);
  return x * x * (3 - 2 * x);
}

// A zone's t range midpoint (the first range's).
double mid_t(const TRange& r) { return wrap8(r.lo <= r.hi ? (r.lo + r.hi) / 2 : (r.lo + r.hi + 8) / 2); }

// How much a zone holds a point: 1 well inside, 0 outside, feathered over `feather` at its borders.
double membership(const Zone& z, double s, double t, double feather) {
  double dt = -1e30;
  for (const auto& r : z.t) dt = std::max(dt, r.depth(t));
  // An extended zone holds what lies outside the cage (s > 1); a zone, its band of s.
  const double ds = z.extended ? s - 1 : std::min(s - z.s_lo, z.s_hi - s);
  const double d = std::min(dt, ds);
  if (feather <= 0) return d >= 0 ? 1 : 0;
  return smoothstep((d + feather) / (2 * feather));
}

// For every vertex, the other parts within `border` of it and how far (geodesic over the edges,
// vertices at one position welded, in units of the mesh's height): one Dijkstra per part from all
// its vertices, stopped at `border`.
std::vector<std::vector<std::pair<int, double>>> border_distances(const Mesh& mesh, const Parts& parts, double border) {
  std::vector<std::vector<std::pair<int, double>>> out(mesh.vertex_count());
  if (border <= 0) return out;
  const Surface s = make_surface(mesh);
  const size_t N = s.pos.size(), P = parts.names.size();
  std::vector<int> label(N, -1);
  for (size_t v = 0; v < mesh.vertex_count(); ++v)
    if (label[s.weld[v]] < 0) label[s.weld[v]] = parts.labels[v];
  std::vector<double> dist(N, std::numeric_limits<double>::infinity());
  std::vector<int> touched;
  std::vector<std::vector<std::pair<int, double>>> near(N);
  for (size_t q = 0; q < P; ++q) {
    using Item = std::pair<double, int>;
    std::priority_queue<Item, std::vector<Item>, std::greater<>> queue;
    for (size_t w = 0; w < N; ++w)
      if (label[w] == static_cast<int>(q)) dist[w] = 0, queue.emplace(0.0, static_cast<int>(w)), touched.push_back(static_cast<int>(w));
    while (!queue.empty()) {
      const auto [d, w] = queue.top();
      queue.pop();
      if (d > dist[w]) continue;
      if (label[w] != static_cast<int>(q)) near[w].emplace_back(static_cast<int>(q), d);
      for (int k = s.first[w]; k < s.first[w + 1]; ++k) {
        const double nd = d + s.length[k];
        if (nd < border && nd < dist[s.adj[k]]) {
          if (!std::isfinite(dist[s.adj[k]])) touched.push_back(s.adj[k]);
          dist[s.adj[k]] = nd, queue.emplace(nd, s.adj[k]);
        }
      }
    }
    for (int w : touched) dist[w] = std::numeric_limits<double>::infinity();
    touched.clear();
  }
  for (size_t v = 0; v < mesh.vertex_count(); ++v) out[v] = near[s.weld[v]];
  return out;
}

// The neighbour's share in a vertex's map through one influence (Eqn 3's weights, 1 / s), its
// zone pull scaled by `fade`.
double neighbour_share(const Binding::Influence& in, double fade) {
  if (in.other < 0 || in.pull <= 0) return 0;
  const double w1 = 1.0 / std::max<double>(in.s, 1e-9), w2 = fade * in.pull / std::max<double>(in.s2, 1e-9);
  return w2 / (w1 + w2);
}

// How far along each of `dirs` from `c` (in lengths of the direction) a closed outline reaches:
// where a ray crosses it more than once, the farthest crossing; -1 where it misses. Each edge is
// met only by the rays within its angle from the centre (the rays sorted by angle), so this is
// cheap enough for every sketch edit.
std::vector<double> ray_reach(Vec2 c, const std::vector<Vec2>& dirs, std::span<const Vec2> outline) {
  // Directions compared by their place around a square (DrawnBound::around: monotonic in the
  // angle, period 4), which needs no trigonometry.
  const size_t R = dirs.size();
  std::vector<std::pair<double, int>> by_angle(R);
  for (size_t k = 0; k < R; ++k) by_angle[k] = {DrawnBound::around(dirs[k]), static_cast<int>(k)};
  // The rays come in order around the centre, one way or the other, from some start: then the
  // order is a turn of the list, found in one pass (a sort of every part's rays at every sketch
  // edit was a twentieth of the warp's time); any other order is sorted.
  if (R > 1 && by_angle[1].first < by_angle[0].first) std::reverse(by_angle.begin(), by_angle.end());
  const auto descent = std::is_sorted_until(by_angle.begin(), by_angle.end());
  if (descent != by_angle.end() && std::is_sorted(descent, by_angle.end()) && by_angle.back() < by_angle.front())
    std::rotate(by_angle.begin(), descent, by_angle.end());
  if (!std::is_sorted(by_angle.begin(), by_angle.end())) std::sort(by_angle.begin(), by_angle.end());
  std::vector<double> best(R, -1);
  // An outline's edges come mostly in order around the centre too, so each edge's first ray is
  // searched for outward from the last edge's (the same ray a binary search of all would find;
  // searching all for every edge was most of this function's time).
  size_t hint = 0;
  auto first_at_least = [&](double lo) {
    const std::pair key{lo, -1};
    size_t below = hint, above = hint;  // by_angle[below] < key <= by_angle[above], once found
    if (hint < R && by_angle[hint] < key) {
      for (size_t step = 1; above < R && by_angle[above] < key; step *= 2) below = above, above = std::min(R, above + step);
      return static_cast<size_t>(std::lower_bound(by_angle.begin() + below, by_angle.begin() + above, key) - by_angle.begin());
    }
    for (size_t step = 1; below > 0 && !(by_angle[below - 1] < key); step *= 2) above = below, below = below > step ? below - step : 0;
    return static_cast<size_t>(std::lower_bound(by_angle.begin() + below, by_angle.begin() + above, key) - by_angle.begin());
  };
  for (size_t i = 0; i < outline.size(); ++i) {
    const Vec2 a = outline[i], e = outline[(i + 1) % outline.size()] - a, w = a - c;
    // The edge's span of directions, signed: std::remainder(d, 4) for d in [-4, 4], which is d less
    // or plus 4 beyond 2 (exact, as both are within a factor of two of 4); libm's remainder took
    // a third of this function's time.
    double lo = DrawnBound::around(w);
    const double d = DrawnBound::around(w + e) - lo;
    double span = d > 2 ? d - 4 : d < -2 ? d + 4 : d;
    if (span < 0) lo += span, span = -span;
    lo = lo - 1e-9, span += 2e-9;
    if (lo < 0) lo += 4;
    const size_t first = hint = first_at_least(lo);
    for (size_t n = 0; n < R; ++n) {
      const auto& [angle, k] = by_angle[(first + n) % R];
      double off = angle - lo;
      if (off < 0) off += 4;
      if (off > span) break;
      const Vec2 d = dirs[k];
      const double den = d.x * e.y - d.y * e.x;
      if (std::abs(den) < 1e-300) continue;
      const double lambda = (w.x * e.y - w.y * e.x) / den, mu = (w.x * d.y - w.y * d.x) / den;
      if (mu >= -1e-9 && mu <= 1 + 1e-9 && lambda > 0) best[k] = std::max(best[k], lambda);
    }
  }
  return best;
}

// How far a part's outline reaches along each ray from its cage's centre, over how far the cage
// does, at `kRays` steps of t: dividing a vertex's s by it measures s against the outline, and
// multiplying by a drawn outline's lands the part's outline on the drawn one.
constexpr int kRays = 512;
std::vector<float> outline_reach(const Cage& cage, std::span<const Vec2> outline) {
  std::vector<float> out(kRays, 1.0f);
  if (outline.size() < 3) return out;
  std::vector<Vec2> dirs(kRays);
  for (int k = 0; k < kRays; ++k) dirs[k] = cage.from_st({1, 8.0 * k / kRays}) - cage.vector().center;
  const std::vector<double> best = ray_reach(cage.vector().center, dirs, outline);
  for (int k = 0; k < kRays; ++k)
    if (best[k] > 0) out[k] = static_cast<float>(best[k]);
  return out;
}

// A drawn outline as its distance from a centre by direction, for the fold repair's bound.
DrawnBound drawn_bound(Vec2 c, std::span<const Vec2> outline) {
  DrawnBound d;
  d.centre = c;
  static const std::vector<Vec2> dirs = [] {  // the same for every drawing
    std::vector<Vec2> d(DrawnBound::kAngles);
    for (int k = 0; k < DrawnBound::kAngles; ++k) d[k] = glm::normalize(DrawnBound::direction(4.0 * k / DrawnBound::kAngles));
    return d;
  }();
  const std::vector<double> best = ray_reach(c, dirs, outline);
  d.radius.resize(DrawnBound::kAngles);
  for (int k = 0; k < DrawnBound::kAngles; ++k) d.radius[k] = static_cast<float>(best[k] > 0 ? best[k] : 0);
  d.inner = *std::min_element(d.radius.begin(), d.radius.end());
  return d;
}

// Inline, x's floor taken as its integer part (x >= 0), and the ray and the next chosen by
// selects, not divisions (x is under kRays but for rounding): this runs per vertex per sketch edit.
inline double reach_at(const std::vector<float>& reach, double t) {
  if (reach.empty()) return 1;
  const double x = wrap8(t) / 8 * kRays;
  const int whole = static_cast<int>(x);
  const int i = whole < kRays ? whole : whole - kRays, next = i + 1 < kRays ? i + 1 : 0;
  const double f = x - whole;
  return (1 - f) * reach[i] + f * reach[next];
}

void write_topology(graph::Writer& w, const FoldTopology& f) {
  w.vec(f.weld), w.vec(f.vertex_of), w.vec(f.at_first), w.vec(f.at);
  w.vec(f.tri_first), w.vec(f.tri_of), w.vec(f.nb_first), w.vec(f.nb), w.vec(f.rest_normal);
}

// Whether a binding's coarse copy (folds.h) is one for this mesh; whether it is whole was checked
// when it was made or read back.
bool coarse_fits(const CoarseCopy& c, size_t vertices, size_t welded) {
  if (c.empty() || c.host.size() != welded) return false;
  for (uint32_t v : c.vertex)
    if (v >= vertices) return false;
  return true;
}

FoldTopology read_topology(graph::Reader& r) {
  FoldTopology f;
  f.weld = r.vec<int>(), f.vertex_of = r.vec<int>(), f.at_first = r.vec<uint32_t>(), f.at = r.vec<uint32_t>();
  f.tri_first = r.vec<uint32_t>(), f.tri_of = r.vec<uint32_t>(), f.nb_first = r.vec<int>(), f.nb = r.vec<int>(), f.rest_normal = r.vec<glm::vec3>();
  return f;
}

// A part's midline in depth, for depth = "follow": the line through the middles of its vertices'
// z (halfway between the 5th and 95th percentiles) in slices along the part's source axis, fitted
// by least squares, each slice weighed by its vertices. The part's depth scale scales z about it,
// so a forearm that reaches forward from the elbow, as human.zae's A-pose does, gets thicker or
// thinner from the side and still reaches as far: scaled about the part's centre, its wrist would
// move forward or back with the scale. (A midline through each slice's own middle, not a line,
// followed the slices' noise: on human.zae's posed sketch the mean change of dihedral angle
// across part borders rose by 1.3 degrees over the part's centre's; the line's, by 0.2.)
class Midline {
 public:
  Midline(const ShapeVector& axis, const std::vector<glm::vec3>& points) : axis_(axis) {
    constexpr int kSlices = 12;
    std::array<std::vector<float>, kSlices> slices;
    lo_ = hi_ = points.empty() ? 0 : points.front().z;
    for (const glm::vec3& q : points) {
      slices[std::clamp(static_cast<int>(along({q.x, q.y}) * kSlices), 0, kSlices - 1)].push_back(q.z);
      lo_ = std::min<double>(lo_, q.z), hi_ = std::max<double>(hi_, q.z);
    }
    Eigen::Matrix2d normal = Eigen::Matrix2d::Zero();
    Eigen::Vector2d rhs = Eigen::Vector2d::Zero();
    for (int k = 0; k < kSlices; ++k) {
      auto& z = slices[k];
      if (z.size() < 4) continue;  // too few to say where the slice's middle is
      std::sort(z.begin(), z.end());
      const Eigen::Vector2d row(1, (k + 0.5) / kSlices);
      const double w = static_cast<double>(z.size());
      normal += w * row * row.transpose();
      rhs += w * row * 0.5 * (z[z.size() * 5 / 100] + z[z.size() * 95 / 100]);
    }
    line_ = Eigen::Vector2d(0.5 * (lo_ + hi_), 0);
    if (std::abs(normal.determinant()) > 1e-12 * normal(0, 0) * normal(0, 0)) line_ = normal.ldlt().solve(rhs);
    else if (normal(0, 0) > 0) line_ = Eigen::Vector2d(rhs(0) / normal(0, 0), 0);  // one slice: level
    std::vector<double> across;
    for (const glm::vec3& q : points) across.push_back(q.z - at(along({q.x, q.y})));
    std::sort(across.begin(), across.end());
    if (!across.empty()) depth_ = across[across.size() * 95 / 100] - across[across.size() * 5 / 100];
  }
  // z's offset from the midline where (x, y) lies along the part (beyond its ends, the midline
  // stays level). Beyond the part's own depth, a neighbour's vertex has the offset of the part's
  // furthest vertex on its side, so that the part's scale moves it no further than that vertex: a
  // calf behind a long boot's foot, which the foot's ankle zone pulls, is not thrown back by the
  // foot's scale times the distance.
  double offset(Vec2 xy, double z) const { return std::clamp(z, lo_, hi_) - at(along(xy)); }
  // The part's depth across its midline (between the 5th and 95th percentiles): its girth in z,
  // however far it reaches forward or back along its length.
  double depth() const { return depth_; }

 private:
  double along(Vec2 xy) const { return axis_.to_unit(xy).y + 0.5; }  // 0..1 along the part
  double at(double u) const { return line_(0) + line_(1) * std::clamp(u, 0.0, 1.0); }
  ShapeVector axis_;
  Eigen::Vector2d line_;  // the midline's z at 0 along the part, and its rise to 1
  double lo_ = 0, hi_ = 0, depth_ = 0;
};

}  // namespace

const bool kRegistered = graph::register_value_type_of<Binding>("StWarp's per-vertex binding to the source cages (cached between sketch edits)");

void Binding::serialize(graph::Writer& w) const {
  w.vec(first);
  w.vec(influences);
  w.strings(parts);
  w.vec(source);
  w.vec(source_turn);
  w.vec(depth_is_girth);
  w.vec(labels);
  write_topology(w, folds);
  w.vec(outline);
  w.vec(coarse.rest.positions), w.vec(coarse.rest.triangles), w.vec(coarse.vertex), w.vec(coarse.labels);
  write_topology(w, coarse.topology);
  w.vec(coarse.outline), w.vec(coarse.host), w.vec(coarse.bary);
  write_props(w, props, prop_of);
  w.strings(unfit);
}

std::shared_ptr<const Binding> Binding::deserialize(graph::Reader& r) {
  auto b = std::make_shared<Binding>();
  b->first = r.vec<uint32_t>();
  b->influences = r.vec<Influence>();
  b->parts = r.strings();
  b->source = r.vec<ShapeVector>();
  b->source_turn = r.vec<int>();
  b->depth_is_girth = r.vec<uint8_t>();
  b->labels = r.vec<uint16_t>();
  b->folds = read_topology(r);
  b->outline = r.vec<uint8_t>();
  b->coarse.rest.positions = r.vec<glm::vec3>(), b->coarse.rest.triangles = r.vec<glm::uvec3>();
  b->coarse.vertex = r.vec<uint32_t>(), b->coarse.labels = r.vec<uint16_t>();
  b->coarse.topology = read_topology(r);
  b->coarse.outline = r.vec<uint8_t>(), b->coarse.host = r.vec<int>(), b->coarse.bary = r.vec<glm::vec3>();
  read_props(r, b->parts.size(), b->labels.size(), b->props, b->prop_of);
  b->unfit = r.strings();
  for (const auto& in : b->influences)
    if (in.part >= b->parts.size() || in.other >= static_cast<int>(b->parts.size()))
      throw graph::CorruptData("StWarpBinding: an influence names a part it does not have");
  if (!b->coarse.empty()) {
    if (!b->coarse.consistent(b->folds.vertex_of.size())) throw graph::CorruptData("StWarpBinding: its coarse copy is not whole");
    b->coarse.index();
  }
  return b;
}

glm::dvec2 source_point(const Binding& binding, size_t part, double s, double t) {
  return Cage(binding.source.at(part), false).from_st({s, wrap8(t + binding.source_turn.at(part))});
}

int anatomical_turn(const std::string& part, const shape::ShapeVectors& vectors, const Zones& zones) {
  const ShapeVector* v = vectors.find(part);
  if (!v) return 0;
  const Cage cage(*v, false);
  int agree = 0, disagree = 0;
  for (const auto& z : zones.zones) {
    if (z.part != part || z.extended || z.t.empty()) continue;
    const ShapeVector* n = vectors.find(z.other);
    if (!n) continue;
    const double t = mid_t(z.t[0]);
    const double near_side = glm::length(cage.from_st({1, t}) - n->center);
    const double far_side = glm::length(cage.from_st({1, wrap8(t + 4)}) - n->center);
    if (near_side < far_side) ++agree;
    else if (far_side < near_side) ++disagree;
  }
  return disagree > agree ? 4 : 0;
}

Binding bind_st_warp(const Mesh& mesh, const Parts& parts, const shape::ShapeVectors& source, const Zones& zones,
                     const WarpOptions& opt) {
  if (parts.labels.size() != mesh.vertex_count()) throw std::runtime_error("parts do not fit the mesh");
  Binding b;
  b.parts = parts.names;
  const size_t P = parts.names.size();
  std::map<std::string, int> index;
  for (size_t p = 0; p < P; ++p) index[parts.names[p]] = static_cast<int>(p);
  for (const auto& z : zones.zones)
    for (const std::string* n : {&z.part, &z.other})
      if (!index.count(*n))
        throw std::runtime_error(zones.path + ":" + std::to_string(z.line) + ": zone '" + z.name + "' names part '" + *n +
                                 "', which the mesh's parts do not have");
  std::vector<Cage> cages;
  for (size_t p = 0; p < P; ++p) {
    const ShapeVector* v = source.find(parts.names[p]);
    if (!v) throw std::runtime_error(shape::missing_part_message(parts.names[p], "source vector", source.names(), parts.names));
    b.source.push_back(*v);
    cages.emplace_back(*v);
    b.source_turn.push_back(anatomical_turn(parts.names[p], source, zones));
  }
  std::vector<Midline> midlines;
  {
    // A part's depth across its midline is a length, not a girth, where it is half as much again
    // as the part's breadth in the front view: a foot pointing at the viewer. (Its depth measured
    // straight along z made human.zae's forearms, which reach forward, lengths too, and an arm
    // drawn fat was fat from the front only.)
    std::vector<std::vector<glm::vec3>> at(P);
    for (size_t v = 0; v < mesh.vertex_count(); ++v)
      if (!parts.on_prop(v)) at[parts.labels[v]].push_back(mesh.positions[v]);
    for (size_t p = 0; p < P; ++p) {
      midlines.emplace_back(b.source[p], at[p]);
      b.depth_is_girth.push_back(midlines[p].depth() <= 1.5 * b.source[p].width ? 1 : 0);
    }
  }
  b.labels = parts.labels;
  b.props = parts.props, b.prop_of = parts.prop_of;
  const Surface surface = opt.unfold != Unfold::None ? make_surface(mesh) : Surface{};
  if (opt.unfold != Unfold::None) b.folds = fold_topology(mesh, surface);
  // Each part's front outline, the convex hull of its vertices' XY: what s is measured against,
  // and the vertices the fold repair holds.
  std::vector<std::vector<glm::dvec2>> hulls(P);
  if (opt.s_from_outline || opt.unfold == Unfold::Outline) {
    std::vector<std::vector<glm::dvec2>> xy(P);
    for (size_t v = 0; v < mesh.vertex_count(); ++v)
      if (!parts.on_prop(v)) xy[parts.labels[v]].emplace_back(mesh.positions[v].x, mesh.positions[v].y);
    for (size_t p = 0; p < P; ++p) hulls[p] = geometry::convex_hull(xy[p]);
  }
  if (opt.unfold == Unfold::Outline) b.outline = outline_vertices(mesh, parts.labels, b.folds, hulls);
  if (const size_t W = b.folds.vertex_of.size(); opt.unfold != Unfold::None && W >= opt.coarse_from)
    b.coarse = coarse_copy(mesh, surface, parts.labels, b.folds, b.outline, std::min(opt.coarse_vertices, W / 3));
  std::vector<std::vector<float>> reach(P);
  if (opt.s_from_outline)
    for (size_t p = 0; p < P; ++p)
      if (hulls[p].size() >= 3) reach[p] = outline_reach(cages[p], hulls[p]);
  // The source vectors are the mesh's own, fitted to these outlines: each outline lies about on
  // its vector's (on Debian's meshes a tenth of the directions reach under 0.7 of it at worst, a
  // tenth over 1.15). A sketch's vectors given as the source miss them by far, and the warp
  // then pulls every part out of shape (the heavy sketch's as source on human.zae: the upper
  // arms reaching 0.08, the shins 2.9, the hands' centres outside them).
  for (size_t p = 0; p < P; ++p) {
    if (hulls[p].size() < 3) continue;
    std::vector<Vec2> rays(kRays);
    for (int k = 0; k < kRays; ++k) rays[k] = cages[p].from_st({1, 8.0 * k / kRays}) - cages[p].vector().center;
    std::vector<double> r = ray_reach(cages[p].vector().center, rays, hulls[p]);
    const bool outside = std::any_of(r.begin(), r.end(), [](double x) { return !(x > 0); });
    std::sort(r.begin(), r.end());
    const double low = r[r.size() / 10], high = r[r.size() * 9 / 10];
    if (outside) b.unfit.push_back(b.parts[p] + " (its vector's centre outside its outline)");
    else if (low < 0.5 || high > 1.5)
      b.unfit.push_back(b.parts[p] + " (its outline reaching " + graph::brief_number(low) + " to " + graph::brief_number(high) + " of its vector's)");
  }
  std::vector<std::vector<const Zone*>> zones_of(P);
  for (const auto& z : zones.zones) zones_of[index[z.part]].push_back(&z);

  // Each vertex's shares: its own part's, and within `border` (geodesic, over the welded surface)
  // of another part, that part's, 1/2 at the border itself falling smoothly to 0 at `border`.
  const std::vector<std::vector<std::pair<int, double>>> near = border_distances(mesh, parts, opt.border);
  b.first.assign(1, 0);
  b.first.reserve(mesh.vertex_count() + 1);
  b.influences.reserve(mesh.vertex_count() * 2);
  for (size_t v = 0; v < mesh.vertex_count(); ++v) {
    if (parts.on_prop(v)) {  // placed rigidly after the mapping
      b.first.push_back(static_cast<uint32_t>(b.influences.size()));
      continue;
    }
    const Vec2 p(mesh.positions[v].x, mesh.positions[v].y);
    const size_t begin = b.influences.size();
    std::vector<std::pair<int, double>> shares{{parts.labels[v], 1.0}};
    for (const auto& [q, d] : near[v]) {
      const double w = 0.5 * (1 - smoothstep(d / opt.border));
      shares.emplace_back(q, w);
      shares[0].second -= w;
    }
    if (shares[0].second < 0) shares[0].second = 0;  // where three parts meet
    double total = 0;
    for (const auto& sh : shares) total += sh.second;
    for (const auto& [q, w] : shares) {
      if (w <= 0) continue;
      Binding::Influence in;
      in.part = static_cast<uint16_t>(q);
      in.weight = static_cast<float>(w / total);
      // The part's cage, inside or outside it. (Taking the nearest cage by s for a vertex outside
      // every cage, as the thesis does, measured worse on human.zae and the heavy sketch: mean
      // part IoU 0.816 against 0.841, 758 flipped triangles against 728.) With s measured against
      // the part's outline, every vertex of the part is inside.
      shape::St st = cages[q].to_st(p);
      in.reach = static_cast<float>(reach_at(reach[q], st.t));
      st.s /= in.reach;
      in.s = static_cast<float>(st.s);
      in.t = static_cast<float>(wrap8(st.t - b.source_turn[q]));
      in.dz = static_cast<float>(midlines[q].offset(p, mesh.positions[v].z));
      // Inside the cage, the zones; outside it, the extended zones (paper 6.2). Zones of one cage
      // do not overlap, so the strongest one is the only one away from its borders.
      const bool outside = st.s > 1;
      double best = 0;
      const Zone* zone = nullptr;
      for (const Zone* z : zones_of[q]) {
        if (z->extended != outside && opt.feather <= 0) continue;
        const double m = membership(*z, st.s, in.t, opt.feather);
        if (m > best) best = m, zone = z;
      }
      if (zone) {
        in.other = static_cast<int16_t>(index[zone->other]);
        in.pull = static_cast<float>(best);
        shape::St st2 = cages[in.other].to_st(p);
        in.reach2 = static_cast<float>(reach_at(reach[in.other], st2.t));
        st2.s /= in.reach2;
        in.s2 = static_cast<float>(st2.s);
        in.t2 = static_cast<float>(wrap8(st2.t - b.source_turn[in.other]));
        in.dz2 = static_cast<float>(midlines[in.other].offset(p, mesh.positions[v].z));
      }
      b.influences.push_back(in);
    }
    (void)begin;
    b.first.push_back(static_cast<uint32_t>(b.influences.size()));
  }
  return b;
}

std::vector<glm::vec3> apply_st_warp(const Mesh& mesh, const Binding& b, const shape::ShapeVectors& target, const Zones& zones,
                                     const WarpOptions& opt, const shape::Outlines* outlines) {
  const size_t P = b.parts.size();
  if (b.first.size() != mesh.vertex_count() + 1 || b.first.back() != b.influences.size() || b.source.size() != P ||
      b.source_turn.size() != P || b.depth_is_girth.size() != P || b.labels.size() != mesh.vertex_count())
    throw std::runtime_error("the warp's binding does not fit the mesh");
  // Each influence's parts are in range: bind_st_warp makes them so, and deserialize checks a
  // binding read back (a pass over them here was a fifteenth of the mapping's time).
  std::vector<Cage> cages;
  std::vector<int> turn(P);
  std::vector<double> ratio(P), part_turn(P);
  for (size_t p = 0; p < P; ++p) {
    const ShapeVector* v = target.find(b.parts[p]);
    if (!v) throw std::runtime_error(shape::missing_part_message(b.parts[p], "target vector", target.names(), b.parts));
    cages.emplace_back(*v, false);
    turn[p] = anatomical_turn(b.parts[p], target, zones);
    ratio[p] = opt.follow_depth && b.depth_is_girth[p] ? v->width / b.source[p].width : 1.0;
    // The part's turn from source to target, in its anatomical frame.
    part_turn[p] = std::remainder(v->rotation + M_PI * turn[p] / 4 - (b.source[p].rotation + M_PI * b.source_turn[p] / 4), 2 * M_PI);
  }
  // Where the part's drawn outline is known, its own outline lands on it; elsewhere the part keeps
  // its outline's difference from its vector.
  std::vector<std::vector<float>> reach(P);
  std::vector<DrawnBound> bounds(P);  // for the fold repair: a part's drawn outline, where known
  if (outlines && opt.s_from_outline) {
    if (outlines->space != "mesh")
      throw std::runtime_error("the outlines are in " + outlines->space + ", not mesh space: fit the sketch onto the mesh (LoadSketch fit)");
    for (size_t p = 0; p < P; ++p)
      if (const shape::Outline* o = outlines->find(b.parts[p])) {
        reach[p] = outline_reach(cages[p], o->points);
        if (opt.unfold != Unfold::None) bounds[p] = drawn_bound(cages[p].vector().center, o->points);
      }
  }
  // How much a zone's neighbour that turned further than the part pulls (turn_fade).
  std::vector<double> fade(P * P, 1.0);
  if (opt.turn_fade > 0)
    for (size_t p = 0; p < P; ++p)
      for (size_t q = 0; q < P; ++q)
        fade[p * P + q] = std::pow(std::cos(0.5 * std::remainder(part_turn[q] - part_turn[p], 2 * M_PI)), opt.turn_fade);
  std::vector<glm::vec3> out(mesh.vertex_count());
  for (size_t v = 0; v < mesh.vertex_count(); ++v) {
    const glm::vec3 src = mesh.positions[v];
    glm::dvec3 sum(0);
    for (uint32_t i = b.first[v]; i < b.first[v + 1]; ++i) {
      const Binding::Influence& in = b.influences[i];
      // The part's cage maps the vertex by its {s,t} into its target cage...
      const double t1 = wrap8(in.t + turn[in.part]);
      const Vec2 p1 = cages[in.part].from_st({in.s * (reach[in.part].empty() ? in.reach : reach_at(reach[in.part], t1)), t1});
      const double z1 = src.z + (ratio[in.part] - 1) * in.dz;
      glm::dvec3 q(p1.x, p1.y, z1);
      if (in.other >= 0 && in.pull > 0) {
        // ...and the neighbour its zone names, blended by Eqn 3: weights 1 / s (a cage's pull
        // fades with distance from its centre).
        const double t2 = wrap8(in.t2 + turn[in.other]);
        const Vec2 p2 = cages[in.other].from_st({in.s2 * (reach[in.other].empty() ? in.reach2 : reach_at(reach[in.other], t2)), t2});
        const double z2 = src.z + (ratio[in.other] - 1) * in.dz2;
        const double k = neighbour_share(in, fade[in.part * P + in.other]);
        q = (1 - k) * q + k * glm::dvec3(p2.x, p2.y, z2);
      }
      sum += double(in.weight) * q;
    }
    out[v] = glm::vec3(sum);
  }
  place_props(mesh, b.labels, b.prop_of, b.props, out);  // before the repair, which then finds them whole
  if (opt.unfold != Unfold::None && b.folds.weld.size() == mesh.vertex_count() && b.folds.tri_first.size() == b.folds.vertex_of.size() + 1 &&
      b.folds.tri_of.size() == 3 * mesh.triangles.size())
    relax_folds(mesh, b.labels, P, b.folds, b.outline, bounds, out, opt.unfold, [&](uint32_t v, std::vector<std::pair<uint16_t, float>>& shares) {
      // The vertex's parts as its warp blended them: each influence's own part and its zone's
      // neighbour, by Eqn 3's weights.
      for (uint32_t i = b.first[v]; i < b.first[v + 1]; ++i) {
        const Binding::Influence& in = b.influences[i];
        const double k = in.other >= 0 ? neighbour_share(in, fade[in.part * P + in.other]) : 0;
        shares.emplace_back(in.part, static_cast<float>(in.weight * (1 - k)));
        if (k > 0) shares.emplace_back(static_cast<uint16_t>(in.other), static_cast<float>(in.weight * k));
      }
    }, coarse_fits(b.coarse, mesh.vertex_count(), b.folds.vertex_of.size()) ? &b.coarse : nullptr);
  place_props(mesh, b.labels, b.prop_of, b.props, out);  // after it, with their grips where it left them
  return out;
}

}  // namespace scaffold::deform
