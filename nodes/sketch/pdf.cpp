// scaffold — sketch library. SPDX-License-Identifier: MIT
// PDF sketches (pdf.h), from the page the PDF plugin reads (pdf_page.h).
#include "nodes/sketch/pdf.h"

#include <dlfcn.h>

#include <algorithm>
#include <iterator>
#include <cmath>
#include <cstdio>
#include <fstream>
#include <map>
#include <mutex>
#include <stdexcept>
#include <tuple>

#include "graph/atomic_file.h"
#include "nodes/sketch/pdf_page.h"
#include "nodes/sketch/svg.h"

namespace scaffold::sketch {
namespace {

struct Plugin {
  decltype(&scaffold_pdf_read) read = nullptr;
  decltype(&scaffold_pdf_write) write = nullptr;
  std::string failure;
};

const Plugin& plugin() {
  static std::once_flag once;
  static Plugin p;
  std::call_once(once, [] {
    std::string where;
    if (void* h = render::open_plugin("libscaffold_pdf.so", p.failure, &where)) {
      auto layout = reinterpret_cast<decltype(&scaffold_pdf_layout)>(dlsym(h, "scaffold_pdf_layout"));
      p.read = reinterpret_cast<decltype(p.read)>(dlsym(h, "scaffold_pdf_read"));
      p.write = reinterpret_cast<decltype(p.write)>(dlsym(h, "scaffold_pdf_write"));
      // The types pass as they are, so a plugin built from another pdf_page.h would misread them.
      if (!layout || std::string(layout()) != SCAFFOLD_PDF_PAGE_HASH)
        p.read = nullptr, p.failure = "the PDF plugin " + where + " is from another build of scaffold: rebuild it, or remove that stale copy";
      else if (!p.read || !p.write)
        p.read = nullptr, p.failure = "the PDF plugin lacks its entry points";
    }
  });
  return p;
}

PdfPage read_page(const std::string& path, int number) {
  if (!plugin().read) throw std::runtime_error(path + ": " + plugin().failure);
  PdfPage page;
  if (const char* error = plugin().read(path.c_str(), number, &page)) throw std::runtime_error(path + ": " + error);
  return page;
}

Polyline flatten(const PdfSubpath& s) {
  Polyline out;
  out.closed = s.closed;
  out.points.push_back(s.from);
  Vec2 at = s.from;
  for (const PdfSegment& seg : s.segments) {
    if (seg.curve) append_cubic(out.points, at, seg.c1, seg.c2, seg.to);
    else out.points.push_back(seg.to);
    at = seg.to;
  }
  // A closed subpath that ends where it began (as `re` and most closed curves do) lists that point once.
  if (out.closed && out.points.size() > 1 && glm::length(out.points.back() - out.points.front()) < 1e-9) out.points.pop_back();
  return out;
}

// The picture as the page shows it: its samples' columns and rows laid where the page puts them.
render::Image shown(const PdfPicture& p) {
  render::Image stored;
  if (p.format == "grey" || p.format == "rgb") {
    stored.width = p.width, stored.height = p.height, stored.channels = p.format == "grey" ? 1 : 3;
    stored.pixels.resize(p.bytes.size());
    for (size_t i = 0; i < p.bytes.size(); ++i) stored.pixels[i] = static_cast<unsigned char>(p.bytes[i]) / 255.0f;
  } else {
    stored = render::decode_image(p.bytes, p.format);
  }
  const bool turned = p.columns >= 2;  // columns run down or up: a quarter turn
  if ((p.columns >= 2) == (p.rows >= 2) || (p.columns == 0 && p.rows == 2)) return stored;  // as stored (or skewed past telling)
  render::Image out = stored;
  const int w = stored.width, h = stored.height, ch = stored.channels;
  out.width = turned ? h : w, out.height = turned ? w : h;
  for (int r = 0; r < h; ++r)
    for (int c = 0; c < w; ++c) {
      int x = 0, y = 0;
      for (const auto& [along, i, n] : {std::tuple{p.columns, c, w}, std::tuple{p.rows, r, h}}) {
        if (along == 0) x = i;
        if (along == 1) x = n - 1 - i;
        if (along == 2) y = i;
        if (along == 3) y = n - 1 - i;
      }
      std::copy_n(&stored.pixels[(static_cast<size_t>(r) * w + c) * ch], ch, &out.pixels[(static_cast<size_t>(y) * out.width + x) * ch]);
    }
  return out;
}

// The page's pictures as it shows them, one over another in the order drawn, at the resolution of
// the largest (a scanner may write its page as strips, one picture each): its own pixels where it
// is the only one.
render::Image page_picture(const PdfPage& page) {
  const PdfPicture& largest = *std::max_element(page.pictures.begin(), page.pictures.end(),
                                                [](const PdfPicture& a, const PdfPicture& b) { return a.area < b.area; });
  render::Image first = shown(largest);
  if (page.pictures.size() == 1) return first;
  // Pixels per point, from the largest; the canvas is the box the pictures cover together.
  const double scale = std::sqrt(static_cast<double>(first.width) * first.height / std::max(largest.area, 1e-9));
  Vec2 lo(1e300), hi(-1e300);
  for (const PdfPicture& p : page.pictures) lo = glm::min(lo, p.lo), hi = glm::max(hi, p.hi);
  const double cw = std::ceil((hi.x - lo.x) * scale), chh = std::ceil((hi.y - lo.y) * scale);
  if (!(cw >= 1 && chh >= 1) || cw * chh > double(1 << 28))
    throw std::runtime_error("its pictures together would be " + std::to_string(static_cast<long long>(cw)) + " x " +
                             std::to_string(static_cast<long long>(chh)) + " pixels");
  render::Image out;
  out.width = static_cast<int>(cw), out.height = static_cast<int>(chh), out.channels = 3;
  out.pixels.assign(static_cast<size_t>(out.width) * out.height * 3, 1.0f);  // white paper where none is drawn
  for (const PdfPicture& p : page.pictures) {
    const render::Image im = &p == &largest ? first : shown(p);
    const int x0 = static_cast<int>(std::lround((p.lo.x - lo.x) * scale)), y0 = static_cast<int>(std::lround((p.lo.y - lo.y) * scale));
    const int x1 = static_cast<int>(std::lround((p.hi.x - lo.x) * scale)), y1 = static_cast<int>(std::lround((p.hi.y - lo.y) * scale));
    for (int y = std::max(0, y0); y < std::min(out.height, y1); ++y)
      for (int x = std::max(0, x0); x < std::min(out.width, x1); ++x) {
        // Nearest sample: the strips of one scan share its resolution, so this copies them.
        const int sx = std::min(im.width - 1, static_cast<int>((x - x0 + 0.5) * im.width / std::max(1, x1 - x0)));
        const int sy = std::min(im.height - 1, static_cast<int>((y - y0 + 0.5) * im.height / std::max(1, y1 - y0)));
        const float* q = &im.pixels[(static_cast<size_t>(sy) * im.width + sx) * im.channels];
        const float a = im.alpha >= 0 ? q[im.alpha] : 1.0f;
        for (int k = 0; k < 3; ++k) {
          float& o = out.pixels[(static_cast<size_t>(y) * out.width + x) * 3 + k];
          o = a * q[im.channels >= 3 ? k : 0] + (1 - a) * o;
        }
      }
  }
  return out;
}

}  // namespace

bool is_pdf_sketch(const std::string& e) { return e == ".pdf" || e == ".ai"; }

PdfSketch read_pdf_sketch(const std::string& path, int number, std::vector<std::string>& warnings) {
  // Illustrator's own data without PDF compatibility is not a PDF; an .ai file that is one begins as one.
  char head[4] = {};
  if (graph::lower_extension(path) == ".ai" && (!std::ifstream(path, std::ios::binary).read(head, 4) || std::string(head, 4) != "%PDF"))
    throw std::runtime_error(path + ": an Illustrator file saved without \"Create PDF Compatible File\", which is not read: save it with that "
                                    "option on, or as SVG");
  const PdfPage page = read_page(path, number);
  if (page.pages == 0) throw std::runtime_error(path + ": the PDF has no pages");
  if (number > page.pages)
    throw std::runtime_error(path + ": the PDF has " + std::to_string(page.pages) + (page.pages == 1 ? " page" : " pages") +
                             "; there is no page " + std::to_string(number));
  if (page.pages > 1 && number == 1)
    warnings.push_back(path + ": the PDF has " + std::to_string(page.pages) + " pages; page 1 is read (LoadSketch's `page` reads another)");
  const std::string on = "page " + std::to_string(number);

  std::map<std::string, int> in_layer;
  for (const PdfPath& p : page.paths) ++in_layer[p.layer];
  PdfSketch out;
  const double tol = 1e-6 * std::max(page.width, page.height);
  for (const PdfPath& p : page.paths) {
    std::vector<Polyline> subpaths;
    for (const PdfSubpath& s : p.subpaths) subpaths.push_back(flatten(s));
    Vec2 lo(1e300), hi(-1e300);
    for (const auto& s : subpaths)
      for (const auto& q : s.points) lo = glm::min(lo, q), hi = glm::max(hi, q);
    char near[64];
    std::snprintf(near, sizeof near, " near (%.0f, %.0f) pt", (lo.x + hi.x) / 2, (lo.y + hi.y) / 2);
    const std::string what = p.annotation.empty() ? "path " : p.annotation + " annotation, path ";
    const std::string origin = path + ": " + on + ", " + what + std::to_string(p.index) + near;
    // A rectangle that is the page (an artboard's fill) is its background.
    if (subpaths.size() == 1 && subpaths[0].points.size() == 4 && glm::length(lo) <= 0.5 &&
        glm::length(hi - Vec2(page.width, page.height)) <= 0.5) {
      warnings.push_back(origin + ": covers the whole page; taken for its background, not an outline");
      continue;
    }
    // Shapes joined into one path (a compound path; Inkscape's Path > Combine, exported): each an
    // outline of its own, identified from the layout, as in an SVG.
    if (std::vector<Drawn> apart = combined_outlines(subpaths, origin, "shapes joined into one path", "", warnings); !apart.empty()) {
      std::move(apart.begin(), apart.end(), std::back_inserter(out.drawn));
      continue;
    }
    const Polyline& best = outline_subpath(subpaths);
    const bool again = std::any_of(out.drawn.begin(), out.drawn.end(), [&](const Drawn& d) {
      if (d.points.size() != best.points.size()) return false;
      for (size_t i = 0; i < d.points.size(); ++i)
        if (glm::length(d.points[i] - best.points[i]) > tol) return false;
      return true;
    });
    if (again) continue;  // the same shape painted again: its stroke after its fill
    if (subpaths.size() > 1) warnings.push_back(origin + ": has " + std::to_string(subpaths.size()) + " subpaths; only the largest is used");
    Drawn d;
    d.points = best.points;
    d.closed = best.closed;
    if (!p.comment.empty()) d.labels.push_back(p.comment);  // an annotation's comment, as a shape's own name
    if (!p.layer.empty() && in_layer[p.layer] == 1) d.labels.push_back(p.layer);
    d.origin = origin;
    out.drawn.push_back(std::move(d));
  }
  auto hidden_layers = [&] {
    std::string which;
    for (const auto& l : page.hidden_layers) which += (which.empty() ? "" : ", ") + (l.empty() ? std::string("(unnamed)") : "\"" + l + "\"");
    return which;
  };
  if (!out.drawn.empty()) {
    if (!page.hidden_layers.empty())
      warnings.push_back(path + ": " + on + "'s hidden layers (" + hidden_layers() + ") are not read");
    return out;
  }
  if (!page.pictures.empty()) {
    try {
      out.scan = page_picture(page);
    } catch (const std::exception& e) {
      throw std::runtime_error(path + ": " + on + "'s picture cannot be read (" + e.what() + "): scan or export the page as PNG or TIFF");
    }
    return out;
  }
  if (!page.hidden_layers.empty())
    throw std::runtime_error(path + ": nothing on " + on + " is drawn: its layers " + hidden_layers() +
                             " are hidden (in Illustrator or Acrobat, a layer turned off): show them and save again");
  if (!page.unread.empty())
    throw std::runtime_error(path + ": " + on + " holds " + page.unread.front() + ", which is not read: scan or export the page as PNG or TIFF");
  throw std::runtime_error(path + ": " + on + " has no paths and no picture");
}

std::string write_sketch_pdf(const std::vector<SketchOutline>& outlines, Vec2 size, const std::optional<SketchBackdrop>& backdrop,
                             const std::string& title, const std::string& note) {
  if (!plugin().read) throw std::runtime_error(plugin().failure);
  PdfSketchOut out;
  out.width = size.x, out.height = size.y, out.title = title, out.note = note;
  if (backdrop && !backdrop->rgb.empty()) {
    out.picture.resize(backdrop->rgb.size());
    for (size_t i = 0; i < out.picture.size(); ++i)
      out.picture[i] = static_cast<char>(std::lround(255 * std::clamp(backdrop->rgb[i], 0.0f, 1.0f)));
    out.picture_width = backdrop->width, out.picture_height = backdrop->height;
    out.picture_corner = backdrop->corner, out.picture_size = backdrop->size;
  }
  for (const SketchOutline& o : outlines) {
    PdfSketchOut::Shape s;
    s.name = o.name;
    std::copy(o.colour.begin(), o.colour.end(), s.colour);
    s.points = o.points;
    // A vector's eight quadratic curves, flattened as path data's are.
    for (const auto& b : o.curves) {
      const Vec2 from = b.p0, c1 = b.p0 + 2.0 / 3.0 * (b.m - b.p0), c2 = b.p1 + 2.0 / 3.0 * (b.m - b.p1);
      if (s.points.empty()) s.points.push_back(from);
      append_cubic(s.points, from, c1, c2, b.p1);
    }
    if (!o.curves.empty() && s.points.size() > 1 && glm::length(s.points.back() - s.points.front()) < 1e-9) s.points.pop_back();
    out.shapes.push_back(std::move(s));
  }
  std::string bytes;
  if (const char* error = plugin().write(&out, &bytes)) throw std::runtime_error(std::string("cannot write the PDF: ") + error);
  return bytes;
}

}  // namespace scaffold::sketch
