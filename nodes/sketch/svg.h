// scaffold — sketch library. SPDX-License-Identifier: MIT
// SVG shapes as drawing tools write them (Inkscape, Illustrator, Krita, a browser canvas), in the
// document's user units with every `transform` on the element and its groups applied.
#pragma once

#include <array>
#include <optional>
#include <stdexcept>
#include <string>
#include <vector>

#include "nodes/shape/shape_vector.h"

namespace scaffold::sketch {

using shape::Vec2;

struct Polyline {
  std::vector<Vec2> points;
  bool closed = false;  // ended with Z, or a closed element (polygon, rect, circle, ellipse)
};

// The subpath of a shape that is read as its outline: a closed one before an open one, then the
// largest. Throws std::invalid_argument for none.
const Polyline& outline_subpath(const std::vector<Polyline>& subpaths);

// Whether `p` lies inside the closed polygon (even-odd).
bool inside_polygon(Vec2 p, const std::vector<Vec2>& polygon);

// Shapes joined into one path (Inkscape's Path > Combine, Ctrl+K, which gives the path the last
// shape's id; a PDF's compound path): the subpaths to read each as an outline of its own, those
// apart from each other, none within another, at least two. Subpaths under a hundredth of the
// largest's area (a stray loop) are left out; an open one counts by the area its points enclose
// (a polyline made a path ends where it began without closing). Empty for one shape: a shape
// with a hole or a detail within it, or with one subpath of a size.
std::vector<const Polyline*> combined_shapes(const std::vector<Polyline>& subpaths);

struct SvgShape {
  std::string tag;                      // path, polygon, polyline, rect, circle, ellipse, line
  std::string id, label, data_part;     // id, inkscape:label (or Affinity's serif:id), data-part
  // The nearest group holding this shape alone (Figma's and Affinity's named layers, a TD's group
  // around one outline): its names, as the shape's own.
  struct GroupNames {
    std::string id, label, data_part;
  };
  std::optional<GroupNames> group;
  int line = 0;                         // where the element starts in the file
  std::vector<Polyline> subpaths;
  bool filled_unstroked = false;        // its own fill and stroke="none" attributes: a shape painted, not a line
  std::string element() const;          // <path id="head">
  std::string describe() const;         // <path id="head"> on line 12
};

struct SvgDocument {
  std::vector<SvgShape> shapes;
  // Groups and shapes not drawn (display:none, as an Inkscape layer turned off; visibility:hidden;
  // either set in place or by the file's <style> sheet, as Illustrator hides a layer) that hold a
  // shape; what they hold is not in `shapes`.
  struct Hidden {
    std::string element;  // <g id="sketch" inkscape:label="Sketch"> on line 7
    std::string why;      // display:none, or display:none by the <style> rule `.st1` on line 4
  };
  std::vector<Hidden> hidden;
  // <style> rules that would hide or show elements but whose selectors scaffold does not match
  // (it reads tag, .class and #id, compounds and lists of them), for a warning.
  struct UnreadRule {
    int line = 0;
    std::string selector;  // g > .st1, or an at-rule's head (@media print)
  };
  std::vector<UnreadRule> unread_rules;
  // The pictures drawn (<image>, a scan placed in the page), as `<image id="scan"> on line 5`.
  std::vector<std::string> pictures;
  // Written by Blender's Grease Pencil exporter (its "Generator" comment before the root).
  bool grease_pencil = false;
  double width = 0, height = 0;  // the viewBox (or width/height) in user units, if given
  double x = 0, y = 0;           // the viewBox's corner
};

// Parses an SVG file's text. Throws std::runtime_error "path:line: message" for XML errors, bad
// path data or transforms (naming the element), and a file with no <svg> root.
SvgDocument parse_svg(const std::string& text, const std::string& path);

// Path data ("M 10 10 c 5 0 ..."): every command, absolute and relative, curves flattened.
// Throws std::invalid_argument with the offending position.
std::vector<Polyline> parse_path_data(const std::string& d);

// A cubic Bezier curve's points after `from`, flattened as path data's are (a PDF's paths too).
void append_cubic(std::vector<Vec2>& points, Vec2 from, Vec2 c1, Vec2 c2, Vec2 to);

// Inkscape's compressed SVG (.svgz) is the file through gzip. is_svgz: whether `bytes` start as
// gzip does; svgz_to_svg: the SVG inside (throws naming `path` for a broken stream);
// svg_to_svgz: the SVG compressed, with no timestamp, so the same sketch gives the same bytes.
bool is_svgz(const std::string& bytes);
std::string svgz_to_svg(const std::string& bytes, const std::string& path);
std::string svg_to_svgz(const std::string& svg);

// One part's outline for a sketch file, in the document's user units (y down): a polygon, or a
// closed chain of quadratic Bezier segments (a shape vector's eight, which a drawing tool edits as
// eight nodes).
struct SketchOutline {
  std::string name;
  std::vector<Vec2> points;
  std::vector<shape::Bezier> curves;
  std::array<float, 3> colour{0, 0, 0};
};
// A picture drawn beneath the outlines, and where it stands in user units: its pixels, RGB (0..1)
// rows from the top, which each writer encodes as its format holds a picture (an SVG a PNG, a PDF
// its samples).
struct SketchBackdrop {
  std::vector<float> rgb;
  int width = 0, height = 0;
  Vec2 corner{0, 0}, size{0, 0};
};
// A sketch as Inkscape and LoadSketch read it: a `size` page (user units, the viewBox) with a
// locked layer holding the backdrop, if any, under a layer of one path per outline, each named by
// its `id` and `inkscape:label` (not `data-part`, which would outrank the label a user renames in
// Inkscape's Objects panel). `note` goes into a comment at the top.
std::string write_sketch_svg(const std::vector<SketchOutline>& outlines, Vec2 size, const std::optional<SketchBackdrop>& backdrop,
                             const std::string& note);

}  // namespace scaffold::sketch
