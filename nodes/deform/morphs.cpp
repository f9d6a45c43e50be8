// scaffold — deformation library. SPDX-License-Identifier: MIT
#include "nodes/deform/morphs.h"

#include <algorithm>
#include <array>
#include <climits>
#include <cmath>

#include "nodes/deform/rig.h"

namespace scaffold::deform {

void follow_with_morphs(const Mesh& original, Mesh& deformed, const NormalClasses* classes) {
  if (deformed.morphs.empty()) return;
  const size_t n = original.positions.size();
  // Copies of a vertex along a UV or material seam move their offsets alike, or the shape would
  // open the seam: the fit is made once per place.
  const Places at_place = places(original.positions);
  const std::vector<uint32_t>&welded = at_place.of, &first = at_place.first;
  const size_t w = first.size();
  // Only the places a shape moves need the map: a face's shapes move a face.
  std::vector<uint8_t> needed(w, 0);
  for (const MorphTarget& t : deformed.morphs)
    for (size_t v = 0; v < n; ++v)
      if (t.positions[v] != glm::vec3(0)) needed[welded[v]] = 1;
  // Each place's neighbours (compressed rows) and its normal before and after (area-weighted).
  std::vector<uint32_t> start(w + 1, 0), ring;
  for (const auto& t : original.triangles)
    for (int k = 0; k < 3; ++k) start[welded[t[k]] + 1] += 2;
  for (size_t v = 0; v < w; ++v) start[v + 1] += start[v];
  ring.resize(start[w]);
  std::vector<uint32_t> fill(start.begin(), start.end() - 1);
  std::vector<glm::dvec3> normal0(w, glm::dvec3(0)), normal1(w, glm::dvec3(0));
  auto at = [&](const Mesh& m, uint32_t place) { return glm::dvec3(m.positions[first[place]]); };
  for (const auto& t : original.triangles) {
    const glm::uvec3 c(welded[t.x], welded[t.y], welded[t.z]);
    const glm::dvec3 a0 = glm::cross(at(original, c.y) - at(original, c.x), at(original, c.z) - at(original, c.x));
    const glm::dvec3 a1 = glm::cross(at(deformed, c.y) - at(deformed, c.x), at(deformed, c.z) - at(deformed, c.x));
    for (int k = 0; k < 3; ++k) {
      normal0[c[k]] += a0, normal1[c[k]] += a1;
      ring[fill[c[k]]++] = c[(k + 1) % 3], ring[fill[c[k]]++] = c[(k + 2) % 3];
    }
  }
  // Per place, the gradient F = (sum y x^T) (sum x x^T)^-1 over the differences x (rest) -> y
  // (deformed) to the places two rings around it, which on a curved surface span all three
  // directions, so that an affine map is found exactly. Where they lie nearly in a plane (a flat
  // patch: the spread's determinant below a ten-thousandth of an even spread's), the normal too,
  // as long as the mean difference before and after, says how the map stretches across the surface.
  std::vector<glm::mat3> gradient(w, glm::mat3(1));
  std::vector<uint32_t> seen(w, UINT32_MAX), near;
  for (uint32_t v = 0; v < w; ++v) {
    if (!needed[v]) continue;
    near.clear();
    seen[v] = v;
    for (uint32_t i = start[v]; i < start[v + 1]; ++i) {
      const uint32_t u = ring[i];
      if (seen[u] != v) seen[u] = v, near.push_back(u);
      for (uint32_t k = start[u]; k < start[u + 1]; ++k)
        if (seen[ring[k]] != v) seen[ring[k]] = v, near.push_back(ring[k]);
    }
    if (near.empty()) continue;  // a lone vertex: its offsets are kept as they were
    glm::dmat3 xx(0), yx(0);
    double rest_length = 0, moved_length = 0;
    for (uint32_t u : near) {
      const glm::dvec3 x = at(original, u) - at(original, v), y = at(deformed, u) - at(deformed, v);
      xx += glm::outerProduct(x, x), yx += glm::outerProduct(y, x);
      rest_length += glm::length(x), moved_length += glm::length(y);
    }
    const double trace = xx[0][0] + xx[1][1] + xx[2][2];
    if (!(trace > 0)) continue;
    if (glm::determinant(xx) < 1e-4 * trace * trace * trace / 27) {
      const double l0 = glm::length(normal0[v]), l1 = glm::length(normal1[v]);
      if (l0 > 0 && l1 > 0) {
        const double count = static_cast<double>(near.size());
        const glm::dvec3 x = normal0[v] / l0 * (rest_length / count), y = normal1[v] / l1 * (moved_length / count);
        xx += glm::outerProduct(x, x), yx += glm::outerProduct(y, x);
      }
    }
    const double det = glm::determinant(xx);
    if (!(std::abs(det) > 1e-12 * trace * trace * trace)) continue;  // degenerate: the offsets are kept
    gradient[v] = glm::mat3(yx * glm::inverse(xx));
  }
  // Each vertex's triangles (compressed rows), for the normals a shape changes.
  std::vector<uint32_t> tri_start(n + 1, 0), tri_of(3 * deformed.triangles.size());
  for (const auto& t : deformed.triangles)
    for (int k = 0; k < 3; ++k) ++tri_start[t[k] + 1];
  for (size_t v = 0; v < n; ++v) tri_start[v + 1] += tri_start[v];
  std::vector<uint32_t> tri_fill(tri_start.begin(), tri_start.end() - 1);
  for (uint32_t f = 0; f < deformed.triangles.size(); ++f)
    for (int k = 0; k < 3; ++k) tri_of[tri_fill[deformed.triangles[f][k]]++] = f;
  // A vertex's normal as compute_normals makes it (area-weighted), of the deformed surface with
  // `offsets` added, or without.
  // With `classes`, over the triangles of every vertex of its class, as compute_normals sums them.
  const bool classed = classes && classes->of.size() == n;
  auto normal_at = [&](uint32_t v, const std::vector<glm::vec3>* offsets) {
    glm::vec3 sum(0);
    auto add = [&](uint32_t w) {
      for (uint32_t i = tri_start[w]; i < tri_start[w + 1]; ++i) {
        const glm::uvec3 t = deformed.triangles[tri_of[i]];
        auto q = [&](uint32_t u) { return offsets ? deformed.positions[u] + (*offsets)[u] : deformed.positions[u]; };
        sum += glm::cross(q(t.y) - q(t.x), q(t.z) - q(t.x));
      }
    };
    if (!classed) add(v);
    else
      for (uint32_t k = classes->first[classes->of[v]]; k < classes->first[classes->of[v] + 1]; ++k) add(classes->members[k]);
    const float len = glm::length(sum);
    return len > 0 && std::isfinite(len) ? sum / len : glm::vec3(0, 1, 0);
  };
  // Each shape: its offsets through the gradient (a zero offset stays zero), and its normal
  // offsets made anew at the corners of the triangles it moves (elsewhere none).
  std::vector<uint32_t> moved, corners, stamp(n, UINT32_MAX);
  for (size_t s = 0; s < deformed.morphs.size(); ++s) {
    MorphTarget& t = deformed.morphs[s];
    moved.clear();
    for (uint32_t v = 0; v < n; ++v)
      if (t.positions[v] != glm::vec3(0)) moved.push_back(v), t.positions[v] = gradient[welded[v]] * t.positions[v];
    if (t.normals.empty()) continue;
    std::fill(t.normals.begin(), t.normals.end(), glm::vec3(0));
    corners.clear();
    for (uint32_t v : moved)
      for (uint32_t i = tri_start[v]; i < tri_start[v + 1]; ++i)
        for (uint32_t c : {deformed.triangles[tri_of[i]].x, deformed.triangles[tri_of[i]].y, deformed.triangles[tri_of[i]].z})
          if (stamp[c] != s) stamp[c] = static_cast<uint32_t>(s), corners.push_back(c);
    if (classed)  // a copy whose class-mate's triangles move has its normal moved too
      for (size_t i = 0, end = corners.size(); i < end; ++i)
        for (uint32_t k = classes->first[classes->of[corners[i]]]; k < classes->first[classes->of[corners[i]] + 1]; ++k)
          if (const uint32_t m = classes->members[k]; stamp[m] != s) stamp[m] = static_cast<uint32_t>(s), corners.push_back(m);
    for (uint32_t c : corners) t.normals[c] = normal_at(c, &t.positions) - normal_at(c, nullptr);
  }
}

std::vector<glm::vec3> shaped(const Mesh& mesh, const Animation* animation, float time) {
  const size_t n = mesh.morphs.size();
  std::vector<float> weight(n);
  for (size_t s = 0; s < n; ++s) weight[s] = mesh.morphs[s].weight;
  if (animation && !animation->weights.times.empty()) {
    const MorphWeights& w = animation->weights;
    const KeySpan k = key_span(w.times, time, w.step);
    for (size_t s = 0; s < n; ++s) weight[s] = (1 - k.f) * w.values[k.a * n + s] + k.f * w.values[k.b * n + s];
  }
  std::vector<glm::vec3> out = mesh.positions;
  for (size_t s = 0; s < n; ++s)
    if (weight[s] != 0)
      for (size_t v = 0; v < out.size(); ++v) out[v] += weight[s] * mesh.morphs[s].positions[v];
  return out;
}

void finish_deformation(const Mesh& original, const Parts& parts, Mesh& deformed) {
  std::vector<size_t> lost(parts.names.size(), 0);
  for (size_t v = 0; v < deformed.positions.size(); ++v)
    if (const glm::vec3& p = deformed.positions[v]; !std::isfinite(p.x) || !std::isfinite(p.y) || !std::isfinite(p.z))
      ++lost[v < parts.labels.size() ? parts.labels[v] : 0];
  std::string which;
  for (size_t p = 0; p < lost.size(); ++p)
    if (lost[p]) which += (which.empty() ? "" : ", ") + ("'" + parts.names[p] + "' (" + std::to_string(lost[p]) + (lost[p] == 1 ? " vertex)" : " vertices)"));
  if (!which.empty())
    throw std::runtime_error("the deformation took part(s) " + which +
                             " to no finite place: a target vector is out of all proportion (its width, height or centre)");
  const NormalClasses classes = normal_classes(original);
  compute_normals(deformed, classes);
  follow_with_skin(original, deformed);
  follow_with_morphs(original, deformed, &classes);
}

}  // namespace scaffold::deform
