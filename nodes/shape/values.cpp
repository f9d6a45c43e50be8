// scaffold — shape library. SPDX-License-Identifier: MIT
#include "nodes/shape/values.h"

#include "graph/diagnostics.h"
#include "nodes/shape/json_file.h"

#include <algorithm>
#include <cmath>
#include <nlohmann/json.hpp>
#include <stdexcept>

namespace scaffold::shape {
namespace {
const bool kOutlines = graph::register_value_type_of<Outlines>("named closed 2D outlines, front view");
const bool kVectors = graph::register_value_type_of<ShapeVectors>("one shape vector per part");
}  // namespace

const Outline* Outlines::find(const std::string& name) const {
  for (const auto& o : items)
    if (o.name == name) return &o;
  return nullptr;
}

void Outlines::serialize(graph::Writer& w) const {
  w.str(space);
  w.u64(items.size());
  for (const auto& o : items) {
    w.str(o.name);
    w.vec(o.points);
    w.u32(o.direction ? 1 : 0);
    w.pod(o.direction.value_or(Vec2{0, 0}));
    w.str(o.origin);
  }
}

std::shared_ptr<const Outlines> Outlines::deserialize(graph::Reader& r) {
  auto v = std::make_shared<Outlines>();
  v->space = r.str();
  const uint64_t n = r.u64();
  for (uint64_t i = 0; i < n; ++i) {
    Outline o;
    o.name = r.str();
    o.points = r.vec<Vec2>();
    const bool has = r.u32();
    const Vec2 d = r.pod<Vec2>();
    if (has) o.direction = d;
    o.origin = r.str();
    v->items.push_back(std::move(o));
  }
  return v;
}

std::vector<std::string> ShapeVectors::names() const {
  std::vector<std::string> out;
  for (const auto& v : items) out.push_back(v.name);
  return out;
}

const ShapeVector* ShapeVectors::find(const std::string& name) const {
  for (const auto& v : items)
    if (v.name == name) return &v.vector;
  return nullptr;
}

std::string missing_part_message(const std::string& part, const std::string& what, const std::vector<std::string>& named,
                                 const std::vector<std::string>& parts) {
  std::vector<std::string> strangers;
  for (const std::string& n : named)
    if (std::find(parts.begin(), parts.end(), n) == parts.end()) strangers.push_back(n);
  const std::string near = graph::nearest(part, strangers);
  const std::string whose = what.substr(0, what.find(' '));  // "target" of "target vector"
  return "part '" + part + "' has no " + what +
         (near.empty() ? "" : "; the " + whose + " has one for '" + near + "', which is no part of the mesh: did you mean '" + part + "'?");
}

void ShapeVectors::serialize(graph::Writer& w) const {
  w.u64(items.size());
  for (const auto& v : items) {
    w.str(v.name);
    w.pod(v.vector);
  }
}

std::shared_ptr<const ShapeVectors> ShapeVectors::deserialize(graph::Reader& r) {
  auto v = std::make_shared<ShapeVectors>();
  const uint64_t n = r.u64();
  for (uint64_t i = 0; i < n; ++i) {
    NamedVector nv;
    nv.name = r.str();
    nv.vector = r.pod<ShapeVector>();
    v->items.push_back(std::move(nv));
  }
  return v;
}

std::string vectors_to_json(const ShapeVectors& v) {
  // ordered_json keeps the parts in their order, so diffs stay small.
  nlohmann::ordered_json parts = nlohmann::ordered_json::object();
  for (const auto& [name, s] : v.items) {
    parts[name] = {{"center", {s.center.x, s.center.y}},
                   {"width", s.width},
                   {"height", s.height},
                   {"rotation", s.rotation},
                   {"weights", {{"square", s.weights.square}, {"triangle", s.weights.triangle}, {"circle", s.weights.circle}}},
                   {"error", s.error}};
    if (s.reversed) parts[name]["reversed"] = true;  // only when set, so hand-written files need not say it
  }
  nlohmann::ordered_json doc = {{"format", 1}, {"parts", parts}};
  return doc.dump(2) + "\n";
}

std::shared_ptr<ShapeVectors> vectors_from_json(const std::string& text, const std::string& path) {
  nlohmann::ordered_json doc = parse_json_file(text, path);
  auto fail = [&](const std::string& what) -> void { throw std::runtime_error(path + ": " + what); };
  auto line_of = [&](const std::string& key, size_t& from) { return json_key_line(text, key, from); };
  size_t cursor = text.find("\"parts\"");
  if (cursor == std::string::npos) cursor = 0;
  if (!doc.is_object()) fail("expected an object {\"format\": 1, \"parts\": {...}}");
  if (!doc.contains("format") || doc["format"] != 1) fail("expected \"format\": 1");
  if (!doc.contains("parts") || !doc["parts"].is_object()) fail("expected \"parts\": {...}");
  auto out = std::make_shared<ShapeVectors>();
  for (const auto& item : doc["parts"].items()) {
    const std::string& name = item.key();  // not a structured binding: clang 14 cannot capture one
    const auto& p = item.value();
    size_t part_at = cursor;
    const int line = line_of(name, part_at);
    if (line) cursor = part_at + 1;
    auto bad = [&](const std::string& what) {
      throw std::runtime_error(path + (line ? ":" + std::to_string(line) : "") + ": part '" + name + "': " + what);
    };
    // A key misspelt by hand would be dropped without a word ("rotaton": 0.5 read as no turn).
    // "comment" is JSON's stand-in for a comment, and is let be.
    auto known_keys = [&](const nlohmann::ordered_json& j, const std::vector<std::string>& keys, const std::string& in) {
      if (!j.is_object()) return;
      for (const auto& [key, value] : j.items())
        if (key != "comment" && std::find(keys.begin(), keys.end(), key) == keys.end()) {
          size_t at = part_at;
          const int key_line = line_of(key, at);
          const std::string near = graph::nearest(key, keys);
          throw std::runtime_error(path + (key_line ? ":" + std::to_string(key_line) : "") + ": part '" + name + "': unknown key '" + key +
                                   "'" + in + (near.empty() ? "" : "; did you mean '" + near + "'?"));
        }
    };
    known_keys(p, {"center", "width", "height", "rotation", "rotation_deg", "weights", "error", "reversed"}, "");
    if (p.contains("weights")) known_keys(p["weights"], {"square", "triangle", "circle"}, " in 'weights'");
    auto number = [&](const nlohmann::ordered_json& j, const char* key) -> double {
      if (!j.contains(key)) bad(std::string("'") + key + "' is missing");
      if (!j[key].is_number()) bad(std::string("'") + key + "' must be a number");
      const double v = j[key].get<double>();
      if (!std::isfinite(v)) bad(std::string("'") + key + "' is not finite");
      return v;
    };
    if (!p.is_object()) bad("expected an object");
    ShapeVector s;
    if (!p.contains("center") || !p["center"].is_array() || p["center"].size() != 2 || !p["center"][0].is_number() ||
        !p["center"][1].is_number())
      bad("'center' must be [x, y]");
    s.center = {p["center"][0].get<double>(), p["center"][1].get<double>()};
    s.width = number(p, "width");
    s.height = number(p, "height");
    if (!(s.width > 0) || !(s.height > 0)) bad("width and height must be positive");
    // Radians, as SaveVectors writes them; a hand edit may think in degrees: "rotation_deg" takes
    // degrees, and a rotation of more than a whole turn, which no fit writes, is refused rather
    // than spun round (45 read as radians is 2.6 turns, and ends 58 degrees round).
    if (p.contains("rotation") && p.contains("rotation_deg")) bad("give 'rotation' (radians) or 'rotation_deg' (degrees), not both");
    s.rotation = p.contains("rotation") ? number(p, "rotation") : p.contains("rotation_deg") ? number(p, "rotation_deg") * M_PI / 180 : 0;
    if (p.contains("rotation_deg") && std::abs(s.rotation) > 2 * M_PI) bad("'rotation_deg' is more than a whole turn (360)");
    if (p.contains("rotation") && std::abs(s.rotation) > 2 * M_PI)
      bad("'rotation' " + graph::brief_number(s.rotation) + " is more than a whole turn: it is in radians (" + graph::brief_number(s.rotation) +
          " degrees would be " + graph::brief_number(s.rotation * M_PI / 180) + "); for degrees, write \"rotation_deg\"");
    if (!p.contains("weights") || !p["weights"].is_object()) bad("'weights' must be {\"square\": a, \"triangle\": b, \"circle\": c}");
    const auto& w = p["weights"];
    s.weights = {number(w, "square"), number(w, "triangle"), number(w, "circle")};
    if (s.weights.square < 0 || s.weights.triangle < 0 || s.weights.circle < 0) bad("weights cannot be negative");
    const double sum = s.weights.sum();
    if (!(sum > 0)) bad("weights sum to zero");
    // Hand-edited weights rarely sum to exactly 1: scale them, as a user would mean. Weights so
    // scaled, written and read again sum to 1 within a rounding, and are kept as they are, so
    // that a file read and written again does not change in its last digits (found by fuzzing).
    if (std::abs(sum - 1) > 1e-12) s.weights = {s.weights.square / sum, s.weights.triangle / sum, s.weights.circle / sum};
    s.error = p.contains("error") ? number(p, "error") : 0;
    if (p.contains("reversed")) {
      if (!p["reversed"].is_boolean()) bad("'reversed' must be true or false");
      s.reversed = p["reversed"].get<bool>();
    }
    out->items.push_back({name, s});
  }
  return out;
}

}  // namespace scaffold::shape
