// scaffold — shape library. SPDX-License-Identifier: MIT
// The Outlines and ShapeVectors values.
#pragma once

#include <optional>
#include <string>
#include <vector>

#include "graph/value.h"
#include "nodes/shape/shape_vector.h"

namespace scaffold::shape {

struct Outline {
  std::string name;             // the part (or the element's id with anatomy = "none")
  std::vector<Vec2> points;     // closed: the last point joins the first
  std::optional<Vec2> direction;  // the part's anatomical direction, when known
  std::string origin;           // where it came from, for messages: "sketch.svg:12 <path id=...>"
};

// Named closed 2D outlines: front view, in mesh space or sketch units.
struct Outlines : graph::Value {
  static constexpr std::string_view kTypeName = "Outlines";
  std::vector<Outline> items;
  std::string space = "mesh";  // "mesh", or the sketch's units ("user units", "pixels")
  const Outline* find(const std::string& name) const;
  std::string_view type_name() const override { return kTypeName; }
  void serialize(graph::Writer& w) const override;
  static std::shared_ptr<const Outlines> deserialize(graph::Reader& r);
};

struct NamedVector {
  std::string name;
  ShapeVector vector;
};

// One shape vector per part, in the order of the outlines they were fitted to.
struct ShapeVectors : graph::Value {
  static constexpr std::string_view kTypeName = "ShapeVectors";
  std::vector<NamedVector> items;
  const ShapeVector* find(const std::string& name) const;
  std::vector<std::string> names() const;  // the parts, in order
  std::string_view type_name() const override { return kTypeName; }
  void serialize(graph::Writer& w) const override;
  static std::shared_ptr<const ShapeVectors> deserialize(graph::Reader& r);
};

// The error for a part of the mesh that `named` (the parts a value holds vectors or lattices for)
// lacks: "part 'abdomen' has no target vector", and, where `named` holds a name that is no part
// of the mesh near it (a hand-edited vectors file's typo), "; the target has one for 'abdomn',
// which is no part of the mesh: did you mean 'abdomen'?".
std::string missing_part_message(const std::string& part, const std::string& what, const std::vector<std::string>& named,
                                 const std::vector<std::string>& parts);

// The vectors JSON users edit by hand:
// {"format": 1, "parts": {"head": {"center": [x, y], "width": w, "height": h, "rotation": r,
//   "weights": {"square": a, "triangle": b, "circle": c}, "error": e}, ...}}
std::string vectors_to_json(const ShapeVectors& v);
// Parses that JSON; errors name `path` and the part ("vectors.json: part 'head': ...").
std::shared_ptr<ShapeVectors> vectors_from_json(const std::string& text, const std::string& path);

}  // namespace scaffold::shape
