// scaffold — mesh library. SPDX-License-Identifier: MIT
#include "nodes/mesh/file_check.h"

#include <algorithm>
#include <charconv>
#include <cmath>
#include <cstdint>
#include <cstring>
#include <limits>
#include <map>
#include <stdexcept>
#include <vector>

#include "graph/diagnostics.h"

namespace scaffold::detail {
namespace {

[[noreturn]] void fail(const std::string& path, size_t line, const std::string& what) {
  throw std::runtime_error(path + ":" + std::to_string(line) + ": " + what);
}

bool is_space(char c) { return c == ' ' || c == '\t' || c == '\r' || c == '\n' || c == '\f' || c == '\v'; }

// The whitespace-separated words of a line, up to a '#' comment.
// `comments`: a word that begins with '#' ends the line. OpenMesh's OBJ reader skips a line that
// begins with one, but reads on past one in a face (`f 1 2 3 # 4` is a quad to it), so a face's
// corners are taken without (face_words).
std::vector<std::string_view> words(std::string_view line, bool comments = true) {
  std::vector<std::string_view> out;
  size_t i = 0;
  while (i < line.size()) {
    while (i < line.size() && is_space(line[i])) ++i;
    if (i >= line.size() || (comments && line[i] == '#')) break;
    const size_t start = i;
    while (i < line.size() && !is_space(line[i])) ++i;
    out.push_back(line.substr(start, i - start));
  }
  return out;
}

// An OBJ line's words as OpenMesh reads them: a face's all of them, '#' or not.
std::vector<std::string_view> face_words(std::string_view line) {
  std::vector<std::string_view> w = words(line);
  if (!w.empty() && w[0] == "f") w = words(line, false);
  return w;
}

// Calls `each(line_number, line)` for every line of `text`.
template <class F>
void for_lines(std::string_view text, F&& each) {
  size_t number = 1, start = 0;
  while (start < text.size()) {
    size_t end = text.find('\n', start);
    if (end == std::string_view::npos) end = text.size();
    each(number++, text.substr(start, end - start));
    start = end + 1;
  }
}

// A finite number, the whole word (a leading '+' allowed, as C's strtod does); with `prefix`, the
// number the word starts with, as a C++ stream reads it (OpenMesh's OBJ reader reads "3.1+e2" as
// 3.1).
// Within a float's range too, which is what a mesh holds: 1e39 is infinite there, and OpenMesh
// left such a vertex's faces out, so that the file "held no faces".
bool number(std::string_view w, double& out, bool prefix = false) {
  if (!prefix) return graph::finite_number(w, out) && std::abs(out) <= std::numeric_limits<float>::max();
  if (!w.empty() && w[0] == '+') w.remove_prefix(1);
  const auto [end, ec] = std::from_chars(w.data(), w.data() + w.size(), out);
  return ec == std::errc() && std::isfinite(out) && std::abs(out) <= std::numeric_limits<float>::max();
}

bool integer(std::string_view w, long long& out, bool prefix = false) {
  if (!w.empty() && w[0] == '+') w.remove_prefix(1);
  const auto [end, ec] = std::from_chars(w.data(), w.data() + w.size(), out);
  return ec == std::errc() && (prefix || end == w.data() + w.size());
}

std::string quoted(std::string_view w) { return "'" + std::string(w.substr(0, 40)) + (w.size() > 40 ? "...'" : "'"); }

// OBJ: OpenMesh reads every vertex first, then the faces, counting vertices again as it goes for
// negative (relative) indices; it looks up a face's vertex index without checking it.
void check_obj(const std::string& path, std::string_view text) {
  long long vertices = 0;
  for_lines(text, [&](size_t n, std::string_view line) {
    const auto w = words(line);
    if (w.empty()) return;
    const size_t need = w[0] == "v" || w[0] == "vn" ? 3 : w[0] == "vt" ? 2 : 0;
    if (!need) return;
    const char* what = w[0] == "v" ? "a vertex ('v')" : w[0] == "vn" ? "a normal ('vn')" : "a texture coordinate ('vt')";
    if (w.size() < need + 1) fail(path, n, std::string(what) + " needs " + (need == 3 ? "three" : "two") + " numbers");
    // One stream reads the numbers in turn: a word with more after its number ("3.1+e2") leaves
    // that for the next read, which fails, so only the last may have more.
    for (size_t k = 1; k <= need; ++k) {
      double x;
      if (!number(w[k], x, k == need)) fail(path, n, std::string(what) + ": " + quoted(w[k]) + " is not a finite number (within a float's range, 3.4e38)");
    }
    vertices += w[0] == "v";
  });
  // Only a corner's vertex index matters: OpenMesh checks texture coordinate and normal indices
  // itself (it passes over one out of range, as before).
  long long seen = 0;  // vertices so far
  for_lines(text, [&](size_t n, std::string_view line) {
    const auto w = face_words(line);
    if (w.empty()) return;
    if (w[0] == "v") ++seen;
    if (w[0] != "f") return;
    for (size_t k = 1; k < w.size(); ++k) {
      const std::string_view corner = w[k], index = corner.substr(0, corner.find('/'));
      long long i;
      // A word that is no index at all, and no v/vt/vn triple, OpenMesh passes over.
      if (corner.find('/') == std::string_view::npos && !integer(corner, i, true)) continue;
      if (index.empty()) fail(path, n, "face corner " + quoted(corner) + " has no vertex index");
      if (!integer(index, i, true)) fail(path, n, "face corner " + quoted(corner) + ": " + quoted(index) + " is not an index");
      // Negative indices count back from the last vertex read so far.
      const long long at = i < 0 ? seen + i + 1 : i;
      if (i == 0 || at < 1 || at > vertices)
        fail(path, n, "face corner " + quoted(corner) + ": vertex " + std::to_string(i) + " is not in the file (it has " +
                          std::to_string(i < 0 ? seen : vertices) + ((i < 0 ? seen : vertices) == 1 ? " vertex" : " vertices") + (i < 0 ? " by then" : "") + ")");
    }
  });
}

// OFF, as text: a header word ending in OFF, the counts, a line per vertex, a line per face. The
// variants with a dimension (4OFF, nOFF) and binary OFF are left to OpenMesh.
void check_off(const std::string& path, std::string_view text) {
  size_t n = 0, start = 0;
  // The next line with words on it; false at the end of the file.
  auto next = [&](std::vector<std::string_view>& w) {
    while (start < text.size()) {
      size_t end = text.find('\n', start);
      if (end == std::string_view::npos) end = text.size();
      ++n;
      const std::string_view line = text.substr(start, end - start);
      w = words(line);
      start = end + 1;
      // OpenMesh's OFF reader takes a comment line for data (after the header it spent 20 s on
      // one, then found no faces).
      if (w.empty() && line.find('#') != std::string_view::npos) fail(path, n, "a comment line in an OFF file is not read: remove it");
      if (!w.empty()) return true;
    }
    return false;
  };
  std::vector<std::string_view> w;
  if (!next(w) || w[0].size() < 3 || w[0].substr(w[0].size() - 3) != "OFF") fail(path, n ? n : 1, "not an OFF file (no OFF header)");
  const std::string_view head = w[0];
  if (head.find_first_of("4n") != std::string_view::npos || (w.size() > 1 && w[1] == "BINARY")) return;
  if (w.size() > 1) fail(path, n, "put the vertex and face counts on the line after " + std::string(head));
  if (!next(w)) fail(path, n, "the file ends before the vertex and face counts");
  long long vertices, faces;
  if (w.size() < 2 || !integer(w[0], vertices) || !integer(w[1], faces) || vertices < 0 || faces < 0)
    fail(path, n, "expected the vertex and face counts");
  if (vertices > static_cast<long long>(text.size()) || faces > static_cast<long long>(text.size()))
    fail(path, n, "counts of " + std::to_string(vertices) + " vertices and " + std::to_string(faces) + " faces are more than the file holds");
  for (long long v = 0; v < vertices; ++v) {
    if (!next(w)) fail(path, n, "the file ends after " + std::to_string(v) + " of its " + std::to_string(vertices) + " vertices");
    double x;
    if (w.size() < 3 || !number(w[0], x) || !number(w[1], x) || !number(w[2], x)) fail(path, n, "a vertex needs three finite numbers (within a float's range, 3.4e38)");
  }
  for (long long f = 0; f < faces; ++f) {
    if (!next(w)) fail(path, n, "the file ends after " + std::to_string(f) + " of its " + std::to_string(faces) + " faces");
    long long corners;
    if (!integer(w[0], corners) || corners < 0 || static_cast<size_t>(corners) + 1 > w.size())
      fail(path, n, "a face is its corner count and that many vertex indices");
    for (long long k = 1; k <= corners; ++k) {
      long long i;
      if (!integer(w[k], i) || i < 0 || i >= vertices)
        fail(path, n, "face index " + quoted(w[k]) + " is not a vertex (the file has " + std::to_string(vertices) + ")");
    }
  }
}

// PLY: the header OpenMesh understands, then each element's items walked (text or binary), face
// indices checked against the vertex count.
void check_ply(const std::string& path, std::string_view bytes) {
  struct Property {
    int size = 0, count_size = 0;  // bytes; count_size > 0 for a list
    bool integral = false, is_signed = false, count_signed = false;
    bool indices = false;  // a face's vertex_indices
  };
  struct Element {
    std::string name;
    long long count = 0;
    size_t line = 0;
    std::vector<Property> properties;
  };
  auto type_size = [](std::string_view t, bool& integral, bool& is_signed) {
    integral = true, is_signed = true;
    if (t == "char" || t == "int8") return 1;
    if (t == "short" || t == "int16") return 2;
    if (t == "int" || t == "int32") return 4;
    is_signed = false;
    if (t == "uchar" || t == "uint8") return 1;
    if (t == "ushort" || t == "uint16") return 2;
    if (t == "uint" || t == "uint32") return 4;
    integral = false, is_signed = true;
    if (t == "float" || t == "float32") return 4;
    if (t == "double" || t == "float64") return 8;
    return 0;
  };
  std::vector<Element> elements;
  int format = -1;  // 0 ascii, 1 little endian, 2 big endian
  size_t n = 0, at = 0;
  bool ended = false;
  while (at < bytes.size() && !ended) {
    size_t end = bytes.find('\n', at);
    if (end == std::string_view::npos) end = bytes.size();
    const auto w = words(bytes.substr(at, end - at));
    ++n;
    at = end + 1;
    if (n == 1) {
      if (w.empty() || w[0] != "ply") fail(path, 1, "not a PLY file (no 'ply' line)");
      continue;
    }
    if (w.empty() || w[0] == "comment" || w[0] == "obj_info") continue;
    if (w[0] == "end_header") {
      ended = true;
    } else if (w[0] == "format") {
      if (w.size() < 2 || (w[1] != "ascii" && w[1] != "binary_little_endian" && w[1] != "binary_big_endian"))
        fail(path, n, "format must be ascii, binary_little_endian or binary_big_endian");
      format = w[1] == "ascii" ? 0 : w[1] == "binary_little_endian" ? 1 : 2;
    } else if (w[0] == "element") {
      Element e;
      if (w.size() != 3 || !integer(w[2], e.count) || e.count < 0) fail(path, n, "expected 'element NAME COUNT'");
      e.name = std::string(w[1]), e.line = n;
      elements.push_back(e);
    } else if (w[0] == "property") {
      if (elements.empty()) fail(path, n, "a property before any element");
      Property p;
      bool integral, is_signed;
      if (w.size() == 5 && w[1] == "list") {
        p.count_size = type_size(w[2], integral, p.count_signed);
        if (!p.count_size || !integral) fail(path, n, "a list's count type must be an integer type, not " + quoted(w[2]));
        p.size = type_size(w[3], p.integral, p.is_signed);
        if (!p.size) fail(path, n, "unknown property type " + quoted(w[3]));
        p.indices = elements.back().name == "face" && (w[4] == "vertex_indices" || w[4] == "vertex_index");
      } else if (w.size() == 3) {
        p.size = type_size(w[1], integral, is_signed);
        if (!p.size) fail(path, n, "unknown property type " + quoted(w[1]));
      } else {
        fail(path, n, "expected 'property TYPE NAME' or 'property list COUNT_TYPE TYPE NAME'");
      }
      elements.back().properties.push_back(p);
    }  // other lines OpenMesh passes over, as Blender 2.4's "Created by ..."
  }
  if (!ended) fail(path, n, "the header has no end_header");
  if (format < 0) fail(path, n, "the header has no format line");
  long long vertices = 0;
  for (const auto& e : elements)
    if (e.name == "vertex") vertices = e.count;
  // Every item takes at least a byte (two in text): a count beyond that is not in the file.
  const size_t body = bytes.size() - std::min(at, bytes.size());
  // One with no property has items of no bytes, but so many of them OpenMesh's reader takes
  // minutes over (found by fuzzing: "element face 24444444444" before a misspelled property).
  for (const auto& e : elements)
    if (static_cast<unsigned long long>(e.count) > body)
      fail(path, e.line,
           "element '" + e.name + "' claims " + std::to_string(e.count) +
               (e.properties.empty() ? " items but has no property line to say what they hold (is a 'property' misspelled?)"
                                     : " items, more than the file holds"));
  if (format == 0) {
    size_t start = std::min(at, bytes.size());
    std::vector<std::string_view> w;
    size_t k = 0;
    // The next word of the body, across lines.
    auto word = [&](const Element& e, long long item) -> std::string_view {
      while (k >= w.size()) {
        if (start >= bytes.size())
          fail(path, n, "the file ends in element '" + e.name + "', item " + std::to_string(item + 1) + " of " + std::to_string(e.count));
        size_t end = bytes.find('\n', start);
        if (end == std::string_view::npos) end = bytes.size();
        w = words(bytes.substr(start, end - start)), k = 0, ++n;
        start = end + 1;
      }
      return w[k++];
    };
    for (const auto& e : elements)
      for (long long item = 0; item < e.count; ++item)
        for (const auto& p : e.properties) {
          long long count = 1;
          if (p.count_size) {
            const std::string_view c = word(e, item);
            if (!integer(c, count) || count < 0) fail(path, n, "a list's count " + quoted(c) + " is not a count");
          }
          for (long long j = 0; j < count; ++j) {
            const std::string_view v = word(e, item);
            double x;
            if (!number(v, x)) fail(path, n, quoted(v) + " is not a number");
            if (p.indices && (x < 0 || x >= double(vertices) || x != std::floor(x)))
              fail(path, n, "face " + std::to_string(item) + ": " + quoted(v) + " is not a vertex (the file has " + std::to_string(vertices) + ")");
          }
        }
    return;
  }
  const bool big = format == 2;
  // An integer of `size` bytes at `p`, in the file's byte order.
  auto read_int = [&](const char* p, int size, bool is_signed) -> long long {
    uint64_t u = 0;
    for (int b = 0; b < size; ++b) u |= uint64_t(uint8_t(p[big ? b : size - 1 - b])) << (8 * (size - 1 - b));
    if (is_signed && size < 8 && (u >> (8 * size - 1)) & 1) return static_cast<long long>(u) - (1LL << (8 * size));
    return static_cast<long long>(u);
  };
  size_t pos = std::min(at, bytes.size());
  for (const auto& e : elements)
    for (long long item = 0; item < e.count; ++item)
      for (const auto& p : e.properties) {
        auto need = [&](size_t b) {
          if (bytes.size() - pos < b)
            fail(path, e.line, "the file ends in element '" + e.name + "', item " + std::to_string(item + 1) + " of " + std::to_string(e.count));
        };
        long long count = 1;
        if (p.count_size) {
          need(p.count_size);
          count = read_int(bytes.data() + pos, p.count_size, p.count_signed);
          pos += p.count_size;
          if (count < 0) fail(path, e.line, "element '" + e.name + "', item " + std::to_string(item + 1) + ": a list of " + std::to_string(count));
        }
        need(static_cast<size_t>(count) * p.size);
        if (p.indices && !p.integral) fail(path, e.line, "face indices must be of an integer type");
        if (p.indices)
          for (long long j = 0; j < count; ++j) {
            const long long i = read_int(bytes.data() + pos + j * p.size, p.size, p.is_signed);
            if (i < 0 || i >= vertices)
              fail(path, e.line, "face " + std::to_string(item) + " names vertex " + std::to_string(i) + "; the file has " + std::to_string(vertices));
          }
        pos += static_cast<size_t>(count) * p.size;
      }
}

}  // namespace

// A name that runs to the end of its line (`usemtl`'s, `newmtl`'s), spaces within it kept:
// from the second word to the end of the last.
std::string name_of(const std::vector<std::string_view>& w) {
  return std::string(w[1].data(), w.back().data() + w.back().size() - w[1].data());
}

ObjTriangles obj_triangles(std::string_view text) {
  ObjTriangles out;
  std::map<std::string, int32_t, std::less<>> index, object_index;
  int32_t current = -1, object = -1;
  long long seen = 0;  // vertices so far, for negative indices
  std::vector<uint32_t> polygon;
  std::vector<int32_t> polygon_normals;
  std::vector<bool> polygon_textured;
  for_lines(text, [&](size_t, std::string_view line) {
    const auto w = face_words(line);
    if (w.empty()) return;
    if (w[0] == "v") ++seen, ++out.vertices, out.coloured_vertices += w.size() >= 7;
    if (w[0] == "vn") {
      double x[3] = {0, 0, 0};
      if (w.size() < 4 || !number(w[1], x[0]) || !number(w[2], x[1]) || !number(w[3], x[2])) x[0] = x[1] = x[2] = 0;
      out.normals.emplace_back(x[0], x[1], x[2]);
    }
    if (w[0] == "mtllib") out.libraries.insert(out.libraries.end(), w.begin() + 1, w.end());
    if (w[0] == "usemtl" && w.size() > 1) {
      auto [it, fresh] = index.emplace(name_of(w), static_cast<int32_t>(out.materials.size()));
      if (fresh) out.materials.push_back(it->first);
      current = it->second;
    }
    if (w[0] == "o" && w.size() > 1) {
      auto [it, fresh] = object_index.emplace(name_of(w), static_cast<int32_t>(out.objects.size()));
      if (fresh) out.objects.push_back(it->first);
      object = it->second;
    }
    if (w[0] != "f") return;
    polygon.clear();
    polygon_normals.clear();
    polygon_textured.clear();
    for (size_t k = 1; k < w.size(); ++k) {
      const std::string_view corner = w[k], at = corner.substr(0, corner.find('/'));
      long long i;
      // As check_obj: a word that is no index, and no v/vt/vn triple, OpenMesh passes over.
      if (corner.find('/') == std::string_view::npos && !integer(corner, i, true)) continue;
      if (!integer(at, i, true)) continue;
      polygon.push_back(static_cast<uint32_t>((i < 0 ? seen + i + 1 : i) - 1));
      // Its normal: the third of v/vt/vn or v//vn, counted back from the last `vn` when negative.
      int32_t normal = -1;
      if (const size_t second = corner.find('/', corner.find('/') + 1); corner.find('/') != std::string_view::npos && second != std::string_view::npos) {
        long long j;
        if (integer(corner.substr(second + 1), j, true)) {
          const long long index = j < 0 ? static_cast<long long>(out.normals.size()) + j : j - 1;
          if (index >= 0 && index < static_cast<long long>(out.normals.size())) normal = static_cast<int32_t>(index);
        }
      }
      polygon_normals.push_back(normal);
      // Its texture coordinates: a second field, v/vt or v/vt/vn, not v//vn.
      const size_t slash = corner.find('/');
      polygon_textured.push_back(slash != std::string_view::npos && slash + 1 < corner.size() && corner[slash + 1] != '/');
    }
    for (size_t k = 2; k < polygon.size(); ++k) {
      const std::array<uint32_t, 3> t = {polygon[0], polygon[k - 1], polygon[k]};
      if (t[0] == t[1] || t[1] == t[2] || t[0] == t[2]) continue;
      out.corners.push_back(t);
      out.material.push_back(current);
      out.object.push_back(object);
      out.corner_normals.push_back({polygon_normals[0], polygon_normals[k - 1], polygon_normals[k]});
      out.corner_textured.push_back({polygon_textured[0], polygon_textured[k - 1], polygon_textured[k]});
    }
  });
  return out;
}

std::map<std::string, MtlMaterial> mtl_materials(std::string_view text) {
  std::map<std::string, MtlMaterial> out;
  MtlMaterial* m = nullptr;
  for_lines(text, [&](size_t, std::string_view line) {
    const auto w = words(line);
    if (w.empty()) return;
    if (w[0] == "newmtl") {
      m = w.size() > 1 ? &out[name_of(w)] : nullptr;
      return;
    }
    if (!m) return;
    double x[3];
    if (w[0] == "Kd" && w.size() >= 4 && number(w[1], x[0]) && number(w[2], x[1]) && number(w[3], x[2]))
      m->coloured = true, m->colour = glm::vec4(x[0], x[1], x[2], m->colour.a);
    else if ((w[0] == "d" || w[0] == "Tr") && w.size() >= 2 && number(w[1], x[0]))
      m->colour.a = static_cast<float>(std::clamp(w[0] == "d" ? x[0] : 1 - x[0], 0.0, 1.0));
    // Blender writes a normal map as map_Bump (scaffold as map_bump and bump), PBR exporters as norm.
    else if ((w[0] == "map_Bump" || w[0] == "map_bump" || w[0] == "bump" || w[0] == "norm") && w.size() >= 2 && m->normal_map.empty())
      m->normal_map = name_of(w);
    else if (w[0] == "map_Kd" && w.size() >= 2 && m->colour_map.empty())
      m->colour_map = name_of(w);
    else if (w[0] == "Ke" && w.size() >= 4 && number(w[1], x[0]) && number(w[2], x[1]) && number(w[3], x[2]))
      m->glow = glm::vec3(x[0], x[1], x[2]);
    else if (w[0] == "map_Ke" && w.size() >= 2 && m->glow_map.empty())
      m->glow_map = name_of(w);
    else if (w[0] == "map_d" && w.size() >= 2 && m->opacity_map.empty())
      m->opacity_map = name_of(w);
  });
  return out;
}

MtlMap mtl_map(std::string_view argument) {
  // How many words each option takes (the MTL specification); -o, -s and -t take one to three
  // numbers, as many as follow.
  static const std::map<std::string_view, int> takes{{"-blendu", 1}, {"-blendv", 1}, {"-bm", 1},      {"-boost", 1},
                                                     {"-cc", 1},     {"-clamp", 1},  {"-imfchan", 1}, {"-mm", 2},
                                                     {"-texres", 1}, {"-type", 1},   {"-o", 3},       {"-s", 3},
                                                     {"-t", 3}};
  MtlMap out;
  size_t at = 0;
  auto next_word = [&](bool take) {
    const size_t a = argument.find_first_not_of(" \t\r", at);
    if (a == std::string_view::npos) return std::string_view();
    const size_t b = std::min(argument.find_first_of(" \t\r", a), argument.size());
    if (take) at = b;
    return argument.substr(a, b - a);
  };
  for (std::string_view w = next_word(false); !w.empty() && w[0] == '-' && takes.count(w); w = next_word(false)) {
    next_word(true);
    const int count = takes.at(w);
    std::vector<double> numbers;
    for (int k = 0; k < count; ++k) {
      double x = 0;
      const bool numeric = number(next_word(false), x);
      if (count == 3 && !numeric) break;  // -o, -s, -t: as many numbers as follow
      next_word(true);
      if (numeric) numbers.push_back(x);
    }
    // v (and w) default to 0 for -o and 1 for -s.
    if (w == "-o" && !numbers.empty()) out.offset = glm::vec2(numbers[0], numbers.size() > 1 ? numbers[1] : 0);
    if (w == "-s" && !numbers.empty()) out.scale = glm::vec2(numbers[0], numbers.size() > 1 ? numbers[1] : 1);
    if (w == "-bm" && !numbers.empty()) out.bump = static_cast<float>(numbers[0]);
  }
  const size_t a = argument.find_first_not_of(" \t\r", at);
  if (a != std::string_view::npos) {
    out.file = std::string(argument.substr(a));
    out.file.erase(out.file.find_last_not_of(" \t\r") + 1);
  }
  return out;
}

void check_mesh_file(const std::string& path, std::string_view bytes, const std::string& ext) {
  // A text format saved as UTF-16 (as some Windows tools save text), which OpenMesh reads as no
  // faces at all.
  if ((ext == ".obj" || ext == ".off") && bytes.size() >= 2 &&
      ((bytes[0] == '\xff' && bytes[1] == '\xfe') || (bytes[0] == '\xfe' && bytes[1] == '\xff')))
    throw std::runtime_error(path + ": the file is UTF-16 text; save it as UTF-8 or ASCII");
  if (ext == ".obj") check_obj(path, bytes);
  else if (ext == ".off") check_off(path, bytes);
  else if (ext == ".ply") check_ply(path, bytes);
}

}  // namespace scaffold::detail
