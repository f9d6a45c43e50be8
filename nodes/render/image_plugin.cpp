// scaffold — render library. SPDX-License-Identifier: MIT
// The image plugin itself: the only code that includes OpenImageIO (see image_plugin.h).
#include <OpenImageIO/filesystem.h>
#include <OpenImageIO/imagebuf.h>
#include <OpenImageIO/imagebufalgo.h>
#include <OpenImageIO/imageio.h>

#include <algorithm>
#include <cctype>
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <memory>
#include <string>

#include "nodes/render/image_plugin.h"

namespace {
char* error(const std::string& s) { return strdup(s.c_str()); }

// What OpenImageIO says, as one line: its lines joined by "; ", a line it repeats said once with
// how many times, and no more than a few hundred characters of it in all. (Its Photoshop reader,
// given a damaged layer record, said "Read error: hit end of file" 130,000 times: 3.6 MB of it
// ended up in scaffold's error message.)
std::string one_line(const std::string& text) {
  std::string out, last;
  size_t times = 0;
  auto flush = [&] {
    if (times == 0) return;
    out += (out.empty() ? "" : "; ") + last + (times > 1 ? " (" + std::to_string(times) + " times)" : "");
  };
  for (size_t at = 0; at <= text.size();) {
    const size_t end = std::min(text.find('\n', at), text.size());
    const std::string line = text.substr(at, end - at);
    at = end + 1;
    if (line.empty()) continue;
    if (times > 0 && line == last) {
      ++times;
      continue;
    }
    flush();
    last = line, times = 1;
    if (out.size() > 400) break;
  }
  flush();
  if (out.size() > 500) out = out.substr(0, 480) + "...";
  return out;
}

// Colours as the file stores them, not multiplied by their alpha (OpenImageIO's default for PNG
// and Targa): a texture's translucent texels keep their colour through a PNG written from them,
// and the renderer and a sketch's paper blend by alpha themselves.
const OIIO::ImageSpec& as_stored() {
  static const OIIO::ImageSpec config = [] {
    OIIO::ImageSpec c;
    c.attribute("oiio:UnassociatedAlpha", 1);
    return c;
  }();
  return config;
}

// The reader for a file: the format its first bytes say, where they are a common format's
// signature (so that a PNG saved as .jpg still reads), else the one its extension names.
// Chosen here because OpenImageIO, given a file the reader for its extension refuses, tries every
// reader it has in turn, and some abort the process on what they are given (found by fuzzing: a
// damaged .psd reached the RLA reader, which failed an assertion).
std::string format_of(const unsigned char* b, size_t n, const std::string& name) {
  auto starts = [&](const char* magic, size_t at = 0) {
    const size_t len = std::strlen(magic);
    return n >= at + len && std::memcmp(b + at, magic, len) == 0;
  };
  if (starts("\x89PNG")) return "png";
  if (n >= 3 && b[0] == 0xff && b[1] == 0xd8 && b[2] == 0xff) return "jpeg";
  if (n >= 4 && ((b[0] == 'I' && b[1] == 'I' && b[2] == '*' && b[3] == 0) || (b[0] == 'M' && b[1] == 'M' && b[2] == 0 && b[3] == '*')))
    return "tiff";
  if (starts("GIF8")) return "gif";
  if (starts("8BPS")) return "psd";
  if (starts("RIFF") && starts("WEBP", 8)) return "webp";
  if (starts("ftyp", 4)) return "heif";
  if (starts("BM")) return "bmp";
  const size_t dot = name.rfind('.');
  std::string extension = dot == std::string::npos ? "" : name.substr(dot + 1);
  for (char& c : extension) c = static_cast<char>(std::tolower(static_cast<unsigned char>(c)));
  return extension;
}

// Opens `path` with that reader alone (`head`: its first `n` bytes; `proxy`, where the bytes are in
// memory). Null where it cannot, with `why` saying so: the reader's own error.
std::unique_ptr<OIIO::ImageInput> open_input(const std::string& path, const unsigned char* head, size_t n, std::string& why,
                                             OIIO::Filesystem::IOProxy* proxy = nullptr, const OIIO::ImageSpec* with = nullptr) {
  const std::string format = format_of(head, n, path);
  const OIIO::ImageSpec& config = with ? *with : as_stored();
  auto in = format.empty() ? nullptr : OIIO::ImageInput::create(format, false, &config, proxy);
  if (!in) {
    why = "not an image format that is read" + (format.empty() ? std::string() : " ('" + format + "')");
    OIIO::geterror();  // cleared: said here
    return nullptr;
  }
  if (proxy) in->set_ioproxy(proxy);
  OIIO::ImageSpec spec;
  if (!in->open(path, spec, config)) {
    why = one_line(in->geterror());  // "Read error: hit end of file; failed to open ..."
    if (why.empty()) why = "the " + format + " reader cannot read it";
    return nullptr;
  }
  return in;
}

// A file's first bytes, for format_of.
size_t head_of(const char* path, unsigned char (&head)[16]) {
  FILE* f = std::fopen(path, "rb");
  if (!f) return 0;
  const size_t n = std::fread(head, 1, sizeof head, f);
  std::fclose(f);
  return n;
}
}  // namespace

