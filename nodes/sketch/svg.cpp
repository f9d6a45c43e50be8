// scaffold — sketch library. SPDX-License-Identifier: MIT
// The XML is pugixml's. The path-data grammar (SVG 1.1 section 8.3) and the transform list are
// small and no Debian library parses them on their own, so they are written here, with tests.
#include "nodes/sketch/svg.h"

#include <algorithm>
#include <cctype>
#include <charconv>
#include <cmath>
#include <glm/gtc/matrix_transform.hpp>
#include <iterator>
#include <tuple>
#include <map>
#include <pugixml.hpp>
#include <set>
#include <sstream>
#include <zlib.h>

#include "nodes/mesh/mesh_io.h"
#include "nodes/render/image_plugin.h"
#include "nodes/shape/fit.h"

namespace scaffold::sketch {
namespace {

// Points per flattened curve: hand-drawn strokes are many short curves; 12 keeps the fit's
// slice widths within a fraction of a percent of the true curve.
constexpr int kCurveSteps = 12;
constexpr int kEllipseSteps = 96;

// A number as SVG writes it (SVG 1.1's grammar: a sign, digits with or without a point, an
// exponent) at `p`; `end` just past it, or `p` when no number starts there. strtod would also
// read "nan", "inf" and hexadecimal, which no drawing tool writes and which came out as outlines
// enclosing no area; and a number too large for a double is none.
double svg_number(const char* p, const char** end) {
  const char* q = p;
  if (*q == '+' || *q == '-') ++q;
  const char* digits = q;
  while (std::isdigit(static_cast<unsigned char>(*q))) ++q;
  if (*q == '.') ++q;
  while (std::isdigit(static_cast<unsigned char>(*q))) ++q;
  if (q == digits || (q == digits + 1 && *digits == '.')) {
    *end = p;
    return 0;
  }
  if (*q == 'e' || *q == 'E') {
    const char* e = q + 1;
    if (*e == '+' || *e == '-') ++e;
    if (std::isdigit(static_cast<unsigned char>(*e))) {
      while (std::isdigit(static_cast<unsigned char>(*e))) ++e;
      q = e;
    }
  }
  double v = 0;
  const auto [_, ec] = std::from_chars(*p == '+' ? p + 1 : p, q, v);
  if (ec != std::errc() || !std::isfinite(v)) throw std::invalid_argument("the number " + std::string(p, q) + " is too large");
  *end = q;
  return v;
}

class PathLexer {
 public:
  explicit PathLexer(const std::string& d) : d_(d) {}
  void skip() {
    while (pos_ < d_.size() && (std::isspace(static_cast<unsigned char>(d_[pos_])) || d_[pos_] == ',')) ++pos_;
  }
  bool at_end() {
    skip();
    return pos_ >= d_.size();
  }
  bool at_command() {
    skip();
    return pos_ < d_.size() && std::isalpha(static_cast<unsigned char>(d_[pos_])) && d_[pos_] != 'e' && d_[pos_] != 'E';
  }
  bool at_number() {
    skip();
    if (pos_ >= d_.size()) return false;
    const char c = d_[pos_];
    return std::isdigit(static_cast<unsigned char>(c)) || c == '-' || c == '+' || c == '.';
  }
  char command() {
    skip();
    return d_[pos_++];
  }
  double number() {
    skip();
    const char* start = d_.c_str() + pos_;
    const char* end = nullptr;
    double v = 0;
    try {
      v = svg_number(start, &end);
    } catch (const std::invalid_argument& e) {
      fail(e.what());
    }
    if (end == start) fail("expected a number");
    pos_ += static_cast<size_t>(end - start);
    return v;
  }
  // Arc flags are single digits and may be written without separators ("a5 5 0 01 10 10").
  bool flag() {
    skip();
    if (pos_ < d_.size() && (d_[pos_] == '0' || d_[pos_] == '1')) return d_[pos_++] == '1';
    fail("expected an arc flag (0 or 1)");
    return false;
  }
  [[noreturn]] void fail(const std::string& what) const {
    throw std::invalid_argument(what + " at character " + std::to_string(pos_ + 1) + " of the path data");
  }

