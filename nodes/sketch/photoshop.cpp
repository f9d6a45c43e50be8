// scaffold — sketch library. SPDX-License-Identifier: MIT
// Photoshop documents as sketches (photoshop.h). OpenImageIO reads the picture of the layers
// together, and each layer's pixels with where they sit (its subimages 1, 2, ... from the bottom);
// what decides whether and how a layer is shown comes from the layer records, read here.
#include "nodes/sketch/photoshop.h"

#include <algorithm>
#include <cstdint>
#include <fstream>
#include <map>
#include <zlib.h>
#include <set>
#include <stdexcept>
#include <vector>

namespace scaffold::sketch {
namespace {

// By hand: OpenImageIO gives a layer's pixels, name and place, but none of its visibility,
// opacity, blend mode, group or masks. ImageMagick reads a layer's visibility, opacity and blend
// mode, but not the groups that hide or fade whole stacks of layers, nor their masks; a second
// image library for what OpenImageIO leaves is more than these fixed fields of each layer record,
// laid out in Adobe's "Photoshop File Formats Specification", read here.
class Reader {
 public:
  Reader(const std::string& path) : path_(path), in_(path, std::ios::binary) {
    if (!in_) throw std::runtime_error(path + ": cannot open the file");
  }
  uint64_t size() {
    const auto here = in_.tellg();
    in_.seekg(0, std::ios::end);
    const auto end = in_.tellg();
    in_.seekg(here);
    return static_cast<uint64_t>(end);
  }
  uint64_t number(int bytes) {
    unsigned char b[8];
    if (!in_.read(reinterpret_cast<char*>(b), bytes)) damaged();
    uint64_t v = 0;
    for (int i = 0; i < bytes; ++i) v = v << 8 | b[i];
    return v;
  }
  int32_t signed32() { return static_cast<int32_t>(number(4)); }
  std::string text(size_t n) {
    std::string s(n, '\0');
    if (n && !in_.read(s.data(), static_cast<std::streamsize>(n))) damaged();
    return s;
  }
  uint64_t at() { return static_cast<uint64_t>(in_.tellg()); }
  void seek(uint64_t to) {
    if (!in_.seekg(static_cast<std::streamoff>(to))) damaged();
  }
  void skip(uint64_t n) { seek(at() + n); }
  [[noreturn]] void damaged() {
    throw std::runtime_error(path_ + ": the Photoshop file is cut short or damaged (its layers cannot be read); export a PNG");
  }

