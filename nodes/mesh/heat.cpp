// scaffold — mesh library. SPDX-License-Identifier: MIT
// The one translation unit that solves with Eigen's sparse Cholesky.
#include "nodes/mesh/heat.h"
#include "nodes/mesh/segment.h"

#include <Eigen/Sparse>
#include <Eigen/SparseCholesky>
#include <algorithm>
#include <cmath>
#include <nlohmann/json.hpp>
#include <stdexcept>
#include <unordered_map>

namespace scaffold {

std::map<std::string, glm::vec3> load_joints(const std::string& text, const std::string& path) {
  nlohmann::json doc;
  try {
    doc = nlohmann::json::parse(text);
  } catch (const nlohmann::json::parse_error& e) {
    throw std::runtime_error(path + ": not valid JSON: " + e.what());
  }
  if (!doc.is_object() || doc.value("format", 0) != 1 || !doc.contains("joints") || !doc["joints"].is_object())
    throw std::runtime_error(path + ": expected {\"format\": 1, \"joints\": {\"name\": [x, y, z], ...}}");
  std::map<std::string, glm::vec3> out;
  for (const auto& [name, v] : doc["joints"].items()) {
    if (!v.is_array() || v.size() != 3 || !v[0].is_number() || !v[1].is_number() || !v[2].is_number())
      throw std::runtime_error(path + ": joint '" + name + "' must be [x, y, z]");
    out[name] = glm::vec3(v[0].get<float>(), v[1].get<float>(), v[2].get<float>());
  }
  return out;
}

namespace {
double segment_distance(const glm::dvec3& p, const glm::dvec3& a, const glm::dvec3& b) {
  const glm::dvec3 ab = b - a;
  const double l = glm::dot(ab, ab);
  const double t = l > 0 ? std::clamp(glm::dot(p - a, ab) / l, 0.0, 1.0) : 0.0;
  return glm::length(p - (a + t * ab));
}
}  // namespace

Parts segment_by_heat(const Mesh& mesh, const anatomy::Anatomy& an, const std::map<std::string, glm::vec3>& joints,
                      std::vector<std::string>& warnings) {
  if (an.skeleton.empty()) throw std::runtime_error(an.path + ": the anatomy has no skeleton template ('bone' lines) to heat from");
  const size_t B = an.skeleton.size(), P = an.parts.size(), V = mesh.vertex_count();
  // Work at unit height about the centre, so that nothing below depends on the mesh's units.
  glm::dvec3 lo(1e300), hi(-1e300);
  for (const auto& p : mesh.positions) lo = glm::min(lo, glm::dvec3(p)), hi = glm::max(hi, glm::dvec3(p));
  const double H = std::max(hi.y - lo.y, 1e-30);
  const glm::dvec3 mid = (lo + hi) / 2.0;
  auto norm = [&](glm::vec3 p) { return (glm::dvec3(p) - mid) / H; };

  std::vector<glm::dvec3> ja(B), jb(B);
  for (size_t b = 0; b < B; ++b) {
    const auto& bone = an.skeleton[b];
    for (const std::string* j : {&bone.from, &bone.to})
      if (!joints.count(*j)) throw std::runtime_error("the joints file has no joint '" + *j + "' (needed by the bone on line " + std::to_string(bone.line) + " of " + an.path + ")");
    ja[b] = norm(joints.at(bone.from));
    jb[b] = norm(joints.at(bone.to));
  }

  // Weld vertices at one position (UV seams), so that heat flows across the seam.
  std::vector<int> weld(V);
  std::vector<glm::dvec3> pos;
  {
    struct Key {
      int64_t x, y, z;
      bool operator==(const Key& o) const { return x == o.x && y == o.y && z == o.z; }
    };
    struct KeyHash {
      size_t operator()(const Key& k) const { return std::hash<int64_t>()(k.x * 73856093 ^ k.y * 19349663 ^ k.z * 83492791); }
    };
    std::unordered_map<Key, int, KeyHash> at;
    const double q = 1e-7;  // of the height
    for (size_t v = 0; v < V; ++v) {
      const glm::dvec3 p = norm(mesh.positions[v]);
      const Key k{std::llround(p.x / q), std::llround(p.y / q), std::llround(p.z / q)};
      auto [it, fresh] = at.emplace(k, static_cast<int>(pos.size()));
      if (fresh) pos.push_back(p);
      weld[v] = it->second;
    }
  }
  const size_t N = pos.size();

  // Cotangent Laplacian and lumped areas; degenerate triangles carry no area and are skipped.
  std::vector<Eigen::Triplet<double>> trip;
  std::vector<double> area(N, 0);
  size_t degenerate = 0;
  for (const auto& t : mesh.triangles) {
    const int idx[3] = {weld[t.x], weld[t.y], weld[t.z]};
    const glm::dvec3 a = pos[idx[0]], b = pos[idx[1]], c = pos[idx[2]];
    const double dbl = glm::length(glm::cross(b - a, c - a));
    if (!(dbl > 1e-14) || idx[0] == idx[1] || idx[1] == idx[2] || idx[0] == idx[2]) {
      ++degenerate;
      continue;
    }
    for (int k = 0; k < 3; ++k) {
      const int i = idx[k], j = idx[(k + 1) % 3], o = idx[(k + 2) % 3];
      const glm::dvec3 u = pos[i] - pos[o], w = pos[j] - pos[o];
      // The cotangent of the angle opposite edge ij; clamped at 0 so that a sliver's obtuse angle
      // cannot make the matrix indefinite.
      const double cot = std::max(0.0, glm::dot(u, w) / glm::length(glm::cross(u, w)));
      trip.emplace_back(i, j, -0.5 * cot);
      trip.emplace_back(j, i, -0.5 * cot);
      trip.emplace_back(i, i, 0.5 * cot);
      trip.emplace_back(j, j, 0.5 * cot);
      area[i] += dbl / 6;
    }
  }
  if (degenerate) warnings.push_back(std::to_string(degenerate) + " degenerate triangles skipped");

  // Heat: each vertex is heated by its nearest bone, 1 / d^2 (Baran and Popovic use c = 1).
  std::vector<int> nearest(N, 0);
  std::vector<double> heat(N, 0);
  for (size_t i = 0; i < N; ++i) {
    double best = 1e300;
    for (size_t b = 0; b < B; ++b) {
      const double d = segment_distance(pos[i], ja[b], jb[b]);
      if (d < best) best = d, nearest[i] = static_cast<int>(b);
    }
    const double d = std::max(best, 1e-3);
    // A vertex on no triangle has no area: give it a little, so the system stays definite.
    const double m = area[i] > 0 ? area[i] : 1e-8;
    heat[i] = m / (d * d);
    trip.emplace_back(static_cast<int>(i), static_cast<int>(i), heat[i]);
  }
  Eigen::SparseMatrix<double> A(static_cast<Eigen::Index>(N), static_cast<Eigen::Index>(N));
  A.setFromTriplets(trip.begin(), trip.end());
  Eigen::SimplicialLDLT<Eigen::SparseMatrix<double>> solver(A);
  if (solver.info() != Eigen::Success) throw std::runtime_error(mesh.source + ": bone heat: the system could not be factorised");
  Eigen::MatrixXd rhs = Eigen::MatrixXd::Zero(static_cast<Eigen::Index>(N), static_cast<Eigen::Index>(B));
  for (size_t i = 0; i < N; ++i) rhs(static_cast<Eigen::Index>(i), nearest[i]) = heat[i];
  const Eigen::MatrixXd W = solver.solve(rhs);
  if (solver.info() != Eigen::Success) throw std::runtime_error(mesh.source + ": bone heat: the solve failed");

  Parts out;
  for (const auto& p : an.parts) out.names.push_back(p.name);
  out.labels.assign(V, 0);
  out.weights.assign(V * P, 0.f);
  for (size_t v = 0; v < V; ++v) {
    float* w = &out.weights[v * P];
    double total = 0;
    for (size_t b = 0; b < B; ++b) {
      const double x = std::max(0.0, W(weld[v], static_cast<Eigen::Index>(b)));
      w[an.skeleton[b].part] += static_cast<float>(x);
      total += x;
    }
    if (!(total > 0)) w[an.skeleton[nearest[weld[v]]].part] = 1, total = 1;
    for (size_t p = 0; p < P; ++p) w[p] = static_cast<float>(w[p] / total);
    out.labels[v] = static_cast<uint16_t>(std::max_element(w, w + P) - w);
  }
  std::map<std::string, int> joint_index;
  for (const auto& bone : an.skeleton)
    for (const std::string* j : {&bone.from, &bone.to})
      if (!joint_index.count(*j)) {
        joint_index[*j] = static_cast<int>(out.joint_names.size());
        out.joint_names.push_back(*j);
        out.joint_positions.push_back(joints.at(*j));
      }
  for (const auto& bone : an.skeleton) {
    out.bones.emplace_back(joint_index[bone.from], joint_index[bone.to]);
    out.bone_parts.push_back(bone.part);
  }
  set_part_directions(out, mesh, an);
  return out;
}

}  // namespace scaffold