extern "C" {

namespace {
// Reads the pixels of an opened image's `subimage` (the one it is at) as floats.
char* read_opened(OIIO::ImageInput* in, float** pixels, int* width, int* height, int* channels, int* alpha, int subimage = 0) {
  const OIIO::ImageSpec spec = in->spec();
  *width = spec.width, *height = spec.height, *channels = spec.nchannels, *alpha = spec.alpha_channel;
  if (spec.width <= 0 || spec.height <= 0 || spec.nchannels <= 0) return error("the image is empty");
  // A reader may give an alpha channel past the last one (OpenImageIO 2.4's GIF reader says 4 of
  // RGBA's 0-3), which would read the next pixel's red as this one's alpha: take the channel
  // named as alpha, or none.
  if (*alpha < 0 || *alpha >= spec.nchannels) {
    *alpha = -1;
    for (int c = 0; c < spec.nchannels && c < static_cast<int>(spec.channelnames.size()); ++c)
      if (spec.channelnames[c] == "A" || spec.channelnames[c] == "a" || spec.channelnames[c] == "Alpha") *alpha = c;
  }
  // A damaged header can claim billions of pixels (a DDS fuzzed to 2 x 1.7 billion): said, not
  // allocated. 2^28 pixels is a 16K x 16K texture, or a scan at 1,200 dpi of a page twice A3.
  if (static_cast<double>(spec.width) * spec.height * std::max(1, spec.depth) > double(1 << 28))
    return error("the image says it is " + std::to_string(spec.width) + " x " + std::to_string(spec.height) +
                 " pixels, more than can be read (at most 268 million; is the file damaged?)");
  const size_t n = static_cast<size_t>(spec.width) * spec.height * spec.nchannels;
  *pixels = static_cast<float*>(std::malloc(n * sizeof(float)));
  if (!*pixels) return error("not enough memory for its " + std::to_string(spec.width) + " x " + std::to_string(spec.height) + " pixels");
  if (!in->read_image(subimage, 0, 0, spec.nchannels, OIIO::TypeDesc::FLOAT, *pixels)) {
    std::free(*pixels);
    *pixels = nullptr;
    return error(one_line(in->geterror()));
  }
  in->close();
  return nullptr;
}
}  // namespace

namespace {
// Turns pixels just read upright as their EXIF orientation says (a phone stores a photo as its
// sensor saw it, with 6 in its Orientation for "turn it a quarter clockwise", which every viewer
// applies; a scanner's TIFF may say so too).
char* upright(int orientation, float** pixels, int* width, int* height, int channels) {
  if (orientation < 2 || orientation > 8) return nullptr;
  OIIO::ImageSpec as_read(*width, *height, channels, OIIO::TypeDesc::FLOAT);
  as_read.attribute("Orientation", orientation);
  const OIIO::ImageBuf stored(as_read, *pixels);
  const OIIO::ImageBuf shown = OIIO::ImageBufAlgo::reorient(stored);
  const OIIO::ImageSpec& spec = shown.spec();
  float* turned = shown.has_error()
                      ? nullptr
                      : static_cast<float*>(std::malloc(static_cast<size_t>(spec.width) * spec.height * spec.nchannels * sizeof(float)));
  if (!turned || !shown.get_pixels(shown.roi(), OIIO::TypeDesc::FLOAT, turned)) {
    std::free(turned);
    std::free(*pixels);
    *pixels = nullptr;
    return error("cannot turn the image upright: " + one_line(shown.geterror()));
  }
  std::free(*pixels);
  *pixels = turned, *width = spec.width, *height = spec.height;
  return nullptr;
}
}  // namespace

const char* scaffold_image_layout() { return SCAFFOLD_IMAGE_PLUGIN_HASH; }

char* scaffold_image_read(const char* path, float** pixels, int* width, int* height, int* channels, int* alpha) {
  unsigned char head[16];
  std::string why;
  auto in = open_input(path, head, head_of(path, head), why);
  if (!in) return error(why);
  const int orientation = in->spec().get_int_attribute("Orientation", 1);
  if (char* failed = read_opened(in.get(), pixels, width, height, channels, alpha)) return failed;
  return upright(orientation, pixels, width, height, *channels);
}

char* scaffold_image_read_subimage(const char* path, int subimage, int turn, float** pixels, int* width, int* height, int* channels,
                                   int* alpha, int* x, int* y) {
  unsigned char head[16];
  std::string why;
  auto in = open_input(path, head, head_of(path, head), why);
  if (!in) return error(why);
  OIIO::ImageSpec spec;
  if (!in->seek_subimage(subimage, 0, spec)) return error("it has no subimage " + std::to_string(subimage));
  *x = spec.x, *y = spec.y;
  // A layer with no pixels (a Photoshop group's start or end) is empty, not an error.
  if (spec.width <= 0 || spec.height <= 0) {
    *pixels = nullptr, *width = *height = 0, *channels = spec.nchannels, *alpha = -1;
    return nullptr;
  }
  const int orientation = spec.get_int_attribute("Orientation", 1);
  if (char* failed = read_opened(in.get(), pixels, width, height, channels, alpha, subimage)) return failed;
  return turn ? upright(orientation, pixels, width, height, *channels) : nullptr;
}

char* scaffold_image_count(const char* path, int* subimages) {
  unsigned char head[16];
  std::string why;
  auto in = open_input(path, head, head_of(path, head), why);
  if (!in) return error(why);
  OIIO::ImageSpec spec;
  *subimages = 1;
  while (in->seek_subimage(*subimages, 0, spec)) ++*subimages;
  return nullptr;
}

char* scaffold_image_decode(const void* bytes, size_t size, const char* extension, float** pixels, int* width, int* height, int* channels,
                            int* alpha) {
  OIIO::Filesystem::IOMemReader memory(bytes, size);
  // The bytes go to the reader through its configuration: OpenImageIO 2.4 passes the proxy given
  // beside a configuration to no reader.
  OIIO::ImageSpec config = as_stored();
  OIIO::Filesystem::IOProxy* proxy = &memory;
  config.attribute("oiio:ioproxy", OIIO::TypeDesc::PTR, &proxy);
  std::string why;
  auto in = open_input(std::string("image") + extension, static_cast<const unsigned char*>(bytes), size, why, &memory, &config);
  if (!in) return error(why);
  return read_opened(in.get(), pixels, width, height, channels, alpha);
}

void scaffold_image_free(void* p) { std::free(p); }
}
