// scaffold — shape library. SPDX-License-Identifier: MIT
#include "nodes/shape/shape_vector.h"

#include <cmath>
#include <stdexcept>

namespace scaffold::shape {
namespace {

// Boundary points, N first, clockwise.
Outline8 from_points(const std::array<Vec2, 8>& p, const std::array<Vec2, 8>& m) {
  Outline8 o;
  for (int j = 0; j < 8; ++j) o[j] = Bezier{p[j], m[j], p[(j + 1) % 8]};
  return o;
}
std::array<Vec2, 8> midpoints(const std::array<Vec2, 8>& p) {
  std::array<Vec2, 8> m;
  for (int j = 0; j < 8; ++j) m[j] = 0.5 * (p[j] + p[(j + 1) % 8]);
  return m;
}

Outline8 make_square() {
  const std::array<Vec2, 8> p = {Vec2{0, .5}, {.5, .5}, {.5, 0}, {.5, -.5}, {0, -.5}, {-.5, -.5}, {-.5, 0}, {-.5, .5}};
  return from_points(p, midpoints(p));
}

Outline8 make_triangle() {
  // Apex up at N; base corners at SE and SW; E and W halfway down the sides. N, NE and NW all
  // sit on the apex, so segments 7 and 0 are null.
  const std::array<Vec2, 8> p = {Vec2{0, .5}, {0, .5}, {.25, 0}, {.5, -.5}, {0, -.5}, {-.5, -.5}, {-.25, 0}, {0, .5}};
  return from_points(p, midpoints(p));
}

Outline8 make_circle() {
  // Radius 0.5. A 45-degree arc as one quadratic: its middle control point is where the end
  // tangents meet, at r / cos(22.5 deg) along the bisector; the radial error is under 0.3% of r.
  std::array<Vec2, 8> p, m;
  const double r = 0.5, rm = r / std::cos(M_PI / 8);
  for (int j = 0; j < 8; ++j) {
    const double a = j * M_PI / 4, b = (j + 0.5) * M_PI / 4;  // clockwise from +Y
    p[j] = {r * std::sin(a), r * std::cos(a)};
    m[j] = {rm * std::sin(b), rm * std::cos(b)};
  }
  return from_points(p, m);
}

}  // namespace

const Outline8& primitive(Primitive which) {
  static const Outline8 sq = make_square(), tri = make_triangle(), circ = make_circle();
  switch (which) {
    case Primitive::Square: return sq;
    case Primitive::Triangle: return tri;
    case Primitive::Circle: return circ;
  }
  return circ;
}

Outline8 blend(const Weights& w) {
  if (w.square < -1e-9 || w.triangle < -1e-9 || w.circle < -1e-9 || std::abs(w.sum() - 1) > 1e-6)
    throw std::invalid_argument("shape weights must be non-negative and sum to 1");
  const Outline8 &s = primitive(Primitive::Square), &t = primitive(Primitive::Triangle), &c = primitive(Primitive::Circle);
  Outline8 o;
  for (int j = 0; j < 8; ++j) {
    o[j].p0 = w.square * s[j].p0 + w.triangle * t[j].p0 + w.circle * c[j].p0;
    o[j].m = w.square * s[j].m + w.triangle * t[j].m + w.circle * c[j].m;
    o[j].p1 = w.square * s[j].p1 + w.triangle * t[j].p1 + w.circle * c[j].p1;
  }
  // Fit the blend to the unit box. The extents of a quadratic segment are at its ends or where
  // its derivative vanishes, found exactly.
  Vec2 lo(1e9), hi(-1e9);
  for (const auto& b : o) {
    lo = glm::min(lo, glm::min(b.p0, b.p1));
    hi = glm::max(hi, glm::max(b.p0, b.p1));
    for (int k = 0; k < 2; ++k) {
      const double den = b.p0[k] - 2 * b.m[k] + b.p1[k];
      if (std::abs(den) < 1e-15) continue;
      const double u = (b.p0[k] - b.m[k]) / den;
      if (u > 0 && u < 1) {
        const double v = b.at(u)[k];
        lo[k] = std::min(lo[k], v);
        hi[k] = std::max(hi[k], v);
      }
    }
  }
  const Vec2 size = hi - lo, mid = 0.5 * (lo + hi);
  for (auto& b : o)
    for (Vec2* q : {&b.p0, &b.m, &b.p1}) *q = (*q - mid) / size;
  return o;
}

Vec2 ShapeVector::to_world(Vec2 u) const {
  const double c = std::cos(rotation), s = std::sin(rotation);
  const Vec2 l{u.x * width, u.y * height};
  return center + Vec2{c * l.x - s * l.y, s * l.x + c * l.y};
}

Vec2 ShapeVector::to_unit(Vec2 w) const {
  const double c = std::cos(rotation), s = std::sin(rotation);
  const Vec2 d = w - center;
  const Vec2 l{c * d.x + s * d.y, -s * d.x + c * d.y};
  return {l.x / width, l.y / height};
}

std::vector<Vec2> ShapeVector::outline(int per_segment) const {
  const Outline8 o = blend(weights);
  std::vector<Vec2> pts;
  for (const auto& b : o)
    for (int k = 0; k < per_segment; ++k) pts.push_back(to_world(b.at(static_cast<double>(k) / per_segment)));
  return pts;
}

}  // namespace scaffold::shape
