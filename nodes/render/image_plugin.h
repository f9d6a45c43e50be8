// scaffold — render library. SPDX-License-Identifier: MIT
// Images. Reading goes through OpenImageIO (any format a TD's scanned or painted sketch comes in),
// behind a plugin loaded on first use: linked into the executable, OpenImageIO pulls in OpenCV,
// ffmpeg, GDAL, OpenVDB and DCMTK, some 260 shared libraries and half a second at every start of
// `scaffold`. The plugin (libscaffold_image.so) is built beside the executable, and opened by the
// picture reader, a process of its own (image_reader.h), which the functions below ask. Writing
// PNG and drawing text, which every run that renders a picture does, use libpng and FreeType
// directly (png_text.cpp), so a rerun that only writes pictures never loads the plugin.
#pragma once

#include <cstddef>
#include <string>
#include <vector>

namespace scaffold::render {

struct Image {
  int width = 0, height = 0, channels = 0, alpha = -1;  // alpha: the alpha channel, or -1
  std::vector<float> pixels;                            // row-major from the top, channels interleaved
};

// Finds and opens one of scaffold's plugins (`file`, as libscaffold_image.so), built beside the
// executable: in $SCAFFOLD_PLUGIN_DIR, beside the executable or one folder up, in an installed
// tree's lib/scaffold (from bin/, as `cmake --install` lays it out), or where it was
// built. Returns the handle (and, in `where`, the file it opened), or nullptr with `failure`
// saying where it looked.
void* open_plugin(const std::string& file, std::string& failure, std::string* where = nullptr);

// Reads any image OpenImageIO reads (through the plugin), turned upright as its EXIF orientation
// says (a phone's photo). Throws std::runtime_error naming the path.
Image read_image(const std::string& path);
// Reads subimage `index` of a file that holds several (a Photoshop document's layers are its
// subimages 1, 2, ... from the bottom up; 0 is the picture of them together), and where its pixels
// sit on the canvas (`x`, `y`, its top left corner); a multi-page TIFF's pages are its subimages
// 0, 1, .... A layer with no pixels reads as an empty image. With `upright`, turned as its EXIF
// orientation says, as read_image turns the first (a page); without, as stored (a layer, whose
// place is on the canvas as stored). Throws std::runtime_error naming the path.
Image read_subimage(const std::string& path, int index, int* x, int* y, bool upright);
// How many subimages a file holds (a TIFF's pages). Throws std::runtime_error naming the path.
int count_subimages(const std::string& path);
// Decodes an image file's bytes in memory (a material's PNG or JPEG texture); `extension` (".png",
// ".jpg") names the format. Throws std::runtime_error.
Image decode_image(const std::string& bytes, const std::string& extension);
// Encodes RGB (or, with `channels` 4, RGBA) float pixels (0..1, row 0 at the top) as PNG bytes;
// no timestamp, so the same pixels give the same bytes.
std::string encode_png(const std::vector<float>& rgb, int width, int height, int channels = 3);
// The width in pixels of `text` at `size`.
int text_width(const std::string& text, int size, const std::string& font);
// Draws text centred at (x, y) (its baseline y) into RGB float pixels.
void draw_text(std::vector<float>& rgb, int width, int height, int x, int y, const std::string& text, int size,
               const std::string& font, const float colour[3]);

}  // namespace scaffold::render

// The plugin's C entry points (stable names for dlsym). Each returns nullptr on success or an
// error message the caller frees with scaffold_image_free. scaffold_image_layout gives the hash
// of this header the plugin was built with, which scaffold checks first (CMakeLists.txt).
extern "C" {
const char* scaffold_image_layout();
char* scaffold_image_read(const char* path, float** pixels, int* width, int* height, int* channels, int* alpha);
char* scaffold_image_read_subimage(const char* path, int subimage, int turn, float** pixels, int* width, int* height, int* channels,
                                   int* alpha, int* x, int* y);
char* scaffold_image_count(const char* path, int* subimages);
char* scaffold_image_decode(const void* bytes, size_t size, const char* extension, float** pixels, int* width, int* height, int* channels,
                            int* alpha);
void scaffold_image_free(void* p);
}
