// scaffold — shape library. SPDX-License-Identifier: MIT
// Shape-vector fitting, paper 3.2, with two additions the paper needs in practice: the box and
// the slice widths are measured on the outline itself (the angular resampling only serves the
// axis, where it removes the bias of uneven point spacing), and a shape with no dominant
// direction (a square, a circle) takes its axis from its minimum-area box instead of from a
// variance that has no maximum.
#include "nodes/shape/fit.h"

#include "nodes/geometry/hull.h"

#include <algorithm>
#include <cmath>
#include <map>
#include <memory>
#include <mutex>
#include <stdexcept>

namespace scaffold::shape {
namespace {

constexpr int kRays = 360;  // angular resampling, 1 degree apart
// Below this ratio of the two variances a shape has a dominant direction; above it (a square,
// a circle, a shape about as wide as long) the variance axis is noise. For an outline w x h,
// the ratio is about (w/h)^2: 0.8 means within about 10% of square.
constexpr double kIsotropic = 0.8;

double cross(Vec2 a, Vec2 b) { return a.x * b.y - a.y * b.x; }

// Slice widths of a closed polygon (in the unit frame) at y = -0.5 + (k + 0.5) / slices.
void slice_widths(std::span<const Vec2> p, int slices, float* out) {
  std::vector<double> lo(slices, 1e300), hi(slices, -1e300);
  const size_t n = p.size();
  for (size_t i = 0; i < n; ++i) {
    const Vec2 a = p[i], b = p[(i + 1) % n];
    const double ylo = std::min(a.y, b.y), yhi = std::max(a.y, b.y);
    if (yhi - ylo < 1e-300) continue;
    // Slices whose line crosses this edge.
    int k0 = static_cast<int>(std::ceil((ylo + 0.5) * slices - 0.5));
    int k1 = static_cast<int>(std::floor((yhi + 0.5) * slices - 0.5));
    k0 = std::max(k0, 0);
    k1 = std::min(k1, slices - 1);
    for (int k = k0; k <= k1; ++k) {
      const double y = -0.5 + (k + 0.5) / slices;
      const double x = a.x + (y - a.y) / (b.y - a.y) * (b.x - a.x);
      lo[k] = std::min(lo[k], x);
      hi[k] = std::max(hi[k], x);
    }
  }
  for (int k = 0; k < slices; ++k) out[k] = hi[k] >= lo[k] ? static_cast<float>(hi[k] - lo[k]) : 0.f;
}

// Every weight combination on the simplex grid, with its template's slice widths. Built once per
// (step, slices) and shared: the templates do not depend on the outline being fitted.
struct Templates {
  std::vector<Weights> weights;
  std::vector<float> widths;  // weights.size() x slices
};

const Templates& templates(int n, int slices) {
  static std::mutex mu;
  static std::map<std::pair<int, int>, std::unique_ptr<Templates>> cache;
  std::lock_guard lock(mu);
  auto& slot = cache[{n, slices}];
  if (slot) return *slot;
  auto t = std::make_unique<Templates>();
  std::vector<Vec2> poly;
  for (int i = 0; i <= n; ++i)
    for (int j = 0; i + j <= n; ++j) {
      const Weights w{double(i) / n, double(j) / n, double(n - i - j) / n};
      const Outline8 o = blend(w);
      poly.clear();
      for (const auto& b : o)
        for (int k = 0; k < 32; ++k) poly.push_back(b.at(k / 32.0));
      t->weights.push_back(w);
      t->widths.resize(t->weights.size() * slices);
      slice_widths(poly, slices, &t->widths[(t->weights.size() - 1) * slices]);
    }
  slot = std::move(t);
  return *slot;
}

}  // namespace

Vec2 polygon_centroid(std::span<const Vec2> p) {
  double a = 0;
  Vec2 c{0, 0};
  for (size_t i = 0; i < p.size(); ++i) {
    const Vec2 u = p[i], v = p[(i + 1) % p.size()];
    const double k = cross(u, v);
    a += k;
    c += (u + v) * k;
  }
  if (std::abs(a) < 1e-300) {
    Vec2 m{0, 0};
    for (const auto& q : p) m += q;
    return m / double(p.size());
  }
  return c / (3 * a);
}

namespace {

// The outline resampled at kRays fixed angles about `c`: the farthest crossing on each ray.
// One walk over the edges, each visiting only the rays its angular span covers.
std::vector<Vec2> resample(std::span<const Vec2> p, Vec2 c) {
  std::vector<double> dist(kRays, -1);
  const double step = 2 * M_PI / kRays;
  const size_t n = p.size();
  for (size_t i = 0; i < n; ++i) {
    const Vec2 a = p[i] - c, b = p[(i + 1) % n] - c;
    double aa = std::atan2(a.y, a.x), ab = std::atan2(b.y, b.x);
    double span = ab - aa;
    if (span > M_PI) span -= 2 * M_PI;
    if (span < -M_PI) span += 2 * M_PI;
    const double from = std::min(aa, aa + span), to = std::max(aa, aa + span);
    for (int k = static_cast<int>(std::ceil(from / step)); k <= static_cast<int>(std::floor(to / step)); ++k) {
      const double ang = k * step;
      const Vec2 d{std::cos(ang), std::sin(ang)};
      const Vec2 e = b - a;
      const double den = cross(d, e);
      if (std::abs(den) < 1e-300) continue;
      const double r = cross(a, e) / den;  // a + s e = r d
      const int idx = ((k % kRays) + kRays) % kRays;
      if (r > dist[idx]) dist[idx] = r;
    }
  }
  std::vector<Vec2> out;
  for (int k = 0; k < kRays; ++k)
    if (dist[k] > 0) out.push_back(c + dist[k] * Vec2{std::cos(k * step), std::sin(k * step)});
  return out;
}

// Area of the box around the points, in the frame of unit axis `a`.
double box_area(std::span<const Vec2> p, Vec2 a) {
  const Vec2 r{a.y, -a.x};
  double x0 = 1e300, x1 = -1e300, y0 = 1e300, y1 = -1e300;
  for (const auto& q : p) {
    const double x = glm::dot(q, r), y = glm::dot(q, a);
    x0 = std::min(x0, x), x1 = std::max(x1, x), y0 = std::min(y0, y), y1 = std::max(y1, y);
  }
  return (x1 - x0) * (y1 - y0);
}

// The side direction of the minimum-area box: a coarse sweep over a quarter turn, then refined.
Vec2 min_box_axis(std::span<const Vec2> p) {
  auto dir = [](double ang) { return Vec2{std::cos(ang), std::sin(ang)}; };
  double best = 0, best_area = 1e300;
  for (int k = 0; k < 90; ++k) {
    const double ang = k * M_PI / 180;
    const double area = box_area(p, dir(ang));
    if (area < best_area) best_area = area, best = ang;
  }
  double lo = best - M_PI / 180, hi = best + M_PI / 180;  // golden-section search
  const double g = (std::sqrt(5.0) - 1) / 2;
  for (int it = 0; it < 30; ++it) {
    const double m1 = hi - g * (hi - lo), m2 = lo + g * (hi - lo);
    if (box_area(p, dir(m1)) < box_area(p, dir(m2))) hi = m2;
    else lo = m1;
  }
  return dir(0.5 * (lo + hi));
}

struct Candidate {
  ShapeVector v;
  double error = 1e300;
};

// Fits with a fixed axis line `a` (both of its signs): box, normalisation and the simplex search.
void fit_along(std::span<const Vec2> p, Vec2 a, const Templates& tpl, int slices, std::optional<Vec2> prefer, Candidate& best) {
  const Vec2 r{a.y, -a.x};
  double x0 = 1e300, x1 = -1e300, y0 = 1e300, y1 = -1e300;
  std::vector<Vec2> local(p.size());
  for (size_t i = 0; i < p.size(); ++i) {
    local[i] = {glm::dot(p[i], r), glm::dot(p[i], a)};
    x0 = std::min(x0, local[i].x), x1 = std::max(x1, local[i].x);
    y0 = std::min(y0, local[i].y), y1 = std::max(y1, local[i].y);
  }
  const double w = x1 - x0, h = y1 - y0;
  if (!(w > 0) || !(h > 0)) return;
  const Vec2 mid{(x0 + x1) / 2, (y0 + y1) / 2};
  for (auto& q : local) q = {(q.x - mid.x) / w, (q.y - mid.y) / h};
  std::vector<float> widths(slices);
  slice_widths(local, slices, widths.data());

  // Error of every template, with the axis as is (+) and reversed (-: slices in reverse order).
  double best_err[2] = {1e300, 1e300};
  size_t best_idx[2] = {0, 0};
  for (size_t c = 0; c < tpl.weights.size(); ++c) {
    const float* tw = &tpl.widths[c * slices];
    double ep = 0, em = 0;
    for (int k = 0; k < slices; ++k) {
      ep += std::abs(widths[k] - tw[k]);
      em += std::abs(widths[slices - 1 - k] - tw[k]);
    }
    if (ep < best_err[0]) best_err[0] = ep, best_idx[0] = c;
    if (em < best_err[1]) best_err[1] = em, best_idx[1] = c;
  }
  // Which sign: with an anatomical direction, the one toward it unless the other fits clearly
  // better (a part drawn tapering the other way); without, the better fit, ties to +.
  int sign = 0;
  const bool toward = !prefer || glm::dot(a, *prefer) >= 0;
  const int pref = toward ? 0 : 1, other = 1 - pref;
  if (prefer) {
    // Turning a part end over end only says something when it is a taper: keep the body's
    // direction unless the other way fits clearly better and is clearly triangular.
    const bool taper = tpl.weights[best_idx[other]].triangle >= 0.2;
    sign = taper && best_err[other] < 0.9 * best_err[pref] - 1e-9 ? other : pref;
  } else if (std::abs(best_err[1] - best_err[0]) > 1e-9 * std::max(best_err[0], 1e-12)) {
    sign = best_err[1] < best_err[0] ? 1 : 0;
  } else {
    // A tie (the best template is symmetric end to end): point the axis at the outline's
    // narrower end, as a triangle's apex, so that the answer does not depend on the frame.
    double lower = 0, upper = 0;
    for (int k = 0; k < slices / 2; ++k) lower += widths[k], upper += widths[slices - 1 - k];
    sign = lower < upper * (1 - 1e-9) ? 1 : 0;
  }
  const double err = best_err[sign] / slices;
  if (err >= best.error) return;
  const Vec2 axis = sign == 0 ? a : -a;
  ShapeVector v;
  v.center = mid.x * r + mid.y * a;
  v.width = w;
  v.height = h;
  v.rotation = std::atan2(-axis.x, axis.y);
  v.weights = tpl.weights[best_idx[sign]];
  v.error = err;
  v.reversed = prefer && glm::dot(axis, *prefer) < 0;
  best = {v, err};
}

}  // namespace

double polygon_area(std::span<const Vec2> p) {
  double a = 0;
  for (size_t i = 0; i < p.size(); ++i) a += cross(p[i], p[(i + 1) % p.size()]);
  return a / 2;
}

std::optional<Vec2> segment_crossing(Vec2 a, Vec2 b, Vec2 c, Vec2 d) {
  auto orient = [](Vec2 p, Vec2 q, Vec2 r) { return cross(q - p, r - p); };
  const double d1 = orient(a, b, c), d2 = orient(a, b, d), d3 = orient(c, d, a), d4 = orient(c, d, b);
  if (!(((d1 > 0 && d2 < 0) || (d1 < 0 && d2 > 0)) && ((d3 > 0 && d4 < 0) || (d3 < 0 && d4 > 0)))) return std::nullopt;
  return c + (d - c) * (d1 / (d1 - d2));
}

bool self_intersects(std::span<const Vec2> p) {
  const size_t n = p.size();
  bool crossed = false;
  // Only edges whose boxes meet can cross: the same answer as testing every pair.
  geometry::edges_that_may_meet(p, [&](size_t i, size_t j) {
    if (crossed || j == i + 1 || (i == 0 && j == n - 1)) return;  // neighbours (through the closing edge too) touch
    if (segment_crossing(p[i], p[(i + 1) % n], p[j], p[(j + 1) % n])) crossed = true;
  });
  return crossed;
}

ShapeVector fit_shape_vector(std::span<const Vec2> outline, const FitOptions& opt) {
  // Drop repeated points and a closing duplicate.
  std::vector<Vec2> p;
  for (const auto& q : outline) {
    if (!std::isfinite(q.x) || !std::isfinite(q.y)) throw std::invalid_argument("outline has a non-finite point");
    if (p.empty() || glm::length(q - p.back()) > 0) p.push_back(q);
  }
  while (p.size() > 1 && p.front() == p.back()) p.pop_back();
  if (p.size() < 3) throw std::invalid_argument("outline has fewer than three distinct points");
  Vec2 lo(1e300), hi(-1e300);
  for (const auto& q : p) lo = glm::min(lo, q), hi = glm::max(hi, q);
  const double extent = std::max(hi.x - lo.x, hi.y - lo.y);
  if (std::abs(polygon_area(p)) < 1e-9 * extent * extent) throw std::invalid_argument("outline encloses no area");

  // Work about the centroid, which keeps the numbers well scaled at any placement.
  const Vec2 c = polygon_centroid(p);
  for (auto& q : p) q -= c;
  const std::vector<Vec2> rs = resample(p, Vec2{0, 0});
  const std::span<const Vec2> pts = rs.size() >= 8 ? std::span<const Vec2>(rs) : std::span<const Vec2>(p);
  double sxx = 0, sxy = 0, syy = 0;
  for (const auto& q : pts) sxx += q.x * q.x, sxy += q.x * q.y, syy += q.y * q.y;
  // Principal axis of [[sxx, sxy], [sxy, syy]].
  const double tr = sxx + syy, det = sxx * syy - sxy * sxy;
  const double disc = std::sqrt(std::max(0.0, tr * tr / 4 - det));
  const double l1 = tr / 2 + disc, l2 = tr / 2 - disc;
  // The half-angle form stays exact when the cross term vanishes (a shape aligned with x or y).
  const double phi = 0.5 * std::atan2(2 * sxy, sxx - syy);
  const Vec2 major{std::cos(phi), std::sin(phi)};
  const bool isotropic = l1 <= 0 || l2 / l1 > kIsotropic;

  const int n = std::max(1, static_cast<int>(std::lround(1.0 / opt.step)));
  const Templates& tpl = templates(n, opt.slices);
  std::optional<Vec2> dir;
  if (opt.direction && glm::length(*opt.direction) > 0) dir = glm::normalize(*opt.direction);

  Candidate best;
  if (dir) {
    // Of an axis line and its perpendicular, the one nearer the direction, pointing along it: a
    // part's axis runs along the body even where the part is wider than long. Given the shape's
    // long axis (`lengthwise`), the perpendicular is taken only where the direction runs clearly
    // along it, within 35 degrees: a part whose direction runs diagonally across it keeps its
    // length, as the thesis's rule does, rather than taking whichever axis a few degrees favour.
    // (MD2/sydney.md2's folded upper arm lies 44 degrees from its direction on the mesh and 46 on
    // the sketch SaveSketch makes of it, whose centres are its outlines': read back unedited, the
    // arm was fitted turned a right angle.)
    auto along_body = [&](Vec2 axis, bool lengthwise = false) {
      const Vec2 perp{-axis.y, axis.x};
      const double across = std::abs(glm::dot(perp, *dir));
      const bool turn = lengthwise ? across > std::cos(glm::radians(35.0)) : std::abs(glm::dot(axis, *dir)) < across;
      const Vec2 a = turn ? perp : axis;
      return glm::dot(a, *dir) < 0 ? -a : a;
    };
    const Vec2 own = along_body(major, true);
    if (isotropic) {
      // A round shape's own axes say little: a circle takes the direction itself, and as the
      // shape lengthens its axis turns toward its own axis as a longer shape takes it (`own`,
      // below), so that the axis turns smoothly as an outline is reshaped.
      // (Taking the direction until the shape is long enough, the axis jumped there by as much
      // as the direction and the shape disagree.)
      const double roundness = l1 > 0 ? std::clamp((l2 / l1 - kIsotropic) / (1 - kIsotropic), 0.0, 1.0) : 1.0;
      const double toward = std::atan2(own.y, own.x) + roundness * std::remainder(std::atan2(dir->y, dir->x) - std::atan2(own.y, own.x), 2 * M_PI);
      fit_along(p, Vec2{std::cos(toward), std::sin(toward)}, tpl, opt.slices, dir, best);
      // But a drawn square leaned a little off the chain (a torso in a lean) keeps its own sides
      // when they fit clearly better (by a fifth, and by more than a round outline's own
      // unevenness: a circle drawn as a polygon has a box of its own too, at any angle).
      Candidate boxed;
      fit_along(p, along_body(min_box_axis(p)), tpl, opt.slices, dir, boxed);
      if (boxed.error < 0.8 * best.error - 0.005) best = boxed;
    } else {
      fit_along(p, own, tpl, opt.slices, dir, best);
    }
  } else {
    // The paper's rule; an axis pointing up-ish when nothing else decides.
    auto upward = [](Vec2 a) { return a.y > 1e-12 || (std::abs(a.y) <= 1e-12 && a.x < 0) ? a : -a; };
    if (isotropic) {
      const Vec2 b = min_box_axis(p);
      for (Vec2 a : {b, Vec2{-b.y, b.x}}) fit_along(p, upward(a), tpl, opt.slices, std::nullopt, best);
    } else {
      fit_along(p, upward(major), tpl, opt.slices, std::nullopt, best);
    }
  }
  if (best.error >= 1e300) throw std::invalid_argument("outline has no extent along its axis");
  best.v.center += c;
  return best.v;
}

}  // namespace scaffold::shape
