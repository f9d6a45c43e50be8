// scaffold — deformation library. SPDX-License-Identifier: MIT
#include "nodes/deform/metrics.h"

#include <algorithm>
#include <cmath>
#include <map>
#include <nlohmann/json.hpp>
#include <stdexcept>

#include "nodes/deform/folds.h"
#include "nodes/mesh/segment.h"
#include "nodes/shape/fit.h"

namespace scaffold::deform {

double polygon_iou(const std::vector<glm::dvec2>& a, const std::vector<glm::dvec2>& b) {
  glm::dvec2 lo(1e300), hi(-1e300);
  for (const auto* poly : {&a, &b})
    for (const auto& p : *poly) lo = glm::min(lo, p), hi = glm::max(hi, p);
  const int n = 512;
  const glm::dvec2 size = glm::max(hi - lo, glm::dvec2(1e-12));
  std::vector<uint8_t> mask(static_cast<size_t>(n) * n, 0);
  std::vector<double> xs;
  for (int which = 0; which < 2; ++which) {
    const auto& poly = which ? b : a;
    for (int y = 0; y < n; ++y) {
      const double sy = lo.y + (y + 0.5) * size.y / n;
      xs.clear();
      for (size_t i = 0; i < poly.size(); ++i) {
        const glm::dvec2 p = poly[i], q = poly[(i + 1) % poly.size()];
        if ((p.y > sy) != (q.y > sy)) xs.push_back(p.x + (sy - p.y) / (q.y - p.y) * (q.x - p.x));
      }
      std::sort(xs.begin(), xs.end());
      for (size_t k = 0; k + 1 < xs.size(); k += 2)
        for (int x = 0; x < n; ++x) {
          const double sx = lo.x + (x + 0.5) * size.x / n;
          if (sx >= xs[k] && sx < xs[k + 1]) mask[static_cast<size_t>(y) * n + x] |= static_cast<uint8_t>(1 << which);
        }
    }
  }
  size_t both = 0, either = 0;
  for (uint8_t m : mask) both += m == 3, either += m != 0;
  return either ? double(both) / double(either) : 0;
}

Metrics measure(const Mesh& original, const Mesh& deformed, const Parts& parts, const shape::Outlines* outlines,
                const shape::ShapeVectors* target) {
  if (original.vertex_count() != deformed.vertex_count() || original.triangles != deformed.triangles)
    throw std::runtime_error("the deformed mesh's topology differs from the original's");
  Metrics m;
  // Per part: the deformed part's hull against the drawn outline and against the target vector,
  // refitted along its anatomical direction on the deformed mesh (a raised arm along the arm).
  const shape::Outlines hulls = outlines || target ? part_hulls(deformed, parts, 64) : shape::Outlines{};
  double sum = 0;
  int counted = 0;
  for (size_t p = 0; p < parts.names.size() && (outlines || target); ++p) {
    PartMetrics pm;
    pm.part = parts.names[p];
    const auto& hull = hulls.items[p];
    if (outlines)
      if (const shape::Outline* o = outlines->find(pm.part)) {
        pm.iou = polygon_iou(hull.points, o->points);
        sum += pm.iou, ++counted;
        m.min_iou = m.min_iou < 0 ? pm.iou : std::min(m.min_iou, pm.iou);
      }
    if (target)
      if (const shape::ShapeVector* t = target->find(pm.part)) {
        shape::FitOptions opt;
        opt.direction = hull.direction;
        const shape::ShapeVector got = shape::fit_shape_vector(hull.points, opt);
        pm.center_error = glm::length(got.center - t->center) / t->height;
        pm.size_error = std::max(std::abs(got.width / t->width - 1), std::abs(got.height / t->height - 1));
        double d = std::fmod(std::abs(got.rotation - t->rotation), M_PI);
        pm.rotation_error = std::min(d, M_PI - d) * 180 / M_PI;
      }
    m.parts.push_back(pm);
  }
  if (counted) m.mean_iou = sum / counted;

  // Flipped triangles: the normal turned more than a right angle from where the turn of its part
  // puts the original's, so that an arm raised over the head does not count its triangles
  // flipped (folds.h).
  m.flipped_triangles =
      flipped_triangles(original, deformed.positions, parts.labels, part_turns(original, deformed.positions, parts.labels, parts.names.size())).size();
  // Edges: stretch, and the change of dihedral angle over part borders.
  // Every edge once, with the faces on it: the triangles' sides bucketed by their lower end
  // (linear), each small bucket sorted by the other end, so that runs of one edge lie together.
  struct Side {
    uint32_t b, face;
    bool operator<(const Side& o) const { return b != o.b ? b < o.b : face < o.face; }
  };
  const size_t V = original.vertex_count();
  std::vector<uint32_t> first(V + 1, 0);
  for (const auto& t : original.triangles)
    for (auto [i, j] : {std::pair{t.x, t.y}, std::pair{t.y, t.z}, std::pair{t.z, t.x}}) ++first[std::min(i, j) + 1];
  for (size_t v = 0; v < V; ++v) first[v + 1] += first[v];
  std::vector<Side> sides(first[V]);
  {
    std::vector<uint32_t> fill(first.begin(), first.end() - 1);
    for (size_t f = 0; f < original.triangles.size(); ++f) {
      const auto& t = original.triangles[f];
      for (auto [i, j] : {std::pair{t.x, t.y}, std::pair{t.y, t.z}, std::pair{t.z, t.x}})
        sides[fill[std::min(i, j)]++] = {std::max(i, j), static_cast<uint32_t>(f)};
    }
  }
  struct Edge {
    uint32_t a, b;
    uint32_t faces, face0, face1;  // how many faces, and the first two
  };
  std::vector<Edge> edges;
  edges.reserve(sides.size() / 2 + 1);
  for (size_t a = 0; a < V; ++a) {
    std::sort(sides.begin() + first[a], sides.begin() + first[a + 1]);
    for (uint32_t i = first[a]; i < first[a + 1]; ++i) {
      if (i == first[a] || sides[i].b != sides[i - 1].b) edges.push_back({static_cast<uint32_t>(a), sides[i].b, 0, 0, 0});
      Edge& e = edges.back();
      if (e.faces == 0) e.face0 = sides[i].face;
      else if (e.faces == 1) e.face1 = sides[i].face;
      ++e.faces;
    }
  }
  auto normal = [](const Mesh& mesh, const glm::uvec3& t) {
    const glm::dvec3 a = mesh.positions[t.x], b = mesh.positions[t.y], c = mesh.positions[t.z];
    const glm::dvec3 n = glm::cross(b - a, c - a);
    const double l = glm::length(n);
    return l > 0 ? n / l : glm::dvec3(0);
  };
  std::vector<double> stretch;
  stretch.reserve(edges.size());
  double dsum = 0;
  for (const Edge& e : edges) {
    const double l0 = glm::length(glm::dvec3(original.positions[e.a]) - glm::dvec3(original.positions[e.b]));
    const double l1 = glm::length(glm::dvec3(deformed.positions[e.a]) - glm::dvec3(deformed.positions[e.b]));
    if (l0 > 0 && l1 > 0) stretch.push_back(std::max(l1 / l0, l0 / l1));
    if (e.faces != 2 || parts.labels[e.a] == parts.labels[e.b]) continue;
    auto angle = [&](const Mesh& mesh) {
      const glm::dvec3 n0 = normal(mesh, mesh.triangles[e.face0]), n1 = normal(mesh, mesh.triangles[e.face1]);
      return std::acos(std::clamp(glm::dot(n0, n1), -1.0, 1.0)) * 180 / M_PI;
    };
    const double change = std::abs(angle(deformed) - angle(original));
    dsum += change;
    m.border_dihedral_max = std::max(m.border_dihedral_max, change);
    ++m.border_edges;
  }
  if (m.border_edges) m.border_dihedral_mean = dsum / m.border_edges;
  if (!stretch.empty()) {
    const size_t k = static_cast<size_t>(0.99 * (stretch.size() - 1));
    m.stretch_max = *std::max_element(stretch.begin(), stretch.end());
    std::nth_element(stretch.begin(), stretch.begin() + static_cast<std::ptrdiff_t>(k), stretch.end());
    m.stretch_p99 = stretch[k];
  }
  return m;
}

std::string metrics_to_json(const Metrics& m) {
  nlohmann::ordered_json parts = nlohmann::ordered_json::object();
  auto num = [](double v) { return v < 0 ? nlohmann::ordered_json(nullptr) : nlohmann::ordered_json(std::round(v * 1e4) / 1e4); };
  for (const auto& p : m.parts)
    parts[p.part] = {{"iou", num(p.iou)},
                     {"vector", {{"center_error", num(p.center_error)}, {"size_error", num(p.size_error)}, {"rotation_error_deg", num(p.rotation_error)}}}};
  nlohmann::ordered_json doc = {{"format", 1},
                                {"mean_iou", num(m.mean_iou)},
                                {"min_iou", num(m.min_iou)},
                                {"flipped_triangles", m.flipped_triangles},
                                {"stretch", {{"max", num(m.stretch_max)}, {"p99", num(m.stretch_p99)}}},
                                {"border_smoothness", {{"edges", m.border_edges},
                                                       {"mean_dihedral_change_deg", num(m.border_dihedral_mean)},
                                                       {"max_dihedral_change_deg", num(m.border_dihedral_max)}}},
                                {"parts", parts}};
  return doc.dump(2) + "\n";
}

}  // namespace scaffold::deform
