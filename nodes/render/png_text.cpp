// scaffold — render library. SPDX-License-Identifier: MIT
// PNG encoding (libpng) and text (FreeType) for the pictures scaffold writes. These used to go
// through the OpenImageIO plugin, whose loading (some 260 shared libraries) cost half a second at
// every run that wrote a picture: more than the whole rerun budget after a sketch edit. libpng
// and FreeType are what OpenImageIO itself uses for these two jobs, without the rest.
#include <ft2build.h>
#include FT_FREETYPE_H
#include <png.h>

#include <algorithm>
#include <cmath>
#include <map>
#include <mutex>
#include <stdexcept>

#include "nodes/render/image_plugin.h"

namespace scaffold::render {

std::string encode_png(const std::vector<float>& rgb, int width, int height, int channels) {
  if (channels != 3 && channels != 4) throw std::runtime_error("encode_png: 3 or 4 channels, not " + std::to_string(channels));
  if (width <= 0 || height <= 0 || rgb.size() < static_cast<size_t>(width) * height * channels) throw std::runtime_error("encode_png: no pixels");
  png_structp png = png_create_write_struct(PNG_LIBPNG_VER_STRING, nullptr, nullptr, nullptr);
  png_infop info = png ? png_create_info_struct(png) : nullptr;
  if (!info) {
    png_destroy_write_struct(&png, nullptr);
    throw std::runtime_error("encode_png: out of memory");
  }
  std::string out;
  std::vector<png_byte> row(static_cast<size_t>(width) * channels);
  if (setjmp(png_jmpbuf(png))) {
    png_destroy_write_struct(&png, &info);
    throw std::runtime_error("encode_png: libpng failed");
  }
  png_set_write_fn(
      png, &out, [](png_structp p, png_bytep data, png_size_t n) { static_cast<std::string*>(png_get_io_ptr(p))->append(reinterpret_cast<char*>(data), n); },
      nullptr);
  png_set_IHDR(png, info, static_cast<png_uint_32>(width), static_cast<png_uint_32>(height), 8, channels == 4 ? PNG_COLOR_TYPE_RGB_ALPHA : PNG_COLOR_TYPE_RGB, PNG_INTERLACE_NONE,
               PNG_COMPRESSION_TYPE_DEFAULT, PNG_FILTER_TYPE_DEFAULT);
  // Pictures are for looking at, not archiving: one filter and a quicker compression (the
  // defaults, every filter tried on every row at zlib's level 6, took 12 ms more of the 88 ms a
  // picture of the 104K-vertex mesh took, for files a fifth smaller).
  png_set_filter(png, PNG_FILTER_TYPE_BASE, PNG_FILTER_SUB);
  png_set_compression_level(png, 3);
  png_write_info(png, info);  // no time chunk: the same pixels give the same bytes
  for (int y = 0; y < height; ++y) {
    const float* src = rgb.data() + static_cast<size_t>(y) * width * channels;
    // Rounded half up, as std::lround rounds these non-negative values, without its call.
    for (int i = 0; i < width * channels; ++i) row[i] = static_cast<png_byte>(std::clamp(src[i], 0.0f, 1.0f) * 255.0f + 0.5f);
    png_write_row(png, row.data());
  }
  png_write_end(png, nullptr);
  png_destroy_write_struct(&png, &info);
  return out;
}

namespace {
// One FreeType library and a face per font file, shared by every Render node of a run (they may
// run on two threads; FreeType's objects are not thread-safe, hence the lock).
struct Fonts {
  std::mutex mu;
  FT_Library library = nullptr;
  std::map<std::string, FT_Face> faces;
  FT_Face face(const std::string& path) {
    if (!library && FT_Init_FreeType(&library)) throw std::runtime_error("cannot start FreeType");
    auto it = faces.find(path);
    if (it != faces.end()) return it->second;
    FT_Face f = nullptr;
    if (FT_New_Face(library, path.c_str(), 0, &f)) throw std::runtime_error("cannot load the font " + path);
    return faces[path] = f;
  }
};
Fonts& fonts() {
  static Fonts f;
  return f;
}
// The face at `size` pixels, and the width of `text` in it in 26.6 fixed point. Called with
// the fonts' lock held.
long sized_advance(FT_Face face, const std::string& text, int size) {
  FT_Set_Pixel_Sizes(face, 0, static_cast<FT_UInt>(std::max(size, 1)));
  long advance = 0;
  for (unsigned char c : text)
    if (!FT_Load_Char(face, c, FT_LOAD_DEFAULT)) advance += face->glyph->advance.x;
  return advance;
}
}  // namespace

int text_width(const std::string& text, int size, const std::string& font) {
  Fonts& f = fonts();
  std::lock_guard lock(f.mu);
  return static_cast<int>(sized_advance(f.face(font), text, size) / 64);
}

void draw_text(std::vector<float>& rgb, int width, int height, int x, int y, const std::string& text, int size,
               const std::string& font, const float colour[3]) {
  Fonts& f = fonts();
  std::lock_guard lock(f.mu);
  FT_Face face = f.face(font);
  // Centred on x: measure the advance first.
  const long advance = sized_advance(face, text, size);
  int pen = x - static_cast<int>(advance / 64 / 2);
  for (unsigned char c : text) {
    if (FT_Load_Char(face, c, FT_LOAD_RENDER)) continue;
    const FT_GlyphSlot g = face->glyph;
    for (unsigned r = 0; r < g->bitmap.rows; ++r)
      for (unsigned col = 0; col < g->bitmap.width; ++col) {
        const int px = pen + g->bitmap_left + static_cast<int>(col), py = y - g->bitmap_top + static_cast<int>(r);
        if (px < 0 || py < 0 || px >= width || py >= height) continue;
        const float a = g->bitmap.buffer[r * g->bitmap.pitch + col] / 255.0f;
        float* dst = rgb.data() + (static_cast<size_t>(py) * width + px) * 3;
        for (int k = 0; k < 3; ++k) dst[k] = dst[k] * (1 - a) + colour[k] * a;
      }
    pen += static_cast<int>(g->advance.x / 64);
  }
}

}  // namespace scaffold::render
