// scaffold — sketch library. SPDX-License-Identifier: MIT
// Strokes of a raster drawing, followed through crossings. The ink is thinned to one-pixel
// centrelines; the centrelines form a graph of pieces between junctions; at every junction the
// pieces are paired by good continuation (a stroke goes straight on through a crossing, and keeps
// to its own side where two strokes only touch), and the pairs are walked into whole strokes.
// This is how vectorisers separate strokes that cross; no Debian library does it for a bitmap.
#pragma once

#include <cstdint>
#include <vector>

#include "nodes/shape/shape_vector.h"

namespace scaffold::sketch {

// Zhang-Suen thinning of a binary image (1 = ink) to one-pixel-wide centrelines.
std::vector<uint8_t> thin(std::vector<uint8_t> ink, int w, int h);

// A hand-drawn stroke that stops short of where it began is closed when the gap between its ends
// is under this share of its box's diagonal (close_stroke, sketch.h).
constexpr double kMostGap = 0.2;

class StrokeGraph {
 public:
  // `stroke`: the drawn line's width in pixels, which sets what counts as a spur or a junction.
  // `shapes`: how many closed shapes the drawing holds, when that is known (an anatomy's parts);
  // 0: not known.
  StrokeGraph(const std::vector<uint8_t>& skeleton, int w, int h, double stroke, size_t shapes = 0);
  // Closed strokes as pixel-centre polylines (y down); the strokes that stay open; and those that
  // close only by passing a junction twice (two shapes followed as one figure of eight).
  const std::vector<std::vector<shape::Vec2>>& strokes() const { return closed_; }
  const std::vector<std::vector<shape::Vec2>>& open_strokes() const { return open_; }
  const std::vector<std::vector<shape::Vec2>>& tangled_strokes() const { return tangled_; }

 private:
  std::vector<std::vector<shape::Vec2>> closed_, open_, tangled_;
};

}  // namespace scaffold::sketch
