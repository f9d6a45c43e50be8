// scaffold — shape library. SPDX-License-Identifier: MIT
// Fitting a shape vector to a closed outline (paper 3.2).
#pragma once

#include <optional>
#include <span>

#include "nodes/shape/shape_vector.h"

namespace scaffold::shape {

struct FitOptions {
  double step = 0.05;  // weight grid step over the simplex
  int slices = 40;     // slices along the medial axis for the error
  // The part's anatomical direction (its bone, or its place in the drawn layout), if known. The
  // axis is then whichever of the max-variance axis and its perpendicular is nearer to it (the
  // direction itself for a shape nearly as wide as long), so that a part's axis runs along the
  // body even when the part is wider than long.
  std::optional<Vec2> direction;
};

// Fits the blend of square, triangle and circle that best matches `outline` (a closed polygon,
// at least three distinct points, non-zero area). Steps: resample at fixed angular intervals
// about the area centroid, take the max-variance direction as the medial axis (or the
// anatomical one), measure the box in the axis frame, normalise to the unit square, and search
// the weight simplex for the least mean slice-width error; both signs of the axis are tried,
// since a triangle's apex may point either way. Throws std::invalid_argument for a degenerate
// outline.
ShapeVector fit_shape_vector(std::span<const Vec2> outline, const FitOptions& options = {});

// Signed area of a closed polygon (positive counter-clockwise).
double polygon_area(std::span<const Vec2> p);
// Area centroid of a closed polygon (the vertex mean for one of no area).
Vec2 polygon_centroid(std::span<const Vec2> p);
// True if two edges of the closed polygon cross (touching neighbours do not count).
bool self_intersects(std::span<const Vec2> p);
// Where segments ab and cd cross each other properly (each's ends strictly on either side of the
// other), or nothing.
std::optional<Vec2> segment_crossing(Vec2 a, Vec2 b, Vec2 c, Vec2 d);

}  // namespace scaffold::shape
