// scaffold — sketch library. SPDX-License-Identifier: MIT
// From drawn shapes to named part outlines in mesh space: strokes closed, checked, named by their
// labels or identified from the layout through the anatomy, given their anatomical directions,
// and mapped onto the target mesh.
#pragma once

#include <memory>
#include <string>
#include <vector>

#include "nodes/anatomy/anatomy.h"
#include "nodes/mesh/mesh.h"
#include "nodes/shape/values.h"
#include "nodes/sketch/svg.h"

namespace scaffold::sketch {

using shape::Vec2;

// One drawn closed stroke (or element) before it is named.
struct Drawn {
  std::vector<Vec2> points;  // sketch units, y down
  bool closed = false;       // closed by the file (Z, polygon...); open strokes get their gap closed
  // data-part, inkscape:label, id, then those of a group holding it alone: the first that names a
  // part wins
  std::vector<std::string> labels;
  std::string id;            // for anatomy = "none" naming
  std::string origin;        // "sketch.svg:12 <path id="head">", for messages
  std::string advice;        // added to an error about this shape's outline: what to do about it
};

struct SketchOptions {
  const anatomy::Anatomy* anatomy = nullptr;  // nullptr: anatomy = "none"
  std::string fit = "height";                 // "height" or "none"
  const Mesh* target_mesh = nullptr;
  const Parts* target_parts = nullptr;
  std::string units = "user units";
};

// An SVG file's shapes as drawn outlines: one per element, its closed subpath (the largest, if
// it has several), labelled by data-part, inkscape:label and id. Throws std::runtime_error for a
// file with no shapes, and as parse_svg does; `warnings` collects empty shapes and extra subpaths.
std::vector<Drawn> drawn_from_svg(const std::string& path, std::vector<std::string>& warnings);

// Throws std::runtime_error naming the element and the part for every bad input: a missing part,
// two outlines claiming one part, a zero-area or self-intersecting outline, a gap too wide to
// close. `warnings` collects what a user can live with.
std::shared_ptr<shape::Outlines> build_outlines(std::vector<Drawn> drawn, const SketchOptions& options,
                                                std::vector<std::string>& warnings);

// Closes a hand-drawn stroke: trims an overshoot past its start, or bridges a small gap. Throws
// std::invalid_argument when the ends are too far apart.
std::vector<Vec2> close_stroke(const std::vector<Vec2>& points);

// A shape's subpaths as outlines of their own where they are shapes joined into one path
// (combined_shapes), each from `origin` ("... (its subpath k of n)") and named `id`_k if `id` is
// given, with a warning that says so and `how` they came to be one; none for one shape.
std::vector<Drawn> combined_outlines(const std::vector<Polyline>& subpaths, const std::string& origin, const std::string& how,
                                     const std::string& id, std::vector<std::string>& warnings);

// Assigns unlabelled outlines to the anatomy's parts from the drawn layout: parts that hang
// together touch, limbs sit on their side of the body (`_l` on the viewer's right), and
// above/below hints order the spine. `fixed[p]` is the outline already labelled for part p
// (or -1). Returns, per part, its outline index, or throws naming what does not fit.
std::vector<int> identify_parts(const anatomy::Anatomy& a, const std::vector<std::vector<Vec2>>& outlines,
                                const std::vector<int>& fixed, const std::vector<std::string>& origins);

}  // namespace scaffold::sketch
