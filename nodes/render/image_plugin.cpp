// scaffold — render library. SPDX-License-Identifier: MIT
// The image plugin itself: the only code that includes OpenImageIO (see image_plugin.h).
#include <OpenImageIO/filesystem.h>
#include <OpenImageIO/imagebuf.h>
#include <OpenImageIO/imagebufalgo.h>
#include <OpenImageIO/imageio.h>

#include <cstdlib>
#include <cstring>
#include <string>

#include "nodes/render/image_plugin.h"

namespace {
char* error(const std::string& s) { return strdup(s.c_str()); }
}  // namespace

extern "C" {

char* scaffold_image_read(const char* path, float** pixels, int* width, int* height, int* channels, int* alpha) {
  auto in = OIIO::ImageInput::open(path);
  if (!in) return error(OIIO::geterror());
  const OIIO::ImageSpec spec = in->spec();
  *width = spec.width, *height = spec.height, *channels = spec.nchannels, *alpha = spec.alpha_channel;
  if (spec.width <= 0 || spec.height <= 0 || spec.nchannels <= 0) return error("the image is empty");
  const size_t n = static_cast<size_t>(spec.width) * spec.height * spec.nchannels;
  *pixels = static_cast<float*>(std::malloc(n * sizeof(float)));
  if (!in->read_image(0, 0, 0, spec.nchannels, OIIO::TypeDesc::FLOAT, *pixels)) {
    std::free(*pixels);
    *pixels = nullptr;
    return error(in->geterror());
  }
  in->close();
  return nullptr;
}

char* scaffold_image_png(const float* rgb, int width, int height, unsigned char** bytes, size_t* size) {
  std::vector<unsigned char> out;
  OIIO::Filesystem::IOVecOutput vec(out);
  OIIO::ImageSpec spec(width, height, 3, OIIO::TypeDesc::UINT8);
  auto io = OIIO::ImageOutput::create("out.png");
  if (!io) return error("OpenImageIO has no PNG writer");
  if (!io->supports("ioproxy") || !io->set_ioproxy(&vec)) return error("OpenImageIO's PNG writer cannot write to memory");
  if (!io->open("out.png", spec) || !io->write_image(OIIO::TypeDesc::FLOAT, rgb) || !io->close()) return error("PNG encoding failed: " + io->geterror());
  *size = out.size();
  *bytes = static_cast<unsigned char*>(std::malloc(out.size()));
  std::memcpy(*bytes, out.data(), out.size());
  return nullptr;
}

char* scaffold_image_text(float* rgb, int width, int height, int x, int y, const char* text, int size, const char* font,
                          const float* colour) {
  OIIO::ImageBuf buf(OIIO::ImageSpec(width, height, 3, OIIO::TypeDesc::FLOAT), rgb);  // wraps our pixels
  if (!OIIO::ImageBufAlgo::render_text(buf, x, y, text, size, font, OIIO::cspan<float>(colour, 3), OIIO::ImageBufAlgo::TextAlignX::Center))
    return error("cannot draw text with the font " + std::string(font) + ": " + buf.geterror());
  return nullptr;
}

void scaffold_image_free(void* p) { std::free(p); }
}
