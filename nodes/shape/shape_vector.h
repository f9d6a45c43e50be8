// scaffold — shape library. SPDX-License-Identifier: MIT
// Shape vectors (paper 3.1): a body part as an affine-placed blend of square, triangle and circle.
//
// The three primitives are each eight quadratic Bezier segments in a unit frame: the box
// [-0.5, 0.5]^2, the medial axis along +Y. Segment j runs from boundary point P_j to P_{j+1}
// (indices mod 8) with middle control M_j; the boundary points stand at the compass directions
// N, NE, E, SE, S, SW, W, NW, so t = 0 is the top of the axis and t grows clockwise. Corresponding
// segments correspond across the three shapes, so a blend is a weighted sum of control points
// (the paper's Eqns 1-2: P'_j = sum_i w_i P_ij, M'_j = sum_i w_i M_ij), followed by the affine map
// that makes the blend fill the unit box again, so that a vector's width and height are always
// its outline's extents. The triangle's apex is at N; its null segment is split in two (segments
// 7 and 0 collapse onto the apex) so that every shape stays mirror-symmetric about its axis and a
// half turn maps segment j onto j + 4. docs/shape-vectors.md lists the control points.
#pragma once

#include <array>
#include <cmath>
#include <glm/glm.hpp>
#include <string>
#include <vector>

namespace scaffold::shape {

using Vec2 = glm::dvec2;

struct Weights {
  double square = 0, triangle = 0, circle = 1;
  double sum() const { return square + triangle + circle; }
};

struct Bezier {
  Vec2 p0, m, p1;
  Vec2 at(double u) const {
    const double a = 1 - u;
    return a * a * p0 + 2 * a * u * m + u * u * p1;
  }
};
using Outline8 = std::array<Bezier, 8>;

enum class Primitive { Square, Triangle, Circle };
// One primitive's segments in the unit frame.
const Outline8& primitive(Primitive p);

// The blended template for weights that sum to 1 (throws std::invalid_argument otherwise),
// normalised to fill [-0.5, 0.5]^2.
Outline8 blend(const Weights& w);

// t brought into [0, 8): the same value std::fmod gives, without its cost for a t in [0, 16) (a
// warp asks once or twice per vertex per sketch edit). t - 8 is exact there (Sterbenz).
inline double wrap8(double t) {
  if (t >= 0 && t < 8) return t;
  if (t >= 8 && t < 16) return t - 8;
  t = std::fmod(t, 8.0);
  return t < 0 ? t + 8 : t;
}

// A point on an outline: t in [0, 8), integer part the segment, fraction its parameter.
inline Vec2 point_at(const Outline8& o, double t) {
  t = wrap8(t);
  int j = static_cast<int>(t);
  if (j > 7) j = 7;
  return o[j].at(t - j);
}

struct ShapeVector {
  Vec2 center{0, 0};   // middle of the shape's box in its own axis frame
  double width = 1;    // breadth across the axis
  double height = 1;   // length along the axis
  double rotation = 0; // angle of the axis from +Y, counter-clockwise, radians
  Weights weights;
  double error = 0;    // the fit's mean slice-width error, in units of the box
  // The axis points against the part's anatomical direction (a part drawn tapering the other
  // way, so its apex is at its near end). Deformers pair such a part end to end with its match.
  bool reversed = false;

  Vec2 axis() const { return {-std::sin(rotation), std::cos(rotation)}; }
  // Unit frame <-> the vector's space.
  Vec2 to_world(Vec2 unit) const;
  Vec2 to_unit(Vec2 world) const;
  // The outline in the vector's space, `per_segment` points per Bezier segment (closed, no repeat).
  std::vector<Vec2> outline(int per_segment = 16) const;
};

}  // namespace scaffold::shape
