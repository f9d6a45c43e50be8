// scaffold — shape library. SPDX-License-Identifier: MIT
// {s,t} space of a cage (paper 3.3): t in [0, 8) names the boundary point where the ray from the
// cage centre through a point meets the outline (integer part the segment, fraction the curve
// parameter); s is the point's distance from the centre over that boundary point's. s <= 1 is
// inside. A shape vector is the cage.
#pragma once

#include <array>

#include "nodes/shape/shape_vector.h"

namespace scaffold::shape {

struct St {
  double s = 0, t = 0;
};

class Cage {
 public:
  // `invertible = false` skips the table to_st needs: a cage only mapped from {s,t} (a warp's
  // target, rebuilt at every sketch edit) does not pay for it.
  explicit Cage(const ShapeVector& v, bool invertible = true);
  // Exact to floating-point precision: the table only picks the segment, and the ray is then
  // intersected with that segment's quadratic in closed form.
  St to_st(Vec2 world) const;
  Vec2 from_st(St st) const {
    // v_.to_world, with the rotation's cosine and sine computed once per cage.
    const Vec2 u = st.s * point_at(o_, st.t);
    const Vec2 l{u.x * v_.width, u.y * v_.height};
    return v_.center + Vec2{cos_ * l.x - sin_ * l.y, sin_ * l.x + cos_ * l.y};
  }
  const ShapeVector& vector() const { return v_; }
  const Outline8& unit_outline() const { return o_; }
  bool inside(Vec2 world) const { return to_st(world).s <= 1; }

 private:
  // Where the ray from the centre along unit-frame direction d meets segment j; -1 if it does not.
  double hit(int j, Vec2 d) const;
  ShapeVector v_;
  Outline8 o_;
  double cos_ = 1, sin_ = 0;  // of the vector's rotation, once: from_st runs per vertex per edit
  // The paper's cache: t and the centre-to-boundary distance r at each whole degree, measured in
  // the unit frame clockwise from the axis.
  std::array<float, 360> table_t_{}, table_r_{};
  bool invertible_ = true;
};

}  // namespace scaffold::shape
