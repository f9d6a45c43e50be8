// scaffold — render library. SPDX-License-Identifier: MIT
#include "nodes/render/canvas.h"

#include "nodes/render/image_plugin.h"

#include <algorithm>
#include <cmath>
#include <cstdlib>
#include <stdexcept>

namespace scaffold::render {

Color palette(size_t i) {
  // Sixteen well-separated colours (Kelly's and Tableau's, dark enough for lines on white), then
  // hues spaced by the golden angle.
  static const Color fixed[16] = {{0.84f, 0.15f, 0.16f}, {0.12f, 0.47f, 0.71f}, {0.17f, 0.63f, 0.17f}, {1.0f, 0.5f, 0.05f},
                                  {0.58f, 0.4f, 0.74f},  {0.55f, 0.34f, 0.29f}, {0.89f, 0.47f, 0.76f}, {0.5f, 0.5f, 0.5f},
                                  {0.74f, 0.74f, 0.13f}, {0.09f, 0.75f, 0.81f}, {0.0f, 0.3f, 0.3f},   {0.9f, 0.75f, 0.1f},
                                  {0.4f, 0.1f, 0.5f},    {0.1f, 0.2f, 0.55f},   {0.6f, 0.85f, 0.35f}, {0.95f, 0.55f, 0.55f}};
  if (i < 16) return fixed[i];
  const double h = std::fmod(i * 137.508, 360.0) / 60.0, s = 0.75, v = 0.8;
  const double c = v * s, x = c * (1 - std::abs(std::fmod(h, 2.0) - 1)), m = v - c;
  double r = 0, g = 0, b = 0;
  switch (static_cast<int>(h)) {
    case 0: r = c, g = x; break;
    case 1: r = x, g = c; break;
    case 2: g = c, b = x; break;
    case 3: g = x, b = c; break;
    case 4: r = x, b = c; break;
    default: r = c, b = x; break;
  }
  return {float(r + m), float(g + m), float(b + m)};
}

std::string font_path() {
  if (const char* f = std::getenv("SCAFFOLD_FONT"); f && *f) return f;
  return "/usr/share/fonts/truetype/dejavu/DejaVuSans.ttf";
}

struct Canvas::Impl {
  std::vector<float> rgb;  // row-major from the top
};

Canvas::Canvas(int width, int height, glm::dvec2 lo, glm::dvec2 hi) : impl_(std::make_unique<Impl>()), w_(width), h_(height) {
  impl_->rgb.assign(static_cast<size_t>(width) * height * 3, 1.0f);
  const glm::dvec2 size = glm::max(hi - lo, glm::dvec2(1e-12));
  scale_ = std::min(width * (1 - 2 * kMargin) / size.x, height * (1 - 2 * kMargin) / size.y);
  const glm::dvec2 mid = (lo + hi) / 2.0;
  origin_ = {width / 2.0 - mid.x * scale_, height / 2.0 + mid.y * scale_};
}
Canvas::~Canvas() = default;
Canvas::Canvas(Canvas&&) noexcept = default;
Canvas& Canvas::operator=(Canvas&&) noexcept = default;

void Canvas::line(glm::dvec2 a, glm::dvec2 b, Color c, int thickness) {
  // Bresenham with a square brush. Drawn here rather than through OpenImageIO so that a picture
  // needs the image plugin only to be encoded (see image_plugin.h).
  const glm::dvec2 pa = to_pixel(a), pb = to_pixel(b);
  if (!std::isfinite(pa.x) || !std::isfinite(pa.y) || !std::isfinite(pb.x) || !std::isfinite(pb.y)) return;
  long x0 = std::lround(pa.x), y0 = std::lround(pa.y);
  const long x1 = std::lround(pb.x), y1 = std::lround(pb.y);
  const long dx = std::labs(x1 - x0), dy = -std::labs(y1 - y0), sx = x0 < x1 ? 1 : -1, sy = y0 < y1 ? 1 : -1;
  if (dx > 100000 || -dy > 100000) return;  // a point far off the picture
  const int lo = -(thickness - 1) / 2, hi = thickness / 2;
  long err = dx + dy;
  for (;;) {
    for (int ox = lo; ox <= hi; ++ox)
      for (int oy = lo; oy <= hi; ++oy) {
        const long x = x0 + ox, y = y0 + oy;
        if (x < 0 || y < 0 || x >= w_ || y >= h_) continue;
        float* q = &impl_->rgb[(static_cast<size_t>(y) * w_ + x) * 3];
        q[0] = c[0], q[1] = c[1], q[2] = c[2];
      }
    if (x0 == x1 && y0 == y1) break;
    const long e2 = 2 * err;
    if (e2 >= dy) err += dy, x0 += sx;
    if (e2 <= dx) err += dx, y0 += sy;
  }
}

void Canvas::polyline(const std::vector<glm::dvec2>& pts, bool closed, Color c, int thickness) {
  for (size_t i = 0; i + 1 < pts.size(); ++i) line(pts[i], pts[i + 1], c, thickness);
  if (closed && pts.size() > 2) line(pts.back(), pts.front(), c, thickness);
}

void Canvas::dashed(const std::vector<glm::dvec2>& pts, bool closed, Color c, int thickness) {
  const size_t n = pts.size() - (closed ? 0 : 1);
  for (size_t i = 0; i < n; ++i)
    if (i % 2 == 0) line(pts[i], pts[(i + 1) % pts.size()], c, thickness);
}

void Canvas::text(glm::dvec2 at, const std::string& s, Color c, int size) {
  const glm::dvec2 p = to_pixel(at);
  draw_text(impl_->rgb, w_, h_, int(p.x), int(p.y + size / 3), s, size, font_path(), c.data());
}

std::vector<glm::dvec2> place_labels(const std::vector<LabelBox>& labels) {
  std::vector<glm::dvec2> out;
  std::vector<LabelBox> placed;
  auto clear = [&](const LabelBox& b) {
    for (const LabelBox& q : placed)
      if (std::abs(b.centre.x - q.centre.x) < (b.width + q.width) / 2 && std::abs(b.centre.y - q.centre.y) < (b.height + q.height) / 2)
        return false;
    return true;
  };
  for (const LabelBox& want : labels) {
    LabelBox b = want;
    const double step = std::max(1.0, want.height / 5);
    for (int k = 1; !clear(b) && k <= 200; ++k)  // 0, +1, -1, +2, -2 ... steps
      b.centre.y = want.centre.y + (k % 2 ? 1 : -1) * step * ((k + 1) / 2);
    if (!clear(b)) b = want;  // nowhere near: where it was wanted
    placed.push_back(b);
    out.push_back(b.centre);
  }
  return out;
}

void Canvas::labels(const std::vector<std::pair<glm::dvec2, std::string>>& at, Color c, int size) {
  std::vector<LabelBox> boxes;
  for (const auto& [world, s] : at) {
    const glm::dvec2 p = to_pixel(world);
    // A little room around each: the glyphs' height, and a space's width either side.
    boxes.push_back({p, text_width(s, size, font_path()) + 0.5 * size, 1.1 * size});
  }
  const auto centres = place_labels(boxes);
  // Each on a white halo, so that it reads over dark parts and the rig's lines.
  const float halo[3] = {1, 1, 1};
  const int r = std::max(1, size / 12);
  for (size_t i = 0; i < at.size(); ++i) {
    const int x = int(centres[i].x), y = int(centres[i].y + size / 3);
    for (int dy = -r; dy <= r; ++dy)
      for (int dx = -r; dx <= r; ++dx)
        if (dx || dy) draw_text(impl_->rgb, w_, h_, x + dx, y + dy, at[i].second, size, font_path(), halo);
    draw_text(impl_->rgb, w_, h_, x, y, at[i].second, size, font_path(), c.data());
  }
}

void Canvas::fill_rect(int x0, int y0, int x1, int y1, Color c) {
  for (int y = std::max(0, y0); y < std::min(h_, y1); ++y)
    for (int x = std::max(0, x0); x < std::min(w_, x1); ++x) {
      float* q = &impl_->rgb[(static_cast<size_t>(y) * w_ + x) * 3];
      q[0] = c[0], q[1] = c[1], q[2] = c[2];
    }
}

float* Canvas::pixels() { return impl_->rgb.data(); }

std::string Canvas::png() const { return encode_png(impl_->rgb, w_, h_); }

}  // namespace scaffold::render
