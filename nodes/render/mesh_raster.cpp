// scaffold — render library. SPDX-License-Identifier: MIT
#include "nodes/render/mesh_raster.h"

#include <algorithm>
#include <cmath>
#include <limits>

namespace scaffold::render {

glm::dvec2 project(View v, glm::vec3 p, double side_offset) {
  return v == View::Front ? glm::dvec2(p.x, p.y) : glm::dvec2(side_offset + p.z, p.y);
}

MeshFrame frame_mesh(const Mesh& mesh, bool front, bool side, int height) {
  glm::vec3 lo(1e30f), hi(-1e30f);
  for (const auto& p : mesh.positions) lo = glm::min(lo, p), hi = glm::max(hi, p);
  // Gaps and pads in proportion to the height, or to a quarter of the breadth or depth for a
  // mesh that lies flat (a floor, a card): with no height at all it was drawn on a picture 8,192
  // pixels wide, as a line.
  double tall = std::max<double>(hi.y - lo.y, 0.25 * std::max(hi.x - lo.x, hi.z - lo.z));
  if (!(tall > 0)) tall = 1;
  const double gap = 0.15 * tall;
  // The front view spans x; the side view spans z, shifted to stand right of the front.
  const double side_offset = front ? hi.x + gap - lo.z : 0;
  glm::dvec2 wlo(front ? lo.x : side_offset + lo.z, lo.y), whi(side ? side_offset + hi.z : hi.x, hi.y);
  const double pad = 0.05 * tall;
  wlo -= glm::dvec2(pad), whi += glm::dvec2(pad);
  // At most four times as wide as it is tall: a flat mesh's views about their middle.
  if (const double least = (whi.x - wlo.x) / 4, mid = (wlo.y + whi.y) / 2; whi.y - wlo.y < least)
    wlo.y = mid - least / 2, whi.y = mid + least / 2;
  const int w = std::clamp(static_cast<int>(height * (whi.x - wlo.x) / (whi.y - wlo.y)), 64, 8192);
  return {Canvas(w, height, wlo, whi), side_offset, wlo, whi, pad};
}

void draw_mesh(Canvas& canvas, const Mesh& mesh, const std::vector<Color>& colours, View view, double side_offset) {
  draw_mesh(canvas, mesh, [&](size_t t, double, double, double) { return colours[mesh.triangles[t].x]; }, view, side_offset);
}

namespace {
// Where a UV coordinate lands in [0, 1] as a texture wraps it (Texture::wrap_s): repeating
// (glTF's default), clamped to the edge, or mirrored at each whole.
double wrapped(double u, int wrap) {
  if (wrap == 33071) return std::clamp(u, 0.0, 1.0);
  const double whole = std::floor(u), f = u - whole;
  return wrap == 33648 && std::fmod(std::abs(whole), 2.0) == 1.0 ? 1 - f : f;
}

// An image's texel at a UV (from the top left, glTF's; nearest, wrapping as the texture says) in
// linear light, as RGBA (sRGB-encoded, as an image holds its colours).
glm::vec4 texel(const Image& image, glm::dvec2 uv, const Texture& t) {
  const int x = std::clamp(static_cast<int>(wrapped(uv.x, t.wrap_s) * image.width), 0, image.width - 1);
  const int y = std::clamp(static_cast<int>(wrapped(uv.y, t.wrap_t) * image.height), 0, image.height - 1);
  const float* p = &image.pixels[(static_cast<size_t>(y) * image.width + x) * image.channels];
  const bool grey = image.channels < 3;  // one channel, or grey and alpha
  return srgb_to_linear(glm::vec4(p[0], p[grey ? 0 : 1], p[grey ? 0 : 2], image.alpha >= 0 ? p[image.alpha] : 1));
}
}  // namespace

Paint material_paint(const Mesh& mesh, const std::vector<MaterialImages>& images) {
  return [&mesh, &images](size_t t, double l0, double l1, double l2) -> Painted {
    const int m = t < mesh.triangle_materials.size() ? mesh.triangle_materials[t] : -1;
    const bool has_material = m >= 0 && m < static_cast<int>(mesh.materials.size());
    const bool coloured = mesh.colors.size() == mesh.positions.size();
    if (!has_material && !coloured) return Color{0.75f, 0.75f, 0.78f};
    // glTF's, in linear light: the material's colour times its texture's texel times the
    // vertices' colours, plus its glow; shown sRGB-encoded, as a viewer shows it.
    glm::vec4 c = has_material ? mesh.materials[m].base_color : glm::vec4(1);
    glm::vec3 glow = has_material ? mesh.materials[m].emissive_factor * mesh.materials[m].emissive_strength() : glm::vec3(0);
    const glm::uvec3 tri = mesh.triangles[t];
    const MaterialImages* own = has_material && m < static_cast<int>(images.size()) ? &images[m] : nullptr;
    // The point's UV in each set the mesh has.
    const std::vector<glm::vec2>* sets[2] = {&mesh.uvs, &mesh.uvs1};
    auto has = [&](const Texture& t) { return own && sets[t.uv_set == 1]->size() == mesh.positions.size(); };
    auto uv = [&](const Texture& t) {
      const std::vector<glm::vec2>& s = *sets[t.uv_set == 1];
      return l0 * glm::dvec2(s[tri.x]) + l1 * glm::dvec2(s[tri.y]) + l2 * glm::dvec2(s[tri.z]);
    };
    // Each texture at the point's UV in its set, as the texture places it (KHR_texture_transform).
    auto placed = [&](const Texture& t) { return glm::dvec2(t.place(glm::vec2(uv(t)))); };
    if (has_material && has(mesh.materials[m].base_texture) && !own->base.pixels.empty())
      c *= texel(own->base, placed(mesh.materials[m].base_texture), mesh.materials[m].base_texture);
    // A glow that a texture shapes (a label's letters) glows only where the texture says.
    if (has_material && !mesh.materials[m].emissive.bytes.empty())
      glow = has(mesh.materials[m].emissive) && !own->emissive.pixels.empty()
                 ? glow * glm::vec3(texel(own->emissive, placed(mesh.materials[m].emissive), mesh.materials[m].emissive))
                 : glm::vec3(0);
    if (coloured)
      c *= glm::vec4(static_cast<float>(l0) * mesh.colors[tri.x] + static_cast<float>(l1) * mesh.colors[tri.y] +
                     static_cast<float>(l2) * mesh.colors[tri.z]);
    const glm::vec4 shown = linear_to_srgb(glm::vec4(glm::vec3(c) + glow, c.a));
    float alpha = 1;
    if (has_material) {
      const Material& mat = mesh.materials[m];
      if (mat.alpha_mode == "MASK") alpha = c.a >= mat.alpha_cutoff ? 1.0f : 0.0f;
      else if (mat.alpha_mode == "BLEND") alpha = c.a;
    }
    return {{shown.r, shown.g, shown.b}, alpha};
  };
}

void draw_mesh(Canvas& canvas, const Mesh& mesh, const Paint& paint, View view, double side_offset, std::vector<uint8_t>* covered) {
  const int w = canvas.width(), h = canvas.height();
  if (covered) covered->resize(static_cast<size_t>(w) * h, 0);
  // The z-buffer is per view, so that the two views never hide each other.
  std::vector<float> zbuf(static_cast<size_t>(w) * h, -std::numeric_limits<float>::infinity());
  float* px = canvas.pixels();
  struct Fragment {  // a translucent point, blended once the opaque surfaces are drawn
    size_t pixel;
    float depth;
    Color colour;
    float alpha;
  };
  std::vector<Fragment> translucent;
  for (size_t i = 0; i < mesh.triangles.size(); ++i) {
    const glm::uvec3 t = mesh.triangles[i];
    const glm::vec3 a = mesh.positions[t.x], b = mesh.positions[t.y], c = mesh.positions[t.z];
    const glm::vec3 n3 = glm::cross(b - a, c - a);
    const float len = glm::length(n3);
    if (!(len > 0)) continue;
    // Toward the viewer: +Z for the front view, -X for the side view.
    const float facing = std::abs(view == View::Front ? n3.z : n3.x) / len;
    const float shade = 0.35f + 0.65f * facing;
    const glm::dvec2 p0 = canvas.to_pixel(project(view, a, side_offset)), p1 = canvas.to_pixel(project(view, b, side_offset)),
                     p2 = canvas.to_pixel(project(view, c, side_offset));
    const float d0 = view == View::Front ? a.z : -a.x, d1 = view == View::Front ? b.z : -b.x, d2 = view == View::Front ? c.z : -c.x;
    const double area = (p1.x - p0.x) * (p2.y - p0.y) - (p2.x - p0.x) * (p1.y - p0.y);
    if (std::abs(area) < 1e-12) continue;
    const double inv_area = 1 / area;
    // The pixels whose centres (x + 0.5, y + 0.5) lie in the triangle's box: on a fine mesh most
    // triangles are smaller than a pixel and cover one centre or none.
    const int x0 = std::max(0, static_cast<int>(std::ceil(std::min({p0.x, p1.x, p2.x}) - 0.5)));
    const int x1 = std::min(w - 1, static_cast<int>(std::floor(std::max({p0.x, p1.x, p2.x}) - 0.5)));
    const int y0 = std::max(0, static_cast<int>(std::ceil(std::min({p0.y, p1.y, p2.y}) - 0.5)));
    const int y1 = std::min(h - 1, static_cast<int>(std::floor(std::max({p0.y, p1.y, p2.y}) - 0.5)));
    for (int y = y0; y <= y1; ++y)
      for (int x = x0; x <= x1; ++x) {
        const double sx = x + 0.5, sy = y + 0.5;
        const double l0 = ((p1.x - sx) * (p2.y - sy) - (p2.x - sx) * (p1.y - sy)) * inv_area;
        const double l1 = ((p2.x - sx) * (p0.y - sy) - (p0.x - sx) * (p2.y - sy)) * inv_area;
        const double l2 = 1 - l0 - l1;
        if (l0 < 0 || l1 < 0 || l2 < 0) continue;
        const float depth = static_cast<float>(l0 * d0 + l1 * d1 + l2 * d2);
        float& z = zbuf[static_cast<size_t>(y) * w + x];
        if (depth <= z) continue;
        const size_t at = static_cast<size_t>(y) * w + x;
        const Painted p = paint(i, l0, l1, l2);
        if (!(p.alpha > 0)) continue;  // a hole: what is behind shows
        if (covered) (*covered)[at] = 1;
        Color col;
        for (int k = 0; k < 3; ++k) col[k] = p.colour[k] * shade;
        if (p.alpha < 1) {
          translucent.push_back({at, depth, col, p.alpha});
          continue;
        }
        z = depth;
        for (int k = 0; k < 3; ++k) px[at * 3 + k] = col[k];
      }
  }
  // Back to front over each pixel, those behind its opaque surface hidden.
  std::sort(translucent.begin(), translucent.end(),
            [](const Fragment& a, const Fragment& b) { return a.pixel != b.pixel ? a.pixel < b.pixel : a.depth < b.depth; });
  for (const Fragment& f : translucent) {
    if (f.depth <= zbuf[f.pixel]) continue;
    for (int k = 0; k < 3; ++k) px[f.pixel * 3 + k] = f.colour[k] * f.alpha + px[f.pixel * 3 + k] * (1 - f.alpha);
  }
}

void outline_covered(Canvas& canvas, const std::vector<uint8_t>& covered, Color c, int thickness) {
  const int w = canvas.width(), h = canvas.height();
  if (covered.size() != static_cast<size_t>(w) * h) return;
  float* px = canvas.pixels();
  // The covered pixels grown by `thickness` each way (a square), a row then a column at a time:
  // how many covered pixels lie within reach, kept as a window slides.
  auto grow = [&](const std::vector<uint8_t>& in, bool rows) {
    std::vector<uint8_t> out(in.size(), 0);
    const int lines = rows ? h : w, length = rows ? w : h;
    auto at = [&](int line, int i) { return rows ? static_cast<size_t>(line) * w + i : static_cast<size_t>(i) * w + line; };
    for (int line = 0; line < lines; ++line) {
      int count = 0;
      for (int i = 0; i < std::min(thickness, length); ++i) count += in[at(line, i)] != 0;
      for (int i = 0; i < length; ++i) {
        if (i + thickness < length) count += in[at(line, i + thickness)] != 0;
        if (i - thickness - 1 >= 0) count -= in[at(line, i - thickness - 1)] != 0;
        out[at(line, i)] = count > 0;
      }
    }
    return out;
  };
  const std::vector<uint8_t> near = grow(grow(covered, true), false);
  for (size_t i = 0; i < near.size(); ++i)
    if (near[i] && !covered[i])
      for (int k = 0; k < 3; ++k) px[i * 3 + k] = c[k];
}

}  // namespace scaffold::render