 private:
  const std::string& d_;
  size_t pos_ = 0;
};

// SVG arc, endpoint parameterisation -> points (SVG 1.1 appendix F.6.5).
void arc_to(std::vector<Vec2>& out, Vec2 p0, double rx, double ry, double phi_deg, bool large, bool sweep, Vec2 p1) {
  if (p0 == p1) return;
  rx = std::abs(rx), ry = std::abs(ry);
  if (rx == 0 || ry == 0) {
    out.push_back(p1);
    return;
  }
  const double phi = phi_deg * M_PI / 180, c = std::cos(phi), s = std::sin(phi);
  const Vec2 h = (p0 - p1) / 2.0;
  const Vec2 q{c * h.x + s * h.y, -s * h.x + c * h.y};
  const double lambda = q.x * q.x / (rx * rx) + q.y * q.y / (ry * ry);
  if (lambda > 1) rx *= std::sqrt(lambda), ry *= std::sqrt(lambda);
  const double num = rx * rx * ry * ry - rx * rx * q.y * q.y - ry * ry * q.x * q.x;
  const double den = rx * rx * q.y * q.y + ry * ry * q.x * q.x;
  double k = std::sqrt(std::max(0.0, num / den));
  if (large == sweep) k = -k;
  const Vec2 cq{k * rx * q.y / ry, -k * ry * q.x / rx};
  const Vec2 center = Vec2{c * cq.x - s * cq.y, s * cq.x + c * cq.y} + (p0 + p1) / 2.0;
  auto angle = [](Vec2 u, Vec2 v) { return std::atan2(u.x * v.y - u.y * v.x, u.x * v.x + u.y * v.y); };
  const Vec2 u{(q.x - cq.x) / rx, (q.y - cq.y) / ry}, v{(-q.x - cq.x) / rx, (-q.y - cq.y) / ry};
  const double t1 = angle({1, 0}, u);
  double dt = angle(u, v);
  if (!sweep && dt > 0) dt -= 2 * M_PI;
  if (sweep && dt < 0) dt += 2 * M_PI;
  const int steps = std::max(4, static_cast<int>(std::ceil(std::abs(dt) / (M_PI / 16))));
  for (int i = 1; i <= steps; ++i) {
    const double t = t1 + dt * i / steps;
    const Vec2 e{rx * std::cos(t), ry * std::sin(t)};
    out.push_back(i == steps ? p1 : center + Vec2{c * e.x - s * e.y, s * e.x + c * e.y});
  }
}

using Affine = glm::dmat3;  // column-major 2D affine: (a c e; b d f; 0 0 1)

Vec2 apply(const Affine& m, Vec2 p) {
  const glm::dvec3 r = m * glm::dvec3(p, 1);
  return {r.x, r.y};
}

// The transform attribute: a list of matrix/translate/scale/rotate/skewX/skewY, applied right to left.
Affine parse_transform(const std::string& t) {
  Affine m(1);
  size_t pos = 0;
  while (true) {
    while (pos < t.size() && (std::isspace(static_cast<unsigned char>(t[pos])) || t[pos] == ',')) ++pos;
    if (pos >= t.size()) break;
    const size_t open = t.find('(', pos), close = t.find(')', pos);
    if (open == std::string::npos || close == std::string::npos || close < open)
      throw std::invalid_argument("malformed transform '" + t + "'");
    std::string name = t.substr(pos, open - pos);
    while (!name.empty() && std::isspace(static_cast<unsigned char>(name.back()))) name.pop_back();
    std::vector<double> a;
    const std::string args = t.substr(open + 1, close - open - 1);
    const char* p = args.c_str();
    while (*p) {
      while (*p && (std::isspace(static_cast<unsigned char>(*p)) || *p == ',')) ++p;
      if (!*p) break;
      const char* end = nullptr;
      const double v = svg_number(p, &end);
      if (end == p) throw std::invalid_argument("malformed transform '" + t + "'");
      a.push_back(v);
      p = end;
    }
    Affine x(1);
    auto need = [&](size_t lo, size_t hi) {
      if (a.size() < lo || a.size() > hi) throw std::invalid_argument("transform " + name + "() takes " + std::to_string(lo) + (lo == hi ? "" : " to " + std::to_string(hi)) + " numbers");
    };
    const double deg = M_PI / 180;
    if (name == "matrix") {
      need(6, 6);
      x = Affine(a[0], a[1], 0, a[2], a[3], 0, a[4], a[5], 1);
    } else if (name == "translate") {
      need(1, 2);
      x[2] = {a[0], a.size() > 1 ? a[1] : 0, 1};
    } else if (name == "scale") {
      need(1, 2);
      x[0][0] = a[0];
      x[1][1] = a.size() > 1 ? a[1] : a[0];
    } else if (name == "rotate") {
      if (a.size() != 1 && a.size() != 3) throw std::invalid_argument("transform rotate() takes 1 or 3 numbers");
      const double c = std::cos(a[0] * deg), s = std::sin(a[0] * deg);
      const Affine r(c, s, 0, -s, c, 0, 0, 0, 1);
      if (a.size() == 3) {
        Affine to(1), back(1);
        to[2] = {a[1], a[2], 1};
        back[2] = {-a[1], -a[2], 1};
        x = to * r * back;
      } else {
        x = r;
      }
    } else if (name == "skewX") {
      need(1, 1);
      x[1][0] = std::tan(a[0] * deg);
    } else if (name == "skewY") {
      need(1, 1);
      x[0][1] = std::tan(a[0] * deg);
    } else {
      throw std::invalid_argument("unknown transform '" + name + "'");
    }
    m = m * x;
    pos = close + 1;
  }
  return m;
}

// A length attribute in user units: a bare number or px as is, and CSS's absolute units at 96 px
// to the inch ("10mm" is 37.8). `def` if the attribute is absent; an error naming the attribute
// if it is no length, or negative where SVG makes that an error (a radius, a width).
double attr_number(const pugi::xml_node& n, const char* name, double def = 0, bool may_be_negative = true) {
  const pugi::xml_attribute a = n.attribute(name);
  if (!a) return def;
  const char* p = a.value();
  while (std::isspace(static_cast<unsigned char>(*p))) ++p;
  const char* end = nullptr;
  double v = svg_number(p, &end);
  std::string unit(end);
  while (!unit.empty() && std::isspace(static_cast<unsigned char>(unit.back()))) unit.pop_back();
  static const std::pair<const char*, double> kUnits[] = {{"", 1}, {"px", 1}, {"mm", 96 / 25.4}, {"cm", 96 / 2.54},
                                                           {"in", 96}, {"pt", 96 / 72.0}, {"pc", 16}};
  const auto u = std::find_if(std::begin(kUnits), std::end(kUnits), [&](const auto& k) { return unit == k.first; });
  if (end == p || u == std::end(kUnits))
    throw std::invalid_argument(std::string("attribute ") + name + "=\"" + a.value() + "\" is not a length (a number, or one in px, mm, cm, in, pt or pc)");
  v *= u->second;
  if (v < 0 && !may_be_negative) throw std::invalid_argument(std::string("attribute ") + name + "=\"" + a.value() + "\" is negative, which SVG makes an error");
  return v;
}

// A viewBox's x, y and its width, height as two pairs; none for an empty one. Anything but four
// numbers, or a width or height that is not above 0, is an error (std::invalid_argument).
std::vector<Vec2> number_pairs(const std::string& s);
std::vector<Vec2> view_box(const std::string& s) {
  std::vector<Vec2> box;
  try {
    box = number_pairs(s);
  } catch (const std::invalid_argument&) {
  }
  const bool blank = std::all_of(s.begin(), s.end(), [](unsigned char c) { return std::isspace(c) || c == ','; });
  if (blank) return {};
  if (box.size() != 2) throw std::invalid_argument("viewBox=\"" + s + "\" is not four numbers (its x, y, width and height)");
  if (!(box[1].x > 0) || !(box[1].y > 0)) throw std::invalid_argument("viewBox=\"" + s + "\" has a width or height that is not above 0");
  return box;
}

std::vector<Vec2> number_pairs(const std::string& s) {
  std::vector<double> v;
  const char* p = s.c_str();
  while (*p) {
    while (*p && (std::isspace(static_cast<unsigned char>(*p)) || *p == ',')) ++p;
    if (!*p) break;
    const char* end = nullptr;
    const double x = svg_number(p, &end);
    if (end == p) throw std::invalid_argument("malformed points list");
    v.push_back(x);
    p = end;
  }
  if (v.size() % 2) throw std::invalid_argument("points list has an odd count of numbers");
  std::vector<Vec2> out;
  for (size_t i = 0; i + 1 < v.size(); i += 2) out.push_back({v[i], v[i + 1]});
  return out;
}

std::vector<Vec2> ellipse(double cx, double cy, double rx, double ry) {
  std::vector<Vec2> out;
  for (int i = 0; i < kEllipseSteps; ++i) {
    const double a = 2 * M_PI * i / kEllipseSteps;
    out.push_back({cx + rx * std::cos(a), cy + ry * std::sin(a)});
  }
  return out;
}

int line_of(const std::string& text, ptrdiff_t offset) {
  int line = 1;
  for (ptrdiff_t i = 0; i < offset && i < static_cast<ptrdiff_t>(text.size()); ++i) line += text[i] == '\n';
  return line;
}

// How many shapes LoadSketch would read an element is or holds (clones counted as shapes),
// counting no further than `enough`.
// Elements nested deeper than this within the <svg> are refused (walk): a drawing tool nests a few
// groups, and a file of 200,000 nested <g> overflowed the stack.
constexpr int kMostNested = 256;

// (No deeper than kMostNested below `n`: walk refuses what lies deeper, except in what it does
// not draw, where a shape that deep goes uncounted.)
int shapes_in(const pugi::xml_node& n, int enough, int depth = 0) {
  static const std::set<std::string> shapes{"path", "polygon", "polyline", "rect", "circle", "ellipse", "line", "use"};
  if (n.type() != pugi::node_element || depth > kMostNested) return 0;
  const std::string name = n.name();
  if (shapes.count(name.substr(name.find(':') + 1))) return 1;
  int count = 0;
  for (pugi::xml_node d = n.first_child(); d && count < enough; d = d.next_sibling()) count += shapes_in(d, enough - count, depth + 1);
  return count;
}

// The name a drawing tool shows for an element: Inkscape's label, or Affinity Designer's serif:id
// (which keeps a layer's name where its id had to be made unique: id="head1" serif:id="head").
std::string label_of(const pugi::xml_node& n) {
  if (const auto a = n.attribute("inkscape:label")) return a.value();
  return n.attribute("serif:id").value();
}

// One CSS declaration block ("fill:none; display : none !important"): each property, lower-cased,
// with its value trimmed and whether it is !important. The last of a property wins, as in CSS.
struct Declaration {
  std::string value;
  bool important = false;
};
std::map<std::string, Declaration> declarations(const std::string& block) {
  std::map<std::string, Declaration> out;
  auto trim = [](std::string t) {
    const size_t a = t.find_first_not_of(" \t\r\n"), b = t.find_last_not_of(" \t\r\n");
    return a == std::string::npos ? std::string() : t.substr(a, b - a + 1);
  };
  std::istringstream in(block);
  for (std::string item; std::getline(in, item, ';');) {
    const size_t colon = item.find(':');
    if (colon == std::string::npos) continue;
    std::string name = trim(item.substr(0, colon)), value = trim(item.substr(colon + 1));
    std::transform(name.begin(), name.end(), name.begin(), [](unsigned char c) { return std::tolower(c); });
    Declaration d;
    if (const size_t bang = value.find('!'); bang != std::string::npos) {
      d.important = trim(value.substr(bang + 1)) == "important";
      value = trim(value.substr(0, bang));
    }
    std::transform(value.begin(), value.end(), value.begin(), [](unsigned char c) { return std::tolower(c); });
    d.value = value;
    out[name] = d;
  }
  return out;
}

// What a document's <style> sheets say about whether an element is drawn: its `display` and
// `visibility`, the only properties that decide it (scaffold does not paint, so fill and stroke do
// not matter). Illustrator's "Save As SVG" writes a hidden layer as `<g class="st1">` with
// `.st1{display:none;}` in a <style>. No CSS library is packaged for C++ on Debian 12, and drawing
// tools write simple selectors, so this reads those (tag, .class, #id, compounds and lists of them)
// and reports the rules it cannot match rather than guessing.
class StyleSheet {
 public:
  StyleSheet(const pugi::xml_node& root, const std::string& text) {
    for (const pugi::xpath_node& style : root.select_nodes("//*[local-name()='style']")) {
      for (pugi::xml_node t = style.node().first_child(); t; t = t.next_sibling())
        if (t.type() == pugi::node_pcdata || t.type() == pugi::node_cdata) read(t.value(), line_of(text, t.offset_debug()));
    }
  }
  // The element's value of `property` ("display", "visibility") by the cascade: !important rules,
  // then its style attribute, then the most specific (and of those the last) rule that matches,
  // then its presentation attribute; empty where none sets it. `why` says where it came from.
  std::string value(const pugi::xml_node& n, const std::string& tag, const std::string& property, std::string& why) const {
    const auto inline_style = declarations(n.attribute("style").value());
    const auto in_place = inline_style.find(property);
    const Rule* best = nullptr;
    for (const Rule& r : rules_)
      if (r.property == property && matches(r, n, tag) &&
          (!best || std::tie(r.important, r.specificity, r.order) > std::tie(best->important, best->specificity, best->order)))
        best = &r;
    std::string v;
    if (in_place != inline_style.end() && (in_place->second.important || !(best && best->important))) {
      v = in_place->second.value;
      why = property + ":" + v;
    } else if (best) {
      v = best->value;
      why = property + ":" + v + " by the <style> rule `" + best->selector + "` on line " + std::to_string(best->line);
    } else {
      v = n.attribute(property.c_str()).value();
      std::transform(v.begin(), v.end(), v.begin(), [](unsigned char c) { return std::tolower(c); });
      why = property + "=\"" + v + "\"";
    }
    return v;
  }
  const std::vector<SvgDocument::UnreadRule>& unread() const { return unread_; }

