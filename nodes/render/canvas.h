// scaffold — render library. SPDX-License-Identifier: MIT
// A 2D canvas over OpenImageIO for the pictures users judge results by: lines, polylines and
// labels in world coordinates (y up), encoded to PNG bytes so that sinks write them atomically.
#pragma once

#include <array>
#include <memory>
#include <string>
#include <vector>

#include <glm/glm.hpp>

namespace scaffold::render {

using Color = std::array<float, 3>;
// A distinct colour per index (parts), readable on white.
Color palette(size_t index);

class Canvas {
 public:
  // A `width` x `height` canvas showing the world box [lo, hi], fitted with a margin of kMargin of
  // the picture on each side, y up.
  Canvas(int width, int height, glm::dvec2 lo, glm::dvec2 hi);
  static constexpr double kMargin = 0.06;
  ~Canvas();
  Canvas(Canvas&&) noexcept;
  Canvas& operator=(Canvas&&) noexcept;
  glm::dvec2 to_pixel(glm::dvec2 world) const { return {origin_.x + world.x * scale_, origin_.y - world.y * scale_}; }
  void line(glm::dvec2 a, glm::dvec2 b, Color c, int thickness = 1);
  void polyline(const std::vector<glm::dvec2>& pts, bool closed, Color c, int thickness = 1);
  void dashed(const std::vector<glm::dvec2>& pts, bool closed, Color c, int thickness = 1);
  // Centred text; throws std::runtime_error if the font cannot be loaded.
  void text(glm::dvec2 at, const std::string& s, Color c, int size = 14);
  // Centred labels, each at its place or, where it would overlap one drawn before it, the nearest
  // free place above or below (place_labels).
  void labels(const std::vector<std::pair<glm::dvec2, std::string>>& at, Color c, int size);
  void fill_rect(int x0, int y0, int x1, int y1, Color c);
  // Raw pixel access, for the rasteriser: RGB floats, row 0 at the top.
  float* pixels();
  int width() const { return w_; }
  int height() const { return h_; }
  std::string png() const;

 private:
  struct Impl;
  std::unique_ptr<Impl> impl_;
  int w_, h_;
  double scale_ = 1;
  glm::dvec2 origin_{0, 0};
};

// A label's box in pixels: its centre and size.
struct LabelBox {
  glm::dvec2 centre;
  double width = 0, height = 0;
};
// Where to centre each label so that no two overlap: in the order given, each stays where it is
// wanted or moves up or down to the nearest place clear of those placed before it (a step of a
// fifth of its height, at most twenty heights away).
std::vector<glm::dvec2> place_labels(const std::vector<LabelBox>& labels);

// The font labels are drawn with (Debian's fonts-dejavu-core).
std::string font_path();

}  // namespace scaffold::render