 private:
  std::string path_;
  std::ifstream in_;
};

// A layer's mask (its channel -2): where it hides the layer, 0 hiding and 255 showing, within its
// box on the canvas, and its default beyond it.
struct Mask {
  bool on = false;
  bool plain = true;  // no density or feather applied to it (which are not read)
  int top = 0, left = 0, bottom = 0, right = 0, outside = 255;
  std::vector<uint8_t> values;  // decoded (read_mask) when its layer is composited
};

struct Record {
  std::string name;
  int top = 0, left = 0, bottom = 0, right = 0;
  std::string blend = "norm";
  int opacity = 255, fill = 255, clipping = 0;
  bool hidden = false, vector_masked = false, adjustment = false;
  int section = 0;  // 1, 2: a group's own record (open, closed), above its layers; 3: below them
  Mask mask;
  std::vector<std::pair<int, uint64_t>> channels;  // each channel's id and length, in the order of their data
  uint64_t data = 0;                               // where its channels' data begins in the file
};

// Adobe's limit on a document's or a layer's side, in pixels: 30,000 in a .psd, 300,000 in a
// .psb. Beyond it a header or a layer record is damaged.
int64_t most_a_side(bool large) { return large ? 300000 : 30000; }

struct Document {
  bool composite = true;  // resource 1057's "has real merged data"; true where it is not said
  bool large = false;     // a .psb: row lengths in 4 bytes
  int width = 0, height = 0;
  uint64_t bytes = 0;     // the file's size
  std::vector<Record> layers;  // from the bottom; layer i is OpenImageIO's subimage i + 1
};

// A layer's Unicode name (UTF-16, big-endian) in UTF-8. (By hand: the standard library's
// converters between them are deprecated, and this is a few lines.)
std::string utf8(Reader& in, uint64_t units) {
  std::string out;
  for (uint64_t i = 0; i < units; ++i) {
    uint32_t c = static_cast<uint32_t>(in.number(2));
    if (c >= 0xd800 && c < 0xdc00 && i + 1 < units) ++i, c = 0x10000 + ((c - 0xd800) << 10) + (static_cast<uint32_t>(in.number(2)) - 0xdc00);
    if (c == 0) break;
    const int n = c < 0x80 ? 1 : c < 0x800 ? 2 : c < 0x10000 ? 3 : 4;
    static const uint32_t lead[] = {0, 0, 0xc0, 0xe0, 0xf0};
    out += static_cast<char>(n == 1 ? c : lead[n] | c >> 6 * (n - 1));
    for (int k = n - 2; k >= 0; --k) out += static_cast<char>(0x80 | (c >> 6 * k & 0x3f));
  }
  return out;
}

Document read_document(const std::string& path) {
  Reader in(path);
  Document d;
  d.bytes = in.size();
  if (in.text(4) != "8BPS") throw std::runtime_error(path + ": not a Photoshop file (it does not begin with 8BPS)");
  const int version = static_cast<int>(in.number(2));  // 1: .psd, 2: .psb, whose lengths are wider
  in.skip(8);                                          // reserved; the channel count
  d.height = static_cast<int>(in.number(4)), d.width = static_cast<int>(in.number(4));
  // A damaged header beyond Adobe's limits is said here, before OpenImageIO makes room for its
  // picture (found by fuzzing: a 12 KB file said 240 x 852,128, and 3.3 GB were taken and 11 s
  // spent before the read failed).
  const int64_t most = most_a_side(version == 2);
  if (d.width < 1 || d.height < 1 || d.width > most || d.height > most)
    throw std::runtime_error(path + ": the Photoshop document says it is " + std::to_string(d.width) + " x " + std::to_string(d.height) +
                             " pixels, beyond what a " + (version == 2 ? ".psb" : ".psd") + " holds (" + (version == 2 ? "300,000" : "30,000") +
                             " a side); is the file damaged?");
  in.skip(4);                 // depth, colour mode
  in.skip(in.number(4));      // colour mode data
  const uint64_t resources = in.number(4), resources_end = in.at() + resources;
  while (in.at() + 12 <= resources_end) {
    if (in.text(4) != "8BIM") break;
    const uint64_t id = in.number(2), name = in.number(1);
    in.skip(name + (name % 2 == 0));  // a Pascal name, its length byte included, padded to even
    const uint64_t length = in.number(4), next = in.at() + length + length % 2;
    if (id == 1057 && length >= 5) in.skip(4), d.composite = in.number(1) != 0;
    in.seek(next);
  }
  in.seek(resources_end);
  const int wide = version == 2 ? 8 : 4;
  d.large = version == 2;
  if (in.number(wide) == 0) return d;  // no layer and mask section
  if (in.number(wide) == 0) return d;  // no layers
  const int count = std::abs(static_cast<int16_t>(in.number(2)));  // negative: the first alpha is the merged one's
  static const std::set<std::string> adjustments{"SoCo", "GdFl", "PtFl", "brit", "levl", "curv", "expA", "vibA", "hue ", "hue2", "blnc",
                                                 "blwh", "phfl", "mixr", "clrL", "nvrt", "post", "thrs", "grdm", "selc"};
  // The blocks whose length a large document gives in 8 bytes.
  static const std::set<std::string> long_blocks{"LMsk", "Lr16", "Lr32", "Layr", "Mt16", "Mt32", "Mtrn", "Alph",
                                                 "FMsk", "lnk2", "FEid", "FXid", "PxSD", "lnkE", "pths"};
  for (int i = 0; i < count; ++i) {
    Record r;
    r.top = in.signed32(), r.left = in.signed32(), r.bottom = in.signed32(), r.right = in.signed32();
    for (uint64_t c = 0, n = in.number(2); c < n; ++c) {
      const int id = static_cast<int16_t>(in.number(2));
      r.channels.emplace_back(id, in.number(wide));
    }
    if (in.text(4) != "8BIM") in.damaged();
    r.blend = in.text(4);
    r.opacity = static_cast<int>(in.number(1)), r.clipping = static_cast<int>(in.number(1));
    r.hidden = (in.number(1) & 2) != 0;  // the flags' bit 1 set: hidden (the specification's "visible" is inverted)
    in.skip(1);
    const uint64_t extra = in.number(4), extra_end = in.at() + extra;
    const uint64_t mask = in.number(4), mask_end = in.at() + mask;
    if (mask >= 20) {
      Mask& m = r.mask;
      m.top = in.signed32(), m.left = in.signed32(), m.bottom = in.signed32(), m.right = in.signed32();
      m.outside = static_cast<int>(in.number(1));
      const uint64_t flags = in.number(1);
      m.on = (flags & 2) == 0;      // bit 1: disabled
      m.plain = (flags & 16) == 0;  // bit 4: density or feather follow
    }
    in.seek(mask_end);
    in.skip(in.number(4));  // blending ranges
    const uint64_t name = in.number(1);
    r.name = in.text(name);
    in.skip((4 - (name + 1) % 4) % 4);  // padded to a multiple of 4, its length byte included
    while (in.at() + 12 <= extra_end) {
      const std::string signature = in.text(4), key = in.text(4);
      if (signature != "8BIM" && signature != "8B64") break;
      const uint64_t length = in.number(version == 2 && long_blocks.count(key) ? 8 : 4), next = in.at() + length;
      if (next > extra_end) break;
      if ((key == "lsct" || key == "lsdk") && length >= 4) r.section = static_cast<int>(in.number(4));  // lsdk: a nested group, in some versions
      else if (key == "luni" && length >= 4) r.name = utf8(in, std::min<uint64_t>(in.number(4), (length - 4) / 2));
      else if (key == "iOpa" && length >= 1) r.fill = static_cast<int>(in.number(1));
      else if ((key == "vmsk" || key == "vsms") && length >= 8) in.skip(4), r.vector_masked = (in.number(4) & 2) == 0;
      else if (adjustments.count(key)) r.adjustment = true;
      in.seek(next);
    }
    in.seek(extra_end);
    d.layers.push_back(std::move(r));
  }
  // The channels' data follows the records, layer by layer, each channel's length as its record says.
  uint64_t at = in.at();
  for (Record& r : d.layers) {
    r.data = at;
    for (const auto& [id, length] : r.channels) at += length;
  }
  return d;
}

// A layer's mask values, decoded from its channel -2 as Photoshop compresses channels: raw,
// PackBits rows (each row's length first), or zlib, with or without each row's differences.
// (By hand for the same reason as the records: OpenImageIO leaves the mask out.)
Mask read_mask(const std::string& path, const Document& d, const Record& r) {
  Mask m = r.mask;
  const int w = m.right - m.left, h = m.bottom - m.top;
  if (w <= 0 || h <= 0) return m;
  uint64_t at = r.data, length = 0;
  for (const auto& [id, n] : r.channels) {
    if (id == -2) {
      length = n;
      break;
    }
    at += n;
  }
  Reader in(path);
  if (length < 2 || static_cast<double>(w) * h > double(1 << 28)) in.damaged();
  in.seek(at);
  const int compression = static_cast<int>(in.number(2));
  const size_t size = static_cast<size_t>(w) * h;
  m.values.assign(size, 0);
  if (compression == 0) {
    const std::string raw = in.text(size);
    std::copy(raw.begin(), raw.end(), m.values.begin());
  } else if (compression == 1) {
    std::vector<uint64_t> rows(h);
    for (auto& n : rows) n = in.number(d.large ? 4 : 2);
    for (int y = 0; y < h; ++y) {
      const std::string row = in.text(rows[y]);
      size_t x = 0, i = 0;
      while (i < row.size() && x < static_cast<size_t>(w)) {
        const int n = static_cast<int8_t>(row[i++]);
        if (n >= 0)  // n + 1 bytes as they are
          for (int k = 0; k <= n && i < row.size() && x < static_cast<size_t>(w); ++k) m.values[y * static_cast<size_t>(w) + x++] = row[i++];
        else if (n > -128 && i < row.size())  // the next byte 1 - n times
          for (int k = 0; k < 1 - n && x < static_cast<size_t>(w); ++k) m.values[y * static_cast<size_t>(w) + x++] = row[i];
        if (n < 0 && n > -128) ++i;
      }
    }
  } else if (compression == 2 || compression == 3) {
    const std::string packed = in.text(length - 2);
    uLongf out = size;
    if (uncompress(m.values.data(), &out, reinterpret_cast<const Bytef*>(packed.data()), packed.size()) != Z_OK || out != size) in.damaged();
    if (compression == 3)
      for (int y = 0; y < h; ++y)
        for (int x = 1; x < w; ++x) m.values[y * static_cast<size_t>(w) + x] += m.values[y * static_cast<size_t>(w) + x - 1];
  } else {
    in.damaged();
  }
  return m;
}

// The picture, premultiplied RGBA, as its layers are composited onto it.
struct Canvas {
  int width, height;
  std::vector<float> rgba;  // premultiplied
  Canvas(int w, int h) : width(w), height(h), rgba(static_cast<size_t>(w) * h * 4, 0.0f) {}
};

// Photoshop's separable blend modes, of the colour below and the colour laid over it.
float blend(const std::string& mode, float below, float over) {
  if (mode == "mul ") return below * over;
  if (mode == "scrn") return below + over - below * over;
  if (mode == "dark") return std::min(below, over);
  if (mode == "lite") return std::max(below, over);
  return over;  // "norm"
}

// A blend mode as Photoshop's Layers panel names it.
std::string mode_name(const std::string& key) {
  static const std::map<std::string, std::string> names{
      {"diss", "Dissolve"},     {"idiv", "Color Burn"},    {"lbrn", "Linear Burn"}, {"dkCl", "Darker Color"}, {"div ", "Color Dodge"},
      {"lddg", "Linear Dodge"}, {"lgCl", "Lighter Color"}, {"over", "Overlay"},     {"sLit", "Soft Light"},   {"hLit", "Hard Light"},
      {"vLit", "Vivid Light"},  {"lLit", "Linear Light"},  {"pLit", "Pin Light"},   {"hMix", "Hard Mix"},     {"diff", "Difference"},
      {"smud", "Exclusion"},    {"fsub", "Subtract"},      {"fdiv", "Divide"},      {"hue ", "Hue"},          {"sat ", "Saturation"},
      {"colr", "Color"},        {"lum ", "Luminosity"}};
  const auto it = names.find(key);
  return it != names.end() ? it->second : "'" + key + "'";
}

bool blendable(const std::string& mode) { return mode == "norm" || mode == "mul " || mode == "scrn" || mode == "dark" || mode == "lite"; }

// Lays straight (not premultiplied) RGBA pixels, `w` x `h` at (x, y), over the canvas at `alpha`
// times their own, in `mode` (the W3C's compositing of a blend mode: where the canvas is clear the
// layer's own colour, where it is opaque the blend).
void lay(Canvas& c, const float* px, int w, int h, int channels, int alpha_channel, int x, int y, float alpha, const std::string& mode,
         bool premultiplied = false, const Mask* mask = nullptr) {
  for (int row = std::max(0, -y); row < h && y + row < c.height; ++row)
    for (int col = std::max(0, -x); col < w && x + col < c.width; ++col) {
      const float* p = px + (static_cast<size_t>(row) * w + col) * channels;
      float a = alpha * (alpha_channel >= 0 ? std::clamp(p[alpha_channel], 0.0f, 1.0f) : 1.0f);
      if (mask && mask->on) {
        const int mx = x + col - mask->left, my = y + row - mask->top;
        const bool in = mx >= 0 && my >= 0 && mx < mask->right - mask->left && my < mask->bottom - mask->top;
        a *= (in ? mask->values[static_cast<size_t>(my) * (mask->right - mask->left) + mx] : mask->outside) / 255.0f;
      }
      if (a <= 0) continue;
      float* q = &c.rgba[(static_cast<size_t>(y + row) * c.width + x + col) * 4];
      const float below_alpha = q[3];
      for (int k = 0; k < 3; ++k) {
        const float stored = p[channels >= 3 ? k : 0];
        const float over = std::clamp(premultiplied ? stored / p[alpha_channel] : stored, 0.0f, 1.0f);
        const float below = below_alpha > 0 ? q[k] / below_alpha : 0.0f;
        q[k] = a * (1 - below_alpha) * over + a * below_alpha * blend(mode, below, over) + (1 - a) * q[k];
      }
      q[3] = a + below_alpha * (1 - a);
    }
}

class Compositor {
 public:
  Compositor(const std::string& path, const Document& d) : path_(path), d_(d), end_of_(d.layers.size(), 0) {
    // Each group's layers lie between its lower record (3) and its own (1 or 2), above them.
    std::vector<size_t> open;
    for (size_t i = 0; i < d.layers.size(); ++i) {
      const int s = d.layers[i].section;
      if (s == 3) open.push_back(i);
      if ((s == 1 || s == 2) && !open.empty()) end_of_[open.back()] = i, open.pop_back();
    }
    if (!open.empty()) throw std::runtime_error(path + ": the Photoshop file's layer groups do not nest (is it damaged?); export a PNG");
  }