 private:
  struct Rule {
    std::string selector, tag, id;  // tag empty or "*" for any
    std::vector<std::string> classes;
    std::string property, value;
    bool important = false;
    int specificity = 0, line = 0;
    size_t order = 0;
  };
  std::vector<Rule> rules_;
  std::vector<SvgDocument::UnreadRule> unread_;

  static bool matches(const Rule& r, const pugi::xml_node& n, const std::string& tag) {
    if (!r.tag.empty() && r.tag != "*" && r.tag != tag) return false;
    if (!r.id.empty() && r.id != n.attribute("id").value()) return false;
    if (r.classes.empty()) return true;
    std::istringstream in(n.attribute("class").value());
    std::set<std::string> has{std::istream_iterator<std::string>(in), std::istream_iterator<std::string>()};
    return std::all_of(r.classes.begin(), r.classes.end(), [&](const std::string& c) { return has.count(c) > 0; });
  }
  // A compound selector of the kinds drawing tools write (`.st1`, `#Layer_2`, `g.hidden`, `*`);
  // false for anything else (descendants, children, attributes, pseudo-classes).
  static bool parse_selector(const std::string& sel, Rule& r) {
    auto ident = [&](size_t& i) {
      const size_t start = i;
      while (i < sel.size() && (std::isalnum(static_cast<unsigned char>(sel[i])) || sel[i] == '-' || sel[i] == '_' ||
                                static_cast<unsigned char>(sel[i]) >= 0x80))
        ++i;
      return sel.substr(start, i - start);
    };
    size_t i = 0;
    if (i < sel.size() && sel[i] == '*') r.tag = "*", ++i;
    else r.tag = ident(i);
    r.specificity = r.tag.empty() || r.tag == "*" ? 0 : 1;
    while (i < sel.size()) {
      const char kind = sel[i++];
      const std::string name = ident(i);
      if (name.empty() || (kind != '.' && kind != '#')) return false;
      if (kind == '.') r.classes.push_back(name), r.specificity += 10;
      else if (r.id.empty()) r.id = name, r.specificity += 100;
      else return false;
    }
    return !sel.empty();
  }
  void read(std::string css, int first_line) {
    // Comments out, their newlines kept, so that lines still count.
    for (size_t a; (a = css.find("/*")) != std::string::npos;) {
      const size_t b = css.find("*/", a + 2);
      const size_t end = b == std::string::npos ? css.size() : b + 2;
      for (size_t k = a; k < end; ++k)
        if (css[k] != '\n') css[k] = ' ';
    }
    auto line_at = [&](size_t at) { return first_line + static_cast<int>(std::count(css.begin(), css.begin() + at, '\n')); };
    auto sets_drawing = [](std::string block) {
      std::transform(block.begin(), block.end(), block.begin(), [](unsigned char c) { return std::tolower(c); });
      return block.find("display") != std::string::npos || block.find("visibility") != std::string::npos;
    };
    size_t i = 0;
    while (i < css.size()) {
      const size_t open = css.find('{', i);
      if (open == std::string::npos) break;
      const size_t start = css.find_first_not_of(" \t\r\n", i);
      // An at-rule that is a statement (@import url(x.css);, @charset "utf-8";) ends at its ';'.
      if (css[start] == '@') {
        const size_t semicolon = css.find(';', start);
        if (semicolon < open) {
          i = semicolon + 1;
          continue;
        }
      }
      std::string head = css.substr(start, open - start);
      head.erase(head.find_last_not_of(" \t\r\n") + 1);
      // An at-rule's block (@media, @supports) nests rules: matched as a whole and not read.
      if (!head.empty() && head[0] == '@') {
        int level = 0;
        size_t k = open;
        for (; k < css.size(); ++k) {
          level += css[k] == '{' ? 1 : css[k] == '}' ? -1 : 0;
          if (level == 0) break;
        }
        if (sets_drawing(css.substr(open, k - open))) unread_.push_back({line_at(start), head});
        i = k + 1;
        continue;
      }
      const size_t close = css.find('}', open);
      const std::string block = css.substr(open + 1, (close == std::string::npos ? css.size() : close) - open - 1);
      i = close == std::string::npos ? css.size() : close + 1;
      if (!sets_drawing(block)) continue;
      const auto decls = declarations(block);
      std::istringstream selectors(head);
      for (std::string sel; std::getline(selectors, sel, ',');) {
        sel.erase(0, sel.find_first_not_of(" \t\r\n"));
        sel.erase(sel.find_last_not_of(" \t\r\n") + 1);
        if (sel.empty()) continue;
        Rule r;
        r.selector = sel;
        r.line = line_at(start);
        if (!parse_selector(sel, r)) {
          unread_.push_back({r.line, sel});
          continue;
        }
        for (const char* property : {"display", "visibility"})
          if (const auto d = decls.find(property); d != decls.end()) {
            Rule one = r;
            one.property = property, one.value = d->second.value, one.important = d->second.important;
            one.order = rules_.size();
            rules_.push_back(one);
          }
      }
    }
  }
};

}  // namespace

std::string SvgShape::element() const { return "<" + tag + (id.empty() ? "" : " id=\"" + id + "\"") + ">"; }

std::string SvgShape::describe() const { return element() + " on line " + std::to_string(line); }

const Polyline& outline_subpath(const std::vector<Polyline>& subpaths) {
  const Polyline* best = nullptr;
  double best_area = -1;
  for (const auto& sp : subpaths) {
    const double a = sp.points.size() >= 3 ? std::abs(shape::polygon_area(sp.points)) : 0;
    if (!best || (sp.closed && !best->closed) || (sp.closed == best->closed && a > best_area)) best = &sp, best_area = a;
  }
  if (!best) throw std::invalid_argument("a shape with no subpaths");
  return *best;
}

bool inside_polygon(Vec2 p, const std::vector<Vec2>& poly) {
  bool in = false;
  for (size_t i = 0, j = poly.size() - 1; i < poly.size(); j = i++)
    if ((poly[i].y > p.y) != (poly[j].y > p.y) &&
        p.x < (poly[j].x - poly[i].x) * (p.y - poly[i].y) / (poly[j].y - poly[i].y) + poly[i].x)
      in = !in;
  return in;
}

std::vector<const Polyline*> combined_shapes(const std::vector<Polyline>& subpaths) {
  if (subpaths.size() < 2) return {};
  double largest = 0;
  for (const auto& sp : subpaths)
    if (sp.points.size() >= 3) largest = std::max(largest, std::abs(shape::polygon_area(sp.points)));
  std::vector<const Polyline*> apart;
  for (const auto& sp : subpaths)
    if (sp.points.size() >= 3 && std::abs(shape::polygon_area(sp.points)) >= 0.01 * largest) apart.push_back(&sp);
  for (const Polyline* a : apart)
    for (const Polyline* b : apart)
      if (a != b && std::all_of(a->points.begin(), a->points.end(), [&](Vec2 q) { return inside_polygon(q, b->points); })) return {};
  return apart.size() >= 2 ? apart : std::vector<const Polyline*>{};
}

void append_cubic(std::vector<Vec2>& points, Vec2 from, Vec2 c1, Vec2 c2, Vec2 to) {
  for (int i = 1; i <= kCurveSteps; ++i) {
    const double u = double(i) / kCurveSteps, a = 1 - u;
    points.push_back(a * a * a * from + 3 * a * a * u * c1 + 3 * a * u * u * c2 + u * u * u * to);
  }
}

std::vector<Polyline> parse_path_data(const std::string& d) {
  PathLexer lx(d);
  std::vector<Polyline> out;
  Polyline cur;
  Vec2 pos{0, 0}, start{0, 0}, last_ctrl{0, 0};
  char prev = 0;
  auto flush = [&] {
    if (cur.points.size() > 1) out.push_back(cur);
    cur = Polyline{};
  };
  char cmd = 0;
  while (!lx.at_end()) {
    if (lx.at_command()) cmd = lx.command();
    else if (!cmd) lx.fail("path data must start with a command");
    const bool rel = std::islower(static_cast<unsigned char>(cmd));
    const char c = static_cast<char>(std::toupper(static_cast<unsigned char>(cmd)));
    const Vec2 base = rel ? pos : Vec2{0, 0};
    auto pt = [&] {
      const double x = lx.number();
      const double y = lx.number();
      return base + Vec2{x, y};
    };
    switch (c) {
      case 'M': {
        flush();
        pos = start = pt();
        cur.points.push_back(pos);
        cmd = rel ? 'l' : 'L';  // further pairs are implicit line-tos
        break;
      }
      case 'L': pos = pt(); cur.points.push_back(pos); break;
      case 'H': pos.x = (rel ? pos.x : 0) + lx.number(); cur.points.push_back(pos); break;
      case 'V': pos.y = (rel ? pos.y : 0) + lx.number(); cur.points.push_back(pos); break;
      case 'C':
      case 'S': {
        Vec2 c1;
        if (c == 'C') c1 = pt();
        else c1 = (prev == 'C' || prev == 'S') ? 2.0 * pos - last_ctrl : pos;
        const Vec2 c2 = pt(), p1 = pt();
        append_cubic(cur.points, pos, c1, c2, p1);
        last_ctrl = c2;
        pos = p1;
        break;
      }
      case 'Q':
      case 'T': {
        Vec2 c1;
        if (c == 'Q') c1 = pt();
        else c1 = (prev == 'Q' || prev == 'T') ? 2.0 * pos - last_ctrl : pos;
        const Vec2 p1 = pt();
        for (int i = 1; i <= kCurveSteps; ++i) {
          const double u = double(i) / kCurveSteps, a = 1 - u;
          cur.points.push_back(a * a * pos + 2 * a * u * c1 + u * u * p1);
        }
        last_ctrl = c1;
        pos = p1;
        break;
      }
      case 'A': {
        const double rx = lx.number(), ry = lx.number(), rot = lx.number();
        const bool large = lx.flag(), sweep = lx.flag();
        const Vec2 p1 = pt();
        arc_to(cur.points, pos, rx, ry, rot, large, sweep, p1);
        pos = p1;
        break;
      }
      case 'Z': {
        cur.closed = true;
        if (!cur.points.empty() && glm::length(cur.points.back() - start) < 1e-12) cur.points.pop_back();
        flush();
        pos = start;
        cur.points.push_back(pos);  // a new subpath may continue from here without M
        break;
      }
      default: lx.fail(std::string("unknown path command '") + cmd + "'");
    }
    prev = c;
    if (c == 'Z') {
      // After Z, numbers without a command are an error; a command must follow.
      if (!lx.at_end() && !lx.at_command()) lx.fail("expected a command after Z");
      cmd = 0;
      if (!lx.at_end()) continue;
    }
    if (!lx.at_end() && !lx.at_command() && !lx.at_number()) lx.fail("unexpected character");
  }
  if (cur.points.size() > 1) out.push_back(cur);
  return out;
}

SvgDocument parse_svg(const std::string& text, const std::string& path) {
  pugi::xml_document doc;
  const pugi::xml_parse_result r = doc.load_buffer(text.data(), text.size(), pugi::parse_default);
  if (!r) throw std::runtime_error(path + ":" + std::to_string(line_of(text, r.offset)) + ": not valid XML: " + r.description());
  pugi::xml_node root = doc.child("svg");
  if (!root) throw std::runtime_error(path + ": not an SVG file (no <svg> root element)");
  SvgDocument out;
  // Blender writes "<!-- Generator: Blender, SVG Export for Grease Pencil - v1.0 -->" first.
  out.grease_pencil = text.substr(0, std::min<size_t>(text.size(), root.offset_debug() > 0 ? static_cast<size_t>(root.offset_debug()) : 0))
                          .find("SVG Export for Grease Pencil") != std::string::npos;
  std::vector<Vec2> box;
  try {
    box = view_box(root.attribute("viewBox").value());
  } catch (const std::invalid_argument& e) {
    throw std::runtime_error(path + ":" + std::to_string(line_of(text, root.offset_debug())) + ": <svg>: " + e.what());
  }
  if (box.size() == 2) {
    out.x = box[0].x, out.y = box[0].y, out.width = box[1].x, out.height = box[1].y;
  } else {
    // In user units, when they are lengths ("100%" sizes the page by the window it is shown in).
    auto length = [&](const char* name) {
      try {
        return attr_number(root, name);
      } catch (const std::invalid_argument&) {
        return 0.0;
      }
    };
    out.width = length("width");
    out.height = length("height");
  }

  // Walk the tree carrying the composed transform. Definitions, clips, masks and patterns are not
  // drawn, so their shapes are not outlines.
  struct Walker {
    const std::string& text;
    const std::string& path;
    const pugi::xml_node& root;
    SvgDocument& out;
    const StyleSheet& styles;
    int depth = 0;  // of <use> within <use>, against a clone that refers to itself
    bool invisible = false;  // visibility:hidden inherited from the groups around the walk
    // The nearest group around the walk that holds one shape alone, whose names name it (a
    // design tool's named layer or group around one outline); none where a group holds more.
    pugi::xml_node group = pugi::xml_node();
    static std::string tag_of(const pugi::xml_node& c) {
      std::string tag = c.name();
      if (const size_t colon = tag.find(':'); colon != std::string::npos) tag = tag.substr(colon + 1);
      return tag;
    }
    Affine with_transform(const pugi::xml_node& c, const Affine& up, const std::string& tag, int line) const {
      if (const auto t = c.attribute("transform")) {
        try {
          return up * parse_transform(t.value());
        } catch (const std::invalid_argument& e) {
          throw std::runtime_error(path + ":" + std::to_string(line) + ": <" + tag + ">: " + e.what());
        }
      }
      return up;
    }
    int nesting = 0;  // of the element walk is in
    void walk(const pugi::xml_node& n, const Affine& up) {
      if (++nesting > kMostNested)
        throw std::runtime_error(path + ":" + std::to_string(line_of(text, n.offset_debug())) + ": <" + tag_of(n) + ">: elements nested more than " +
                                 std::to_string(kMostNested) + " deep; a sketch needs a few groups at most");
      struct Out {
        int& nesting;
        ~Out() { --nesting; }
      } out_of{nesting};
      // A <switch> draws only its first child whose conditions hold (SVG 1.1, 5.8.2): Illustrator
      // writes a foreignObject of its own extension, then the drawing. No extension is supported
      // here, and a child's systemLanguage is taken to hold.
      const bool one_child = tag_of(n) == "switch";
      bool chosen = false;
      for (pugi::xml_node c = n.first_child(); c; c = c.next_sibling()) {
        if (c.type() != pugi::node_element) continue;
        if (chosen) break;
        const std::string tag = tag_of(c);
        if (tag == "defs" || tag == "clipPath" || tag == "mask" || tag == "pattern" || tag == "symbol" || tag == "marker" ||
            tag == "metadata" || tag == "title" || tag == "desc" || tag == "style" || tag == "text")
          continue;
        if (one_child && c.attribute("requiredExtensions")) continue;
        chosen = one_child;
        const int line = line_of(text, c.offset_debug());
        // Not drawn, with all it holds: display:none. Not drawn unless a part of it says
        // visibility:visible again: visibility:hidden (inherited, as SVG has it).
        std::string why, why_visibility;
        const bool none = styles.value(c, tag, "display", why) == "none";
        const std::string visibility = styles.value(c, tag, "visibility", why_visibility);
        if (!none) why = why_visibility;
        const bool was_invisible = invisible;
        if (visibility == "hidden" || visibility == "collapse") invisible = true;
        else if (visibility == "visible") invisible = false;
        if (none || (invisible && !was_invisible)) {
          if (shapes_in(c, 1) > 0) {  // a hidden reference picture says nothing of the sketch
            std::string element = "<" + tag;
            for (const char* a : {"id", "inkscape:label", "class"})
              if (c.attribute(a)) element += std::string(" ") + a + "=\"" + c.attribute(a).value() + "\"";
            out.hidden.push_back({element + "> on line " + std::to_string(line), why});
          }
          if (none) {
            invisible = was_invisible;
            continue;
          }
        }
        Affine m = with_transform(c, up, tag, line);
        if (tag == "svg") {
          // A viewport of its own (a drawing pasted whole into another, as some web tools write
          // one): at its x and y, its viewBox fitted to its width and height as a symbol's is.
          const std::string where = path + ":" + std::to_string(line) + ": <svg>";
          try {
            m = m * Affine(glm::dvec3(1, 0, 0), glm::dvec3(0, 1, 0), glm::dvec3(attr_number(c, "x"), attr_number(c, "y"), 1));
          } catch (const std::invalid_argument& e) {
            throw std::runtime_error(where + ": " + e.what());
          }
          walk(c, m * symbol_viewport(c, c, where));
        } else if (tag == "g" || tag == "a" || tag == "switch") {
          const pugi::xml_node outer = group;
          if (tag == "g") group = shapes_in(c, 2) == 1 ? c : pugi::xml_node();
          walk(c, m);
          group = outer;
        } else if (!invisible) {
          if (tag == "use") use(c, m, line);
          else shape(c, tag, m, c, line);
        }
        invisible = was_invisible;
      }
    }
    // A clone (Inkscape's Edit > Clone, Illustrator's symbols): the element it refers to, drawn
    // here, moved by x and y and its own transform (not its ancestors'). The clone is named by
    // its own labels, so that a mirrored hand_l cloned as hand_r is hand_r.
    void use(const pugi::xml_node& c, const Affine& m, int line) {
      std::string href = c.attribute("href").value();
      if (href.empty()) href = c.attribute("xlink:href").value();
      const std::string where = path + ":" + std::to_string(line) + ": <use" + (c.attribute("id") ? std::string(" id=\"") + c.attribute("id").value() + "\"" : "") + ">";
      if (href.size() < 2 || href[0] != '#') throw std::runtime_error(where + ": refers to '" + href + "', not to an element of this file (#id)");
      const pugi::xml_node ref = root.find_node([&](const pugi::xml_node& x) { return x.type() == pugi::node_element && href.compare(1, std::string::npos, x.attribute("id").value()) == 0; });
      if (!ref) throw std::runtime_error(where + ": refers to " + href + ", which is not in the file");
      if (depth > 16) throw std::runtime_error(where + ": clones of clones nest too deep (one refers to itself?)");
      Affine at = m;
      try {
        at[2] = m * glm::dvec3(attr_number(c, "x"), attr_number(c, "y"), 1);
      } catch (const std::invalid_argument& e) {
        throw std::runtime_error(where + ": " + e.what());
      }
      const std::string tag = tag_of(ref);
      const int ref_line = line_of(text, ref.offset_debug());
      Affine placed = with_transform(ref, at, tag, ref_line);
      if (tag == "symbol") placed = placed * symbol_viewport(c, ref, where);
      ++depth;
      if (tag == "g" || tag == "symbol" || tag == "a" || tag == "switch") walk(ref, placed);
      else if (tag == "use") use(ref, placed, ref_line);
      else shape(ref, tag, placed, c, line);
      --depth;
    }
    // A symbol with a viewBox, as Illustrator writes its symbols and Inkscape's symbol libraries
    // hold them, drawn by a clone into the clone's width and height (else the symbol's own, else
    // the page's): its viewBox fitted to that box as its preserveAspectRatio says (by default the
    // whole of it, centred, its aspect kept: SVG's "xMidYMid meet"). Identity without a viewBox.
    // A nested <svg> is its own clone and symbol.
    Affine symbol_viewport(const pugi::xml_node& clone, const pugi::xml_node& symbol, const std::string& where) const {
      std::vector<Vec2> box;
      try {
        box = view_box(symbol.attribute("viewBox").value());
      } catch (const std::invalid_argument& e) {
        throw std::runtime_error(where + ": " + (symbol == clone ? "" : "its <symbol> on line " + std::to_string(line_of(text, symbol.offset_debug())) + ": ") + e.what());
      }
      if (box.empty()) return Affine(1);
      double w = 0, h = 0;
      // A length, or a percentage of the page's (width="100%", as a nested <svg> often has it).
      auto length = [](const pugi::xml_node& n, const char* name, double otherwise, double page) {
        const std::string v = n.attribute(name).value();
        if (!v.empty() && v.back() == '%') {
          const char* end = nullptr;
          const double percent = svg_number(v.c_str(), &end);
          if (end != v.c_str() + v.size() - 1 || percent < 0) throw std::invalid_argument(std::string("attribute ") + name + "=\"" + v + "\" is not a length");
          return page * percent / 100;
        }
        return attr_number(n, name, otherwise, false);
      };
      try {
        w = length(clone, "width", length(symbol, "width", out.width, out.width), out.width);
        h = length(clone, "height", length(symbol, "height", out.height, out.height), out.height);
      } catch (const std::invalid_argument& e) {
        throw std::runtime_error(where + ": " + e.what());
      }
      double sx = w / box[1].x, sy = h / box[1].y;
      std::istringstream aspect(symbol.attribute("preserveAspectRatio").value());
      std::string align = "xMidYMid", fit = "meet";
      aspect >> align >> fit;
      if (align != "none") sx = sy = fit == "slice" ? std::max(sx, sy) : std::min(sx, sy);
      auto offset = [&](const char* min, const char* max, double room) {
        return align.find(min) != std::string::npos ? 0.0 : align.find(max) != std::string::npos ? room : room / 2;
      };
      const double dx = align == "none" ? 0 : offset("xMin", "xMax", w - sx * box[1].x);
      const double dy = align == "none" ? 0 : offset("YMin", "YMax", h - sy * box[1].y);
      Affine v(1);
      v[0][0] = sx, v[1][1] = sy;
      v[2] = glm::dvec3(dx - sx * box[0].x, dy - sy * box[0].y, 1);
      return v;
    }
    // One element's outline(s), with the labels of `named` (the element, or the clone of it).
    void shape(const pugi::xml_node& c, const std::string& tag, const Affine& m, const pugi::xml_node& named, int line) {
      SvgShape s;
      s.tag = tag;
      s.id = named.attribute("id").value();
      s.label = label_of(named);
      s.data_part = named.attribute("data-part").value();
      if (group) s.group = SvgShape::GroupNames{group.attribute("id").value(), label_of(group), group.attribute("data-part").value()};
      s.line = line;
      const std::string fill = c.attribute("fill").value();
      s.filled_unstroked = std::string(c.attribute("stroke").value()) == "none" && !fill.empty() && fill != "none";
      try {
        if (tag == "path") {
          s.subpaths = parse_path_data(c.attribute("d").value());
        } else if (tag == "polygon" || tag == "polyline") {
          s.subpaths.push_back({number_pairs(c.attribute("points").value()), tag == "polygon"});
        } else if (tag == "line") {
          s.subpaths.push_back({{{attr_number(c, "x1"), attr_number(c, "y1")}, {attr_number(c, "x2"), attr_number(c, "y2")}}, false});
        } else if (tag == "circle") {
          const double r = attr_number(c, "r", 0, false);
          s.subpaths.push_back({ellipse(attr_number(c, "cx"), attr_number(c, "cy"), r, r), true});
        } else if (tag == "ellipse") {
          s.subpaths.push_back(
              {ellipse(attr_number(c, "cx"), attr_number(c, "cy"), attr_number(c, "rx", 0, false), attr_number(c, "ry", 0, false)), true});
        } else if (tag == "rect") {
          const double x = attr_number(c, "x"), y = attr_number(c, "y");
          const double w = attr_number(c, "width", 0, false), h = attr_number(c, "height", 0, false);
          double rx = attr_number(c, "rx", -1, false), ry = attr_number(c, "ry", -1, false);  // absent: the other's
          if (rx < 0) rx = ry;
          if (ry < 0) ry = rx;
          rx = std::clamp(rx, 0.0, w / 2), ry = std::clamp(ry, 0.0, h / 2);
          Polyline p;
          p.closed = true;
          if (rx <= 0 || ry <= 0) {
            p.points = {{x, y}, {x + w, y}, {x + w, y + h}, {x, y + h}};
          } else {  // rounded corners: quarter ellipses
            const Vec2 centers[4] = {{x + w - rx, y + ry}, {x + w - rx, y + h - ry}, {x + rx, y + h - ry}, {x + rx, y + ry}};
            for (int k = 0; k < 4; ++k)
              for (int i = 0; i <= 8; ++i) {
                const double a = -M_PI / 2 + (k + i / 8.0) * M_PI / 2;
                p.points.push_back(centers[k] + Vec2{rx * std::cos(a), ry * std::sin(a)});
              }
          }
          s.subpaths.push_back(p);
        } else {
          // image, foreignObject...: not outlines. A picture is noted, for a sketch that is one.
          if (tag == "image") out.pictures.push_back(s.describe());
          return;
        }
      } catch (const std::invalid_argument& e) {
        throw std::runtime_error(path + ":" + std::to_string(line) + ": " + s.element() + ": " + e.what());
      }
      for (auto& sp : s.subpaths)
        for (auto& q : sp.points) q = apply(m, q);
      out.shapes.push_back(std::move(s));
    }
  };
  const StyleSheet styles(root, text);
  out.unread_rules = styles.unread();
  Walker{text, path, root, out, styles}.walk(root, Affine(1));
  return out;
}

namespace {

// A coordinate for the file: three decimals (a thousandth of a user unit), no trailing zeros.
std::string coordinate(double v) {
  char buf[400];  // room for the largest double in fixed form
  const auto r = std::to_chars(buf, buf + sizeof buf, v, std::chars_format::fixed, 3);
  std::string t(buf, r.ptr);
  while (t.back() == '0') t.pop_back();
  if (t.back() == '.') t.pop_back();
  return t == "-0" ? "0" : t;
}

std::string point_text(Vec2 p) { return coordinate(p.x) + "," + coordinate(p.y); }

std::string hex_colour(const std::array<float, 3>& c) {
  static const char* digits = "0123456789abcdef";
  std::string out = "#";
  for (float f : c) {
    const int v = static_cast<int>(std::lround(std::clamp(f, 0.0f, 1.0f) * 255));
    out += digits[v >> 4], out += digits[v & 15];
  }
  return out;
}

// An XML id for a name (a letter or underscore first; letters, digits, '_', '-', '.'), one not
// taken yet.
std::string xml_id(const std::string& name, std::set<std::string>& taken) {
  std::string id;
  for (const char c : name) id += std::isalnum(static_cast<unsigned char>(c)) || c == '_' || c == '-' || c == '.' ? c : '_';
  if (id.empty() || !(std::isalpha(static_cast<unsigned char>(id[0])) || id[0] == '_')) id = "part_" + id;
  std::string unique = id;
  for (int k = 2; !taken.insert(unique).second; ++k) unique = id + "_" + std::to_string(k);
  return unique;
}

std::string path_data(const SketchOutline& o) {
  std::string d;
  if (!o.curves.empty()) {
    Vec2 lo(o.curves[0].p0), hi(lo);
    for (const auto& b : o.curves) lo = glm::min(lo, glm::min(b.p0, b.m)), hi = glm::max(hi, glm::max(b.p0, b.m));
    const double tiny = 1e-9 * glm::length(hi - lo);
    d = "M " + point_text(o.curves[0].p0);
    for (const auto& b : o.curves) {
      // A segment of no length (the triangle's apex is two of them) would be a node of its own.
      if (glm::length(b.p1 - b.p0) <= tiny && glm::length(b.m - b.p0) <= tiny) continue;
      d += " Q " + point_text(b.m) + " " + point_text(b.p1);
    }
  } else {
    for (size_t i = 0; i < o.points.size(); ++i) d += (i == 0 ? "M " : i == 1 ? " L " : " ") + point_text(o.points[i]);
  }
  return d + " Z";
}

}  // namespace

std::string write_sketch_svg(const std::vector<SketchOutline>& outlines, Vec2 size, const std::optional<SketchBackdrop>& backdrop,
                             const std::string& note) {
  auto set = [](pugi::xml_node n, std::initializer_list<std::pair<const char*, std::string>> attributes) {
    for (const auto& [name, value] : attributes) n.append_attribute(name) = value.c_str();
    return n;
  };
  pugi::xml_document doc;
  set(doc.append_child(pugi::node_declaration), {{"version", "1.0"}, {"encoding", "UTF-8"}});
  std::string comment = " " + note + " ";
  for (size_t at; (at = comment.find("--")) != std::string::npos;) comment.replace(at, 2, "- -");  // "--" ends a comment
  doc.append_child(pugi::node_comment).set_value(comment.c_str());
  auto svg = set(doc.append_child("svg"), {{"xmlns", "http://www.w3.org/2000/svg"},
                                           {"xmlns:xlink", "http://www.w3.org/1999/xlink"},
                                           {"xmlns:inkscape", "http://www.inkscape.org/namespaces/inkscape"},
                                           {"xmlns:sodipodi", "http://sodipodi.sourceforge.net/DTD/sodipodi-0.dtd"},
                                           {"version", "1.1"},
                                           {"width", coordinate(size.x)},
                                           {"height", coordinate(size.y)},
                                           {"viewBox", "0 0 " + coordinate(size.x) + " " + coordinate(size.y)}});
  auto layer = [&](const char* id, const char* label) {
    return set(svg.append_child("g"), {{"id", id}, {"inkscape:groupmode", "layer"}, {"inkscape:label", label}});
  };
  std::set<std::string> taken{"character", "sketch"};
  if (backdrop) {
    // Locked (sodipodi:insensitive) and faint, so that the outlines are what a click takes.
    auto character = set(layer("character", "Character"), {{"sodipodi:insensitive", "true"}, {"style", "opacity:0.6"}});
    set(character.append_child("image"), {{"x", coordinate(backdrop->corner.x)},
                                          {"y", coordinate(backdrop->corner.y)},
                                          {"width", coordinate(backdrop->size.x)},
                                          {"height", coordinate(backdrop->size.y)},
                                          {"preserveAspectRatio", "none"},
                                          {"xlink:href", data_uri("image/png", render::encode_png(backdrop->rgb, backdrop->width,
                                                                                                    backdrop->height))}});
  }
  auto sketch = layer("sketch", "Sketch");
  const std::string stroke = ";stroke-width:" + coordinate(std::max(size.y / 280, 0.001)) + ";stroke-linejoin:round";
  for (const auto& o : outlines)
    set(sketch.append_child("path"), {{"id", xml_id(o.name, taken)},
                                      {"inkscape:label", o.name},
                                      {"style", "fill:none;stroke:" + hex_colour(o.colour) + stroke},
                                      {"d", path_data(o)}});
  std::ostringstream out;
  doc.save(out, "  ", pugi::format_default, pugi::encoding_utf8);
  return out.str();
}

bool is_svgz(const std::string& bytes) {
  return bytes.size() >= 2 && static_cast<unsigned char>(bytes[0]) == 0x1f && static_cast<unsigned char>(bytes[1]) == 0x8b;
}

// zlib's inflate and deflate, told by their window bits to read and write the gzip wrapper.
std::string svgz_to_svg(const std::string& bytes, const std::string& path) {
  if (bytes.size() > 0xffffffffu) throw std::runtime_error(path + ": a compressed SVG over 4 GiB");
  z_stream z{};
  if (inflateInit2(&z, 16 + MAX_WBITS) != Z_OK) throw std::runtime_error(path + ": cannot start reading the compressed SVG");
  z.next_in = reinterpret_cast<Bytef*>(const_cast<char*>(bytes.data()));
  z.avail_in = static_cast<uInt>(bytes.size());
  std::string out;
  int status = Z_OK;
  char chunk[1 << 16];
  while (status == Z_OK) {
    z.next_out = reinterpret_cast<Bytef*>(chunk);
    z.avail_out = sizeof chunk;
    status = inflate(&z, Z_NO_FLUSH);
    out.append(chunk, sizeof chunk - z.avail_out);
    if (out.size() > (size_t(1) << 30)) status = Z_MEM_ERROR;  // no sketch is a gigabyte of text
  }
  inflateEnd(&z);
  if (status != Z_STREAM_END) throw std::runtime_error(path + ": not a readable compressed SVG (gzip: " + (z.msg ? z.msg : "cut short") + ")");
  return out;
}

std::string svg_to_svgz(const std::string& svg) {
  if (svg.size() > 0xffffffffu) throw std::length_error("a sketch over 4 GiB");
  z_stream z{};
  // The gzip header deflate writes has no time and no name unless given one (deflateSetHeader).
  if (deflateInit2(&z, Z_BEST_COMPRESSION, Z_DEFLATED, 16 + MAX_WBITS, 8, Z_DEFAULT_STRATEGY) != Z_OK)
    throw std::runtime_error("cannot start compressing the SVG");
  std::string out(deflateBound(&z, static_cast<uLong>(svg.size())) + 32, '\0');
  z.next_in = reinterpret_cast<Bytef*>(const_cast<char*>(svg.data()));
  z.avail_in = static_cast<uInt>(svg.size());
  z.next_out = reinterpret_cast<Bytef*>(out.data());
  z.avail_out = static_cast<uInt>(out.size());
  const int status = deflate(&z, Z_FINISH);
  out.resize(out.size() - z.avail_out);
  deflateEnd(&z);
  if (status != Z_STREAM_END) throw std::runtime_error("compressing the SVG failed");
  return out;
}

}  // namespace scaffold::sketch
