// scaffold — sketch library. SPDX-License-Identifier: MIT
// Raster sketches. OpenImageIO reads the image; an Otsu threshold on luminance separates strokes
// from paper (robust to the grey paper and uneven light of a scan or photo); a small closing
// bridges the gaps a hand leaves at a stroke's end; potrace traces the strokes. The inside of
// every closed stroke is a hole of the traced stroke region; pushed out by half the stroke's
// width, it is the stroke's centreline: the outline the artist drew.
#include "nodes/sketch/raster.h"

#include <OpenImageIO/imageio.h>
#include <potracelib.h>

#include <algorithm>
#include <climits>
#include <cmath>
#include <memory>
#include <stdexcept>

#include "nodes/shape/fit.h"

namespace scaffold::sketch {
namespace {

// Otsu's threshold over a 256-bin histogram of values in [0, 1].
double otsu(const std::vector<float>& lum) {
  std::vector<double> hist(256, 0);
  for (float v : lum) hist[std::clamp(static_cast<int>(v * 255.0f + 0.5f), 0, 255)] += 1;
  const double total = static_cast<double>(lum.size());
  double sum = 0;
  for (int i = 0; i < 256; ++i) sum += i * hist[i];
  double w0 = 0, sum0 = 0, best = -1, thr = 127;
  for (int t = 0; t < 256; ++t) {
    w0 += hist[t];
    if (w0 == 0 || w0 == total) continue;
    sum0 += t * hist[t];
    const double m0 = sum0 / w0, m1 = (sum - sum0) / (total - w0);
    const double between = w0 * (total - w0) * (m0 - m1) * (m0 - m1);
    if (between > best) best = between, thr = t;
  }
  return (thr + 0.5) / 255.0;
}

// Dilation by a square of radius r (separable: rows, then columns).
std::vector<uint8_t> dilate(const std::vector<uint8_t>& in, int w, int h, int r) {
  std::vector<uint8_t> tmp(in.size(), 0), out(in.size(), 0);
  for (int y = 0; y < h; ++y)
    for (int x = 0; x < w; ++x)
      if (in[y * w + x])
        for (int dx = std::max(0, x - r); dx <= std::min(w - 1, x + r); ++dx) tmp[y * w + dx] = 1;
  for (int y = 0; y < h; ++y)
    for (int x = 0; x < w; ++x)
      if (tmp[y * w + x])
        for (int dy = std::max(0, y - r); dy <= std::min(h - 1, y + r); ++dy) out[dy * w + x] = 1;
  return out;
}

std::vector<uint8_t> erode(const std::vector<uint8_t>& in, int w, int h, int r) {
  std::vector<uint8_t> inv(in.size());
  for (size_t i = 0; i < in.size(); ++i) inv[i] = !in[i];
  auto d = dilate(inv, w, h, r);
  for (auto& v : d) v = !v;
  return d;
}

std::vector<Vec2> flatten(const potrace_curve_t& c) {
  std::vector<Vec2> out;
  potrace_dpoint_t cur = c.c[c.n - 1][2];
  for (int i = 0; i < c.n; ++i) {
    const auto* seg = c.c[i];
    if (c.tag[i] == POTRACE_CORNER) {
      out.push_back({seg[1].x, seg[1].y});
      out.push_back({seg[2].x, seg[2].y});
    } else {
      for (int k = 1; k <= 8; ++k) {
        const double u = k / 8.0, a = 1 - u;
        out.push_back({a * a * a * cur.x + 3 * a * a * u * seg[0].x + 3 * a * u * u * seg[1].x + u * u * u * seg[2].x,
                       a * a * a * cur.y + 3 * a * a * u * seg[0].y + 3 * a * u * u * seg[1].y + u * u * u * seg[2].y});
      }
    }
    cur = seg[2];
  }
  return out;
}

// Moves every vertex outward (away from the polygon's inside) by d.
std::vector<Vec2> offset(const std::vector<Vec2>& p, double d) {
  const double orient = shape::polygon_area(p) > 0 ? 1 : -1;  // counter-clockwise: outward is to the right
  std::vector<Vec2> out(p.size());
  for (size_t i = 0; i < p.size(); ++i) {
    const Vec2 a = p[(i + p.size() - 1) % p.size()], b = p[i], c = p[(i + 1) % p.size()];
    Vec2 t = glm::length(c - a) > 0 ? glm::normalize(c - a) : Vec2{1, 0};
    const Vec2 n = orient * Vec2{t.y, -t.x};
    out[i] = b + d * n;
  }
  return out;
}

}  // namespace

std::vector<Drawn> trace_raster(const std::string& path) {
  auto in = OIIO::ImageInput::open(path);
  if (!in) throw std::runtime_error(path + ": cannot read the image: " + OIIO::geterror());
  const OIIO::ImageSpec spec = in->spec();
  const int w = spec.width, h = spec.height, ch = spec.nchannels;
  if (w <= 0 || h <= 0 || ch <= 0) throw std::runtime_error(path + ": the image is empty");
  std::vector<float> px(static_cast<size_t>(w) * h * ch);
  if (!in->read_image(0, 0, 0, ch, OIIO::TypeDesc::FLOAT, px.data())) throw std::runtime_error(path + ": cannot read the image: " + in->geterror());
  in->close();

  // Luminance, with transparency read as white paper.
  std::vector<float> lum(static_cast<size_t>(w) * h);
  const int alpha = spec.alpha_channel;
  for (size_t i = 0; i < lum.size(); ++i) {
    const float* p = &px[i * ch];
    float l = ch >= 3 ? 0.2126f * p[0] + 0.7152f * p[1] + 0.0722f * p[2] : p[0];
    if (alpha >= 0) l = p[alpha] * l + (1 - p[alpha]);
    lum[i] = std::clamp(l, 0.0f, 1.0f);
  }
  const double thr = otsu(lum);
  std::vector<uint8_t> ink(lum.size());
  size_t dark = 0;
  for (size_t i = 0; i < lum.size(); ++i) dark += (ink[i] = lum[i] < thr);
  if (dark == 0 || dark == lum.size()) throw std::runtime_error(path + ": the image has no strokes (it is one flat tone)");

  // A closing of radius r bridges gaps up to about 2r at a stroke's end without merging strokes
  // drawn apart: r is 0.6% of the image's diagonal, at least one pixel.
  const int r = std::max(1, static_cast<int>(std::lround(0.006 * std::hypot(w, h))));
  ink = erode(dilate(ink, w, h, r), w, h, r);

  // Into potrace's bitmap: rows of machine words, leftmost pixel in the most significant bit.
  constexpr int kBits = static_cast<int>(sizeof(potrace_word) * CHAR_BIT);
  const int dy = (w + kBits - 1) / kBits;
  std::vector<potrace_word> map(static_cast<size_t>(dy) * h, 0);
  for (int y = 0; y < h; ++y)
    for (int x = 0; x < w; ++x)
      if (ink[static_cast<size_t>(y) * w + x]) map[static_cast<size_t>(y) * dy + x / kBits] |= potrace_word(1) << (kBits - 1 - x % kBits);
  potrace_bitmap_t bm{w, h, dy, map.data()};
  std::unique_ptr<potrace_param_t, decltype(&potrace_param_free)> param(potrace_param_default(), potrace_param_free);
  param->turdsize = 4;  // specks of dust
  std::unique_ptr<potrace_state_t, decltype(&potrace_state_free)> st(potrace_trace(param.get(), &bm), potrace_state_free);
  if (!st || st->status != POTRACE_STATUS_OK) throw std::runtime_error(path + ": potrace could not trace the image");

  // Stroke width from the ink's area over its traced boundary length (two boundaries per stroke).
  std::vector<std::vector<Vec2>> holes;
  double boundary = 0;
  for (potrace_path_t* p = st->plist; p; p = p->next) {
    std::vector<Vec2> poly = flatten(p->curve);
    for (size_t i = 0; i < poly.size(); ++i) boundary += glm::length(poly[(i + 1) % poly.size()] - poly[i]);
    if (p->sign == '-') holes.push_back(std::move(poly));
  }
  size_t ink_px = 0;
  for (auto v : ink) ink_px += v;
  const double stroke = boundary > 0 ? 2.0 * static_cast<double>(ink_px) / boundary : 1.0;

  double largest = 0;
  for (const auto& hole : holes) largest = std::max(largest, std::abs(shape::polygon_area(hole)));
  std::vector<Drawn> out;
  for (const auto& hole : holes) {
    // Holes far smaller than the parts (a loop in a thick stroke, ink spatter) are not parts.
    if (std::abs(shape::polygon_area(hole)) < 0.005 * largest) continue;
    Drawn d;
    d.points = offset(hole, stroke / 2);
    d.closed = true;
    Vec2 lo(1e300);
    for (const auto& q : d.points) lo = glm::min(lo, q);
    d.origin = path + ": stroke near pixel (" + std::to_string(static_cast<int>(lo.x)) + ", " + std::to_string(static_cast<int>(lo.y)) + ")";
    out.push_back(std::move(d));
  }
  if (out.empty()) throw std::runtime_error(path + ": no closed strokes found");
  return out;
}

}  // namespace scaffold::sketch
