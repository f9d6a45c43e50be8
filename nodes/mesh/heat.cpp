// scaffold — mesh library. SPDX-License-Identifier: MIT
// The one translation unit that solves with Eigen's sparse Cholesky.
#include "nodes/mesh/heat.h"

#include "graph/diagnostics.h"
#include "nodes/mesh/segment.h"
#include "nodes/mesh/surface.h"

#include <Eigen/Sparse>
#include <Eigen/SparseCholesky>
#include <algorithm>
#include <cmath>
#include <nlohmann/json.hpp>
#include <stdexcept>

#include <limits>

#include "nodes/geometry/triangle_tree.h"
#include "nodes/shape/json_file.h"

namespace scaffold {

std::map<std::string, glm::vec3> load_joints(const std::string& text, const std::string& path) {
  const nlohmann::ordered_json doc = shape::parse_json_file(text, path);
  if (!doc.is_object() || !doc.contains("format") || doc["format"] != 1 || !doc.contains("joints") || !doc["joints"].is_object())
    throw std::runtime_error(path + ": expected {\"format\": 1, \"joints\": {\"name\": [x, y, z], ...}}");
  std::map<std::string, glm::vec3> out;
  size_t cursor = text.find("\"joints\"");
  if (cursor == std::string::npos) cursor = 0;
  for (const auto& [name, v] : doc["joints"].items()) {
    const int line = shape::json_key_line(text, name, cursor);
    // Within a float's range too: a typo's 1e300 had become an infinite joint.
    auto valid = [](const nlohmann::ordered_json& x) {
      return x.is_number() && std::isfinite(x.get<double>()) && std::abs(x.get<double>()) <= std::numeric_limits<float>::max();
    };
    if (!v.is_array() || v.size() != 3 || !valid(v[0]) || !valid(v[1]) || !valid(v[2]))
      throw std::runtime_error(path + (line ? ":" + std::to_string(line) : "") + ": joint '" + name + "' must be [x, y, z]");
    out[name] = glm::vec3(v[0].get<float>(), v[1].get<float>(), v[2].get<float>());
  }
  return out;
}

void require_joints(const anatomy::Anatomy& an, const std::map<std::string, glm::vec3>& joints, const std::string& source) {
  for (const auto& bone : an.skeleton)
    for (const std::string* j : {&bone.from, &bone.to})
      if (!joints.count(*j)) {
        std::vector<std::string> names;
        for (const auto& [name, _] : joints) names.push_back(name);
        const std::string near = graph::nearest(*j, names);
        throw std::runtime_error(source + ": no joint '" + *j + "', which the bone on line " + std::to_string(bone.line) + " of " + an.path +
                                 " needs" + (near.empty() ? "" : "; did you mean '" + near + "'?"));
      }
}

namespace {
glm::dvec3 closest_on_segment(const glm::dvec3& p, const glm::dvec3& a, const glm::dvec3& b) {
  const glm::dvec3 ab = b - a;
  const double l = glm::dot(ab, ab);
  const double t = l > 0 ? std::clamp(glm::dot(p - a, ab) / l, 0.0, 1.0) : 0.0;
  return a + t * ab;
}
double segment_distance(const glm::dvec3& p, const glm::dvec3& a, const glm::dvec3& b) { return glm::length(p - closest_on_segment(p, a, b)); }
}  // namespace

Parts segment_by_heat(const Mesh& mesh, const anatomy::Anatomy& an, const std::map<std::string, glm::vec3>& joints,
                      std::vector<std::string>& warnings) {
  if (an.skeleton.empty()) throw std::runtime_error(an.path + ": the anatomy has no skeleton template ('bone' lines) to heat from");
  const size_t B = an.skeleton.size(), P = an.parts.size(), V = mesh.vertex_count();
  const Surface surface = make_surface(mesh);
  auto norm = [&](glm::vec3 p) { return surface.to_unit(p); };

  require_joints(an, joints, "the joints given");
  std::vector<glm::dvec3> ja(B), jb(B);
  for (size_t b = 0; b < B; ++b) {
    const auto& bone = an.skeleton[b];
    ja[b] = norm(joints.at(bone.from));
    jb[b] = norm(joints.at(bone.to));
  }

  const std::vector<int>& weld = surface.weld;
  const std::vector<glm::dvec3>& pos = surface.pos;
  const size_t N = pos.size();

  // Cotangent Laplacian and lumped areas (degenerate triangles are already left out).
  std::vector<Eigen::Triplet<double>> trip;
  std::vector<double> area(N, 0);
  for (const auto& t : surface.triangles) {
    const int idx[3] = {static_cast<int>(t.x), static_cast<int>(t.y), static_cast<int>(t.z)};
    const double dbl = glm::length(glm::cross(pos[idx[1]] - pos[idx[0]], pos[idx[2]] - pos[idx[0]]));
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
  if (surface.degenerate) warnings.push_back(std::to_string(surface.degenerate) + " degenerate triangles skipped");

  // Heat: each vertex is heated by its nearest visible bone, 1 / d^2 (Baran and Popovic use c = 1):
  // the nearest bone whose closest point the straight line from the vertex reaches without
  // crossing the surface, so that the side of the chest is heated by the spine, not by the arm
  // hanging beside it. A bone behind the vertex's tangent plane is taken as seen without casting
  // (the line runs into the body, where only a fold could hide it): on human.zae that spares
  // four casts in five, for the same labels on BCN_Epileptic within 0.1%. A vertex that sees no
  // bone (a bone outside a thin part, an open mesh) takes the nearest.
  const geometry::TriangleTree occluder(pos, surface.triangles);
  // Vertex normals, turned outward: files wind their triangles either way, so the sign comes from
  // the enclosed volume (positive when the triangles wind counter-clockwise seen from outside).
  std::vector<glm::dvec3> normal(N, glm::dvec3(0));
  double volume = 0;
  for (const auto& t : surface.triangles) {
    const glm::dvec3 n = glm::cross(pos[t.y] - pos[t.x], pos[t.z] - pos[t.x]);
    normal[t.x] += n, normal[t.y] += n, normal[t.z] += n;
    volume += glm::dot(pos[t.x], glm::cross(pos[t.y], pos[t.z]));
  }
  if (volume < 0)
    for (auto& n : normal) n = -n;
  std::vector<int> nearest(N, 0);
  std::vector<double> heat(N, 0);
  std::vector<std::pair<double, int>> order(B);
  for (size_t i = 0; i < N; ++i) {
    for (size_t b = 0; b < B; ++b) order[b] = {segment_distance(pos[i], ja[b], jb[b]), static_cast<int>(b)};
    std::sort(order.begin(), order.end());
    double best = order[0].first;
    nearest[i] = order[0].second;
    for (const auto& [d, b] : order) {
      const glm::dvec3 q = closest_on_segment(pos[i], ja[b], jb[b]);
      const bool behind = glm::dot(q - pos[i], normal[i]) < 0;
      // A cast starts a hair inside, so that the vertex's own triangles do not count.
      if (behind || !occluder.blocked(pos[i] + 1e-3 * (q - pos[i]), q)) {
        best = d, nearest[i] = b;
        break;
      }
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
  // A piece of the mesh apart from the body (a spider's leg, an ear) moves with its main part: the
  // vertices of it that heat gives that part's parent are the piece's root when they are buried
  // inside another piece (the line out along their normal runs into a surface), and go with the
  // rest of the piece, or the deformers would tear them from it. Unburied ones stay (a separate
  // head whose neck shows).
  {
    const Pieces pieces = find_pieces(surface);
    const std::vector<int>& piece = pieces.of;
    const std::vector<std::vector<int>>& members = pieces.members;
    const size_t body = pieces.largest();
    std::vector<std::vector<size_t>> verts_of(members.size());
    for (size_t v = 0; v < V; ++v)
      if (piece[weld[v]] >= 0) verts_of[piece[weld[v]]].push_back(v);
    for (size_t c = 0; c < members.size(); ++c) {
      if (c == body || verts_of[c].empty()) continue;
      std::vector<size_t> votes(P, 0);
      for (size_t v : verts_of[c]) ++votes[out.labels[v]];
      const int main = static_cast<int>(std::max_element(votes.begin(), votes.end()) - votes.begin());
      const int up = an.parts[main].parent;
      if (up < 0 || votes[up] == 0) continue;
      for (size_t v : verts_of[c]) {
        const glm::dvec3 p = pos[weld[v]], n = glm::length(normal[weld[v]]) > 0 ? glm::normalize(normal[weld[v]]) : glm::dvec3(0);
        if (out.labels[v] == up && occluder.blocked(p + 1e-4 * n, p + n)) {
          out.labels[v] = static_cast<uint16_t>(main);
          std::fill_n(&out.weights[v * P], P, 0.f);
          out.weights[v * P + main] = 1;
        }
      }
    }
  }
  // A part whose bone lies deep inside its neighbours (a cartoon's neck under a big jaw) can end
  // up the strongest nowhere. Every part downstream needs an outline, so it takes the vertices
  // where its weight is highest, and the user is told.
  std::vector<size_t> count(P, 0);
  for (auto l : out.labels) ++count[l];
  for (size_t p = 0; p < P; ++p) {
    const bool driven = std::any_of(an.skeleton.begin(), an.skeleton.end(), [&](const auto& b) { return b.part == static_cast<int>(p); });
    if (count[p] || !driven || V == 0) continue;
    std::vector<std::pair<float, size_t>> by_weight;
    for (size_t v = 0; v < V; ++v)
      if (out.weights[v * P + p] > 0) by_weight.emplace_back(out.weights[v * P + p], v);
    const size_t take = std::min(by_weight.size(), std::max<size_t>(8, V / 1000));
    std::partial_sort(by_weight.begin(), by_weight.begin() + take, by_weight.end(), std::greater<>());
    for (size_t i = 0; i < take; ++i) out.labels[by_weight[i].second] = static_cast<uint16_t>(p);
    if (take)
      warnings.push_back("part '" + an.parts[p].name + "' is the strongest at no vertex (its bone lies deep inside its neighbours); it takes the " +
                         std::to_string(take) + " vertices where its weight is highest: check the picture, or move its joints with a joints file");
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
  out.axes = anatomy::anatomical_axes(an);
  return out;
}

}  // namespace scaffold
