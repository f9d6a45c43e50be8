// scaffold — deformation library. SPDX-License-Identifier: MIT
#include "nodes/deform/morphs.h"

#include <Eigen/Dense>
#include <algorithm>
#include <array>
#include <cmath>
#include <map>

#include "nodes/deform/rig.h"

namespace scaffold::deform {

namespace {
Eigen::Vector3d to_eigen(const glm::vec3& v) { return Eigen::Vector3d(v.x, v.y, v.z); }
}  // namespace

void follow_with_morphs(const Mesh& original, Mesh& deformed) {
  if (deformed.morphs.empty()) return;
  const size_t n = original.positions.size();
  // Copies of a vertex along a UV or material seam move their offsets alike, or the shape would
  // open the seam: the fit is made once per place.
  std::map<std::array<float, 3>, uint32_t> place_of;
  std::vector<uint32_t> welded(n), first;
  for (size_t v = 0; v < n; ++v) {
    const glm::vec3 p = original.positions[v];
    auto [it, fresh] = place_of.emplace(std::array<float, 3>{p.x, p.y, p.z}, static_cast<uint32_t>(first.size()));
    if (fresh) first.push_back(static_cast<uint32_t>(v));
    welded[v] = it->second;
  }
  const size_t w = first.size();
  std::vector<std::vector<uint32_t>> ring(w);
  std::vector<glm::dvec3> normal0(w, glm::dvec3(0)), normal1(w, glm::dvec3(0));
  for (const auto& t : original.triangles) {
    const glm::uvec3 c(welded[t.x], welded[t.y], welded[t.z]);
    auto at = [&](const Mesh& m, uint32_t k) { return glm::dvec3(m.positions[first[k]]); };
    const glm::dvec3 a0 = glm::cross(at(original, c.y) - at(original, c.x), at(original, c.z) - at(original, c.x));
    const glm::dvec3 a1 = glm::cross(at(deformed, c.y) - at(deformed, c.x), at(deformed, c.z) - at(deformed, c.x));
    for (int k = 0; k < 3; ++k) {
      normal0[c[k]] += a0, normal1[c[k]] += a1;
      ring[c[k]].push_back(c[(k + 1) % 3]), ring[c[k]].push_back(c[(k + 2) % 3]);
    }
  }
  for (auto& r : ring) {
    std::sort(r.begin(), r.end());
    r.erase(std::unique(r.begin(), r.end()), r.end());
  }
  // Per place, the gradient F = (sum y x^T) (sum x x^T)^-1 over the differences x (rest) -> y
  // (deformed) to the places two rings around it, which on a curved surface span all three
  // directions, so that an affine map is found exactly. Where they lie nearly in a plane (a flat
  // patch), the normal too, as long as the mean difference before and after, says how the map
  // stretches across the surface.
  std::vector<glm::mat3> gradient(w, glm::mat3(1));
  std::vector<uint32_t> near;
  for (uint32_t v = 0; v < w; ++v) {
    near.clear();
    for (uint32_t u : ring[v]) {
      near.push_back(u);
      for (uint32_t q : ring[u]) near.push_back(q);
    }
    std::sort(near.begin(), near.end());
    near.erase(std::unique(near.begin(), near.end()), near.end());
    if (near.size() < 2) continue;  // a lone vertex: its offsets are kept as they were
    Eigen::Matrix3d xx = Eigen::Matrix3d::Zero(), yx = Eigen::Matrix3d::Zero();
    double rest_length = 0, moved_length = 0;
    for (uint32_t u : near) {
      if (u == v) continue;
      const Eigen::Vector3d x = to_eigen(original.positions[first[u]]) - to_eigen(original.positions[first[v]]);
      const Eigen::Vector3d y = to_eigen(deformed.positions[first[u]]) - to_eigen(deformed.positions[first[v]]);
      xx += x * x.transpose(), yx += y * x.transpose();
      rest_length += x.norm(), moved_length += y.norm();
    }
    const Eigen::SelfAdjointEigenSolver<Eigen::Matrix3d> spread(xx, Eigen::EigenvaluesOnly);
    if (spread.eigenvalues()(0) < 1e-4 * spread.eigenvalues()(2)) {
      const double l0 = glm::length(normal0[v]), l1 = glm::length(normal1[v]);
      if (l0 > 0 && l1 > 0) {
        const double count = static_cast<double>(near.size() - 1);
        const glm::dvec3 x = normal0[v] / l0 * (rest_length / count), y = normal1[v] / l1 * (moved_length / count);
        const Eigen::Vector3d ex(x.x, x.y, x.z), ey(y.x, y.y, y.z);
        xx += ex * ex.transpose(), yx += ey * ex.transpose();
      }
    }
    const Eigen::FullPivLU<Eigen::Matrix3d> lu(xx);
    if (lu.rank() < 3) continue;
    const Eigen::Matrix3d f = yx * lu.inverse();
    for (int r = 0; r < 3; ++r)
      for (int c = 0; c < 3; ++c) gradient[v][c][r] = static_cast<float>(f(r, c));
  }
  Mesh shaped;  // the deformed mesh with one blend shape's offsets added, for its normals
  shaped.triangles = deformed.triangles;
  for (MorphTarget& t : deformed.morphs) {
    for (size_t v = 0; v < n; ++v) t.positions[v] = gradient[welded[v]] * t.positions[v];
    if (t.normals.empty()) continue;
    shaped.positions = deformed.positions;
    for (size_t v = 0; v < n; ++v) shaped.positions[v] += t.positions[v];
    compute_normals(shaped);
    for (size_t v = 0; v < n; ++v) t.normals[v] = shaped.normals[v] - deformed.normals[v];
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

void finish_deformation(const Mesh& original, Mesh& deformed) {
  compute_normals(deformed);
  follow_with_skin(original, deformed);
  follow_with_morphs(original, deformed);
}

}  // namespace scaffold::deform