  // Paints layers `from` up to (not including) `to` onto `c`; `shown`, whether they are seen.
  void paint(size_t from, size_t to, Canvas& c, bool shown) {
    for (size_t i = from; i < to; ++i) {
      const Record& r = d_.layers[i];
      if (r.section == 3) {
        const size_t end = end_of_[i];
        const Record& group = d_.layers[end];
        const bool seen = shown && !group.hidden;
        if (seen) check(group, true);
        if (group.blend == "pass" && group.opacity == 255) {
          paint(i + 1, end, c, seen);  // passes through: its layers blend with what is below it
        } else if (group.blend == "pass") {
          Canvas through = c;
          paint(i + 1, end, through, seen);
          if (seen)
            for (size_t k = 0; k < c.rgba.size(); ++k) c.rgba[k] += group.opacity / 255.0f * (through.rgba[k] - c.rgba[k]);
        } else {
          Canvas own(c.width, c.height);
          paint(i + 1, end, own, seen);
          if (seen) lay(c, own.rgba.data(), c.width, c.height, 4, 3, 0, 0, group.opacity / 255.0f, group.blend, true);
        }
        i = end;
        continue;
      }
      if (!shown || r.hidden || r.section != 0 || r.right <= r.left || r.bottom <= r.top) continue;
      check(r, false);
      int x = 0, y = 0;
      const render::Image layer = render::read_subimage(path_, static_cast<int>(i) + 1, &x, &y, false);
      if (layer.pixels.empty()) continue;
      const Mask mask = r.mask.on ? read_mask(path_, d_, r) : Mask{};
      lay(c, layer.pixels.data(), layer.width, layer.height, layer.channels, layer.alpha, x, y, r.opacity / 255.0f * (r.fill / 255.0f),
          r.blend, false, &mask);
    }
  }

