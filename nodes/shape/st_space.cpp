// scaffold — shape library. SPDX-License-Identifier: MIT
#include "nodes/shape/st_space.h"

#include <stdexcept>

#include <algorithm>
#include <cmath>

namespace scaffold::shape {
namespace {
double cross(Vec2 a, Vec2 b) { return a.x * b.y - a.y * b.x; }
}  // namespace

Cage::Cage(const ShapeVector& v, bool invertible)
    : v_(v), o_(blend(v.weights)), cos_(std::cos(v.rotation)), sin_(std::sin(v.rotation)), invertible_(invertible) {
  for (int k = 0; k < 360 && invertible; ++k) {
    const double a = k * M_PI / 180;
    const Vec2 d{std::sin(a), std::cos(a)};
    for (int j = 0; j < 8; ++j) {
      const double u = hit(j, d);
      if (u < 0) continue;
      table_t_[k] = static_cast<float>(j + u);
      table_r_[k] = static_cast<float>(glm::length(o_[j].at(u)));
      break;
    }
  }
}

double Cage::hit(int j, Vec2 d) const {
  const Bezier& b = o_[j];
  // B(u) = A u^2 + B1 u + C; the ray holds B(u) when cross(B(u), d) = 0 and dot(B(u), d) > 0.
  const Vec2 A = b.p0 - 2.0 * b.m + b.p1, B1 = 2.0 * (b.m - b.p0), C = b.p0;
  const double qa = cross(A, d), qb = cross(B1, d), qc = cross(C, d);
  const double eps = 1e-12;
  double roots[2];
  int n = 0;
  if (std::abs(qa) < 1e-14) {
    if (std::abs(qb) < 1e-14) {
      // A null segment (the triangle's apex) or one lying along the ray: any u names the point.
      if (std::abs(qc) < 1e-14 && glm::dot(C, d) > 0) return 0.5;
      return -1;
    }
    roots[n++] = -qc / qb;
  } else {
    const double disc = qb * qb - 4 * qa * qc;
    if (disc < 0) return -1;
    const double sq = std::sqrt(disc);
    // The numerically stable pair of roots.
    const double q = -0.5 * (qb + (qb >= 0 ? sq : -sq));
    roots[n++] = q / qa;
    if (std::abs(q) > 1e-300) roots[n++] = qc / q;
  }
  double best = -1;
  for (int i = 0; i < n; ++i) {
    double u = roots[i];
    if (u < -eps || u > 1 + eps) continue;
    u = std::clamp(u, 0.0, 1.0);
    if (glm::dot(b.at(u), d) <= 0) continue;
    if (best < 0 || u < best) best = u;
  }
  return best;
}

St Cage::to_st(Vec2 world) const {
  if (!invertible_) throw std::logic_error("Cage::to_st on a cage built without its table");
  const Vec2 w = world - v_.center;  // v_.to_unit, with the rotation's cosine and sine kept
  const Vec2 u{(cos_ * w.x + sin_ * w.y) / v_.width, (-sin_ * w.x + cos_ * w.y) / v_.height};
  const double len = glm::length(u);
  if (len < 1e-300) return {0, 0};
  const Vec2 d = u / len;
  double deg = std::atan2(d.x, d.y) * 180 / M_PI;
  if (deg < 0) deg += 360;
  const int k = static_cast<int>(deg) % 360;
  const int j0 = static_cast<int>(table_t_[k]) % 8;
  // The table's segment, then its neighbours (a row near a segment end may point either way).
  for (int dj : {0, 1, -1, 2, -2}) {
    const int j = ((j0 + dj) % 8 + 8) % 8;
    const double p = hit(j, d);
    if (p < 0) continue;
    const double r = glm::length(o_[j].at(p));
    double t = j + p;
    if (t >= 8) t -= 8;
    return {len / r, t};
  }
  // Unreachable for a star-shaped outline; fall back on the table.
  return {len / table_r_[k], table_t_[k]};
}

}  // namespace scaffold::shape