 private:
  // A shown layer must be one composited here, or it would be read as Photoshop does not show it.
  void check(const Record& r, bool group) const {
    std::string what;
    if (r.vector_masked) what = "has a vector mask, which is not read";
    else if (r.mask.on && (group || !r.mask.plain))
      what = group ? "has a layer mask, which is not read on a group" : "has a layer mask with density or feather, which is not read";
    else if (r.clipping != 0) what = "is clipped to the layer below it (a clipping mask), which is not read";
    else if (r.adjustment) what = "is an adjustment or fill layer, which is not read";
    else if (!blendable(r.blend) && !(group && r.blend == "pass"))
      what = "blends in the mode " + mode_name(r.blend) + ", which is not read (Normal, Multiply, Screen, Darken and Lighten are)";
    if (what.empty()) return;
    throw std::runtime_error(path_ + ": " + (group ? "group" : "layer") + " \"" + r.name + "\" " + what +
                             "; the file has no picture of its layers together, which Photoshop saves with Maximize Compatibility on: "
                             "save it so, hide or merge that " + (group ? "group" : "layer") + ", or export a PNG");
  }

  const std::string& path_;
  const Document& d_;
  std::vector<size_t> end_of_;
};

bool one_tone(const render::Image& image) {
  const size_t n = image.pixels.size();
  for (size_t i = static_cast<size_t>(image.channels); i < n; ++i)
    if (std::abs(image.pixels[i] - image.pixels[i % image.channels]) > 0.5f / 255) return false;
  return true;
}

}  // namespace

render::Image read_photoshop(const std::string& path) {
  const Document d = read_document(path);
  const bool layers = std::any_of(d.layers.begin(), d.layers.end(), [](const Record& r) { return r.section == 0 && r.right > r.left; });
  render::Image merged;
  if (d.composite || !layers) {
    merged = render::read_image(path);
    // Some programs write a blank picture without saying so: a blank one beside layers is not it.
    if (!layers || !one_tone(merged)) return merged;
  }
  // As the image plugin bounds what it reads: 2^28 pixels, a page twice A3 at 1,200 dpi.
  if (d.width <= 0 || d.height <= 0 || static_cast<double>(d.width) * d.height > double(1 << 28))
    throw std::runtime_error(path + ": the Photoshop document says it is " + std::to_string(d.width) + " x " + std::to_string(d.height) +
                             " pixels, more than can be composited (at most 268 million; is the file damaged?)");
  // Each layer within Adobe's limits and its pixels within the file, before any is read: a damaged
  // record (a box of negative or millions of pixels) made OpenImageIO take gigabytes and many
  // seconds before it failed (found by fuzzing: a 24 KB file, 6.4 GB and 18 s).
  const int64_t most = most_a_side(d.large);
  for (const Record& r : d.layers) {
    const int64_t w = int64_t(r.right) - r.left, h = int64_t(r.bottom) - r.top;
    uint64_t stored = 0;
    for (const auto& channel : r.channels) stored += channel.second;
    if (w < 0 || h < 0 || w > most || h > most || r.data > d.bytes || stored > d.bytes - r.data)
      throw std::runtime_error(path + ": the Photoshop file is cut short or damaged (its layers cannot be read); export a PNG");
  }
  Canvas canvas(d.width, d.height);
  Compositor compositor(path, d);
  compositor.paint(0, d.layers.size(), canvas, true);
  render::Image out;
  out.width = d.width, out.height = d.height, out.channels = 4, out.alpha = 3;
  out.pixels.resize(canvas.rgba.size());
  for (size_t i = 0; i < canvas.rgba.size(); i += 4) {
    const float a = canvas.rgba[i + 3];
    for (int k = 0; k < 3; ++k) out.pixels[i + k] = a > 0 ? std::clamp(canvas.rgba[i + k] / a, 0.0f, 1.0f) : 0.0f;
    out.pixels[i + 3] = std::clamp(a, 0.0f, 1.0f);
  }
  return out;
}

}  // namespace scaffold::sketch
