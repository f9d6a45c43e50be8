// scaffold — deformation library. SPDX-License-Identifier: MIT
#include "nodes/deform/lattice.h"

#include "graph/serialize.h"

#include <algorithm>
#include <cmath>
#include <stdexcept>

#include "nodes/deform/props.h"
#include "nodes/shape/st_space.h"

namespace scaffold::deform {
namespace {
const bool kRegistered = graph::register_value_type_of<Lattices>("FFD lattices, one per part");

// Bernstein basis of degree n at t, and its derivative if `db` is given, by the recurrences (no
// factorials, no pow).
void bernstein(int n, double t, double* b, double* db) {
  double lower[64];  // degree n - 1
  b[0] = 1;
  for (int k = 1; k <= n; ++k) {
    if (k == n)
      for (int i = 0; i < n; ++i) lower[i] = b[i];
    double prev = 0;
    for (int i = 0; i < k; ++i) {
      const double cur = b[i];
      b[i] = prev * t + cur * (1 - t);
      prev = cur;
    }
    b[k] = prev * t;
  }
  if (!db) return;
  if (n == 0) {
    db[0] = 0;
    return;
  }
  for (int i = 0; i <= n; ++i) db[i] = n * ((i > 0 ? lower[i - 1] : 0) - (i < n ? lower[i] : 0));
}

glm::dvec2 net(const Lattice& l, double u, double v, glm::dvec2* du, glm::dvec2* dv) {
  double bu[64], dbu[64], bv[64], dbv[64];
  bernstein(l.nx - 1, u, bu, dbu);
  bernstein(l.ny - 1, v, bv, dbv);
  glm::dvec2 p(0), pu(0), pv(0);
  for (int j = 0; j < l.ny; ++j)
    for (int i = 0; i < l.nx; ++i) {
      const glm::dvec2 c = l.at(i, j);
      p += bu[i] * bv[j] * c;
      pu += dbu[i] * bv[j] * c;
      pv += bu[i] * dbv[j] * c;
    }
  if (du) *du = pu;
  if (dv) *dv = pv;
  return p;
}
}  // namespace

std::vector<std::string> Lattices::names() const {
  std::vector<std::string> out;
  for (const Lattice& l : items) out.push_back(l.part);
  return out;
}

const Lattice* Lattices::find(const std::string& part) const {
  for (const auto& l : items)
    if (l.part == part) return &l;
  return nullptr;
}

void Lattices::serialize(graph::Writer& w) const {
  w.u64(items.size());
  for (const auto& l : items) {
    w.str(l.part);
    w.u32(static_cast<uint32_t>(l.nx)), w.u32(static_cast<uint32_t>(l.ny)), w.u32(static_cast<uint32_t>(l.nz));
    w.vec(l.points);
    w.f64(l.depth);
    w.pod(l.frame);
  }
}

std::shared_ptr<const Lattices> Lattices::deserialize(graph::Reader& r) {
  auto out = std::make_shared<Lattices>();
  const uint64_t n = r.u64();
  for (uint64_t k = 0; k < n; ++k) {
    Lattice l;
    l.part = r.str();
    l.nx = static_cast<int>(r.u32()), l.ny = static_cast<int>(r.u32()), l.nz = static_cast<int>(r.u32());
    l.points = r.vec<glm::dvec2>();
    l.depth = r.f64();
    l.frame = r.pod<shape::ShapeVector>();
    if (l.nx < 2 || l.ny < 2 || l.nx > 64 || l.ny > 64 || l.points.size() != static_cast<size_t>(l.nx * l.ny))
      throw graph::CorruptData("lattice of impossible size");
    out->items.push_back(std::move(l));
  }
  return out;
}

Lattice build_lattice(const std::string& part, const shape::ShapeVector& v, int nx, int ny, int nz, double depth) {
  if (nx < 2 || ny < 2 || nz < 2 || nx > 64 || ny > 64) throw std::invalid_argument("lattice divisions must be 2 to 64");
  Lattice l;
  l.part = part, l.nx = nx, l.ny = ny, l.nz = nz, l.depth = depth, l.frame = v;
  l.points.resize(static_cast<size_t>(nx) * ny);
  const shape::Outline8& o = shape::blend(v.weights);
  auto boundary = [&](double t) { return shape::point_at(o, t); };  // s = 1, unit frame
  auto set = [&](int i, int j, glm::dvec2 p) { l.points[static_cast<size_t>(j) * nx + i] = p; };
  // Corners at the primitives' corners; regular t steps along each side, clockwise from the top.
  for (int i = 0; i < nx; ++i) {
    set(i, 0, boundary(std::fmod(7 + 2.0 * i / (nx - 1), 8.0)));  // top: NW (7) through N (0) to NE (1)
    set(i, ny - 1, boundary(5 - 2.0 * i / (nx - 1)));  // bottom: SW (5) through S (4) to SE (3)
  }
  for (int j = 0; j < ny; ++j) {
    set(nx - 1, j, boundary(1 + 2.0 * j / (ny - 1)));  // right: NE (1) through E (2) to SE (3)
    set(0, j, boundary(std::fmod(7 - 2.0 * j / (ny - 1) + 8, 8.0)));  // left: NW (7) through W (6) to SW (5)
  }
  // Interior points: along each row, between its two boundary points, by distance (paper 5 b).
  for (int j = 1; j < ny - 1; ++j)
    for (int i = 1; i < nx - 1; ++i) {
      const double a = double(i) / (nx - 1);
      set(i, j, (1 - a) * l.at(0, j) + a * l.at(nx - 1, j));
    }
  // A vector whose axis points against its part's anatomical direction gets its lattice turned
  // half round, so that row 0 is always the part's anatomical far end and a source and a target
  // lattice pair end to end whichever way each was fitted.
  if (v.reversed) std::reverse(l.points.begin(), l.points.end());
  for (auto& p : l.points) p = v.to_world(p);  // scaled, rotated, translated (paper 5 c)
  return l;
}

glm::dvec2 evaluate_net(const Lattice& l, double u, double v) {
  // The per-edit path: no derivatives.
  double bu[64], bv[64];
  bernstein(l.nx - 1, u, bu, nullptr);
  bernstein(l.ny - 1, v, bv, nullptr);
  glm::dvec2 p(0);
  for (int j = 0; j < l.ny; ++j) {
    glm::dvec2 row(0);
    for (int i = 0; i < l.nx; ++i) row += bu[i] * l.at(i, j);
    p += bv[j] * row;
  }
  return p;
}

namespace {
// The net's domain, where invert_net looks: the unit square and a quarter around it, where its
// polynomial is carried past the lattice a little. A root beyond it is not taken (the polynomial
// folds back out there, and whether Newton found such a root would depend on where it started).
constexpr double kLo = -0.25, kHi = 1.25;

}  // namespace

void net_bounds(const Lattice& l, glm::dvec2& lo, glm::dvec2& hi) {
  // A grid of the net's points over the domain, padded by a twentieth of the lattice: far more
  // than a low-degree patch (5 x 5 is degree 4) bulges between neighbouring grid points.
  lo = glm::dvec2(1e300), hi = glm::dvec2(-1e300);
  constexpr int kSteps = 48;
  for (int a = 0; a <= kSteps; ++a)
    for (int b = 0; b <= kSteps; ++b) {
      const glm::dvec2 q = evaluate_net(l, kLo + (kHi - kLo) * a / kSteps, kLo + (kHi - kLo) * b / kSteps);
      lo = glm::min(lo, q), hi = glm::max(hi, q);
    }
  const double pad = 0.05 * std::max(l.frame.width, l.frame.height);
  lo -= pad, hi += pad;
}

bool invert_net(const Lattice& l, glm::dvec2 p, double& u, double& v) {
  // The lattice is the unit square bent into the blend, so the point's place in the vector's unit
  // frame is a close first guess (row 0 is the top: v grows downward).
  const glm::dvec2 q = l.frame.to_unit(p);
  u = q.x + 0.5, v = 0.5 - q.y;
  if (l.frame.reversed) u = 1 - u, v = 1 - v;  // the lattice is laid out turned half round
  const double scale = std::max(l.frame.width, l.frame.height);
  auto inside = [&] { return u >= kLo && u <= kHi && v >= kLo && v <= kHi; };
  auto newton = [&]() {
    for (int it = 0; it < 40; ++it) {
      glm::dvec2 du, dv;
      const glm::dvec2 r = net(l, u, v, &du, &dv) - p;
      if (glm::length(r) < 1e-12 * scale) return inside();
      const double det = du.x * dv.y - du.y * dv.x;
      if (std::abs(det) < 1e-300) return false;
      double su = (r.x * dv.y - r.y * dv.x) / det, sv = (du.x * r.y - du.y * r.x) / det;
      // Damped: never jump far in one step.
      const double step = std::max(std::abs(su), std::abs(sv));
      if (step > 0.25) su *= 0.25 / step, sv *= 0.25 / step;
      u -= su, v -= sv;
    }
    return inside() && glm::length(evaluate_net(l, u, v) - p) < 1e-9 * scale;
  };
  if (newton()) return true;
  // No root in the domain: the point lies outside the net's image there (beyond a part's lattice).
  // Then the net's nearest point over the domain: the nearest grid point, refined by Gauss-Newton
  // steps kept in the domain and taken only where they come nearer. (Newton alone, with no root to
  // find, would end where its last step left it, and a vertex's place in the lattice, and so the
  // way it moves, would jump with any small change of the lattice.)
  double best = 1e300;
  for (int a = 0; a <= 12; ++a)
    for (int b = 0; b <= 12; ++b) {
      const double uu = kLo + (kHi - kLo) * a / 12, vv = kLo + (kHi - kLo) * b / 12;
      const double d = glm::length(evaluate_net(l, uu, vv) - p);
      if (d < best) best = d, u = uu, v = vv;
    }
  auto nearer = [&](double su, double sv) {  // the step (halved as needed) if it comes nearer
    for (int half = 0; half < 30; ++half, su *= 0.5, sv *= 0.5) {
      const double nu = std::clamp(u - su, kLo, kHi), nv = std::clamp(v - sv, kLo, kHi);
      const double d = glm::length(evaluate_net(l, nu, nv) - p);
      if (d < best) {
        best = d, u = nu, v = nv;
        return true;
      }
    }
    return false;
  };
  for (int it = 0; it < 100; ++it) {
    glm::dvec2 du, dv;
    const glm::dvec2 r = net(l, u, v, &du, &dv) - p;
    if (glm::length(r) < 1e-12 * scale) break;
    // |r|^2's gradient J^T r and Gauss-Newton matrix J^T J; a coordinate held at the square's
    // edge by the gradient stays out of the step.
    double a11 = glm::dot(du, du), a12 = glm::dot(du, dv), a22 = glm::dot(dv, dv);
    double g1 = glm::dot(du, r), g2 = glm::dot(dv, r);
    const bool hold_u = (u <= kLo && g1 > 0) || (u >= kHi && g1 < 0), hold_v = (v <= kLo && g2 > 0) || (v >= kHi && g2 < 0);
    if (hold_u) g1 = 0, a12 = 0, a11 = 1;
    if (hold_v) g2 = 0, a12 = 0, a22 = 1;
    if (g1 == 0 && g2 == 0) break;
    const double det = a11 * a22 - a12 * a12;
    bool moved = false;
    if (det > 1e-12 * a11 * a22) moved = nearer((a22 * g1 - a12 * g2) / det, (a11 * g2 - a12 * g1) / det);
    if (!moved) {  // steepest descent, its length from the quadratic model
      const double curv = g1 * g1 * a11 + 2 * g1 * g2 * a12 + g2 * g2 * a22;
      const double k = curv > 0 ? (g1 * g1 + g2 * g2) / curv : 0.25 / std::max(std::abs(g1), std::abs(g2));
      moved = nearer(k * g1, k * g2);
    }
    if (!moved) break;
  }
  return best < 1e-9 * scale;
}

namespace {
const bool kBindingRegistered = graph::register_value_type_of<FfdBinding>("FFD's per-vertex lattice coordinates (cached between sketch edits)");
}

void FfdBinding::serialize(graph::Writer& w) const {
  std::vector<uint32_t> count;
  std::vector<Influence> all;
  for (const auto& v : vertices) {
    count.push_back(static_cast<uint32_t>(v.size()));
    all.insert(all.end(), v.begin(), v.end());
  }
  w.vec(count);
  w.vec(all);
  w.vec(z0);
  w.vec(z1);
  w.u64(unconverged);
}

std::shared_ptr<const FfdBinding> FfdBinding::deserialize(graph::Reader& r) {
  auto b = std::make_shared<FfdBinding>();
  const auto count = r.vec<uint32_t>();
  const auto all = r.vec<Influence>();
  size_t at = 0;
  for (uint32_t n : count) {
    if (at + n > all.size()) throw graph::CorruptData("FFD binding: influences run short");
    b->vertices.emplace_back(all.begin() + static_cast<std::ptrdiff_t>(at), all.begin() + static_cast<std::ptrdiff_t>(at + n));
    at += n;
  }
  b->z0 = r.vec<double>();
  b->z1 = r.vec<double>();
  b->unconverged = r.u64();
  return b;
}

FfdBinding bind_ffd(const Mesh& mesh, const Parts& parts, const Lattices& source, double min_weight) {
  const size_t P = parts.names.size(), V = mesh.vertex_count();
  if (parts.labels.size() != V || parts.weights.size() != V * P) throw std::runtime_error("parts do not fit the mesh");
  std::vector<const Lattice*> lat(P);
  for (size_t p = 0; p < P; ++p)
    if (!(lat[p] = source.find(parts.names[p])))
      throw std::runtime_error(shape::missing_part_message(parts.names[p], "source lattice", source.names(), parts.names));
  FfdBinding b;
  // Depth: the part's z extent with a margin, unless the lattice gives one (paper 5 d).
  b.z0.assign(P, 1e300), b.z1.assign(P, -1e300);
  for (size_t v = 0; v < V; ++v) {
    if (parts.on_prop(v)) continue;
    const uint16_t p = parts.labels[v];
    b.z0[p] = std::min(b.z0[p], double(mesh.positions[v].z)), b.z1[p] = std::max(b.z1[p], double(mesh.positions[v].z));
  }
  for (size_t p = 0; p < P; ++p) {
    double c = b.z0[p] <= b.z1[p] ? (b.z0[p] + b.z1[p]) / 2 : 0, half = b.z0[p] <= b.z1[p] ? (b.z1[p] - b.z0[p]) * 0.6 : 1;
    if (lat[p]->depth > 0) half = lat[p]->depth / 2;
    b.z0[p] = c - std::max(half, 1e-9), b.z1[p] = c + std::max(half, 1e-9);
  }
  // A neighbour's lattice is only tried on a vertex within reach of its box (see the fade below).
  std::vector<glm::dvec2> box_lo(P), box_hi(P);
  for (size_t p = 0; p < P; ++p) net_bounds(*lat[p], box_lo[p], box_hi[p]);
  b.vertices.resize(V);
  for (size_t v = 0; v < V; ++v) {
    if (parts.on_prop(v)) continue;  // placed rigidly after the lattices (place_props)
    const glm::dvec2 xy(mesh.positions[v].x, mesh.positions[v].y);
    double total = 0;
    for (size_t p = 0; p < P; ++p) {
      const float w = parts.weights[v * P + p];
      if (w < min_weight && p != parts.labels[v]) continue;
      double u = 0, vv = 0;
      const bool own = p == parts.labels[v];
      const double size = std::max(lat[p]->frame.width, lat[p]->frame.height);
      if (!own) {  // beyond its box by 2% of it, the lattice's pull has faded to nothing
        const glm::dvec2 out = glm::max(glm::max(box_lo[p] - xy, xy - box_hi[p]), glm::dvec2(0));
        if (glm::length(out) >= 0.02 * size) continue;
      }
      const bool converged = invert_net(*lat[p], xy, u, vv);
      const glm::dvec2 residual = xy - evaluate_net(*lat[p], u, vv);
      // A neighbour's lattice that does not reach the vertex says nothing about it: its pull fades
      // out as the inversion's miss grows past 1% of the lattice (continuously, so no seam).
      const double miss = glm::length(residual) / size;
      const double fade = own ? 1.0 : std::clamp(2.0 - miss / 0.01, 0.0, 1.0);
      if (fade <= 0) continue;
      if (own && !converged && miss > 1e-3) ++b.unconverged;
      const double w3 = (mesh.positions[v].z - b.z0[p]) / (b.z1[p] - b.z0[p]);
      b.vertices[v].push_back({static_cast<uint16_t>(p), static_cast<float>(w * fade), {u, vv, w3}, residual});
      total += w * fade;
    }
    for (auto& in : b.vertices[v]) in.weight = static_cast<float>(total > 0 ? in.weight / total : 1.0 / b.vertices[v].size());
  }
  return b;
}

std::vector<glm::vec3> apply_ffd(const Mesh& mesh, const Parts& parts, const FfdBinding& b, const Lattices& target) {
  const size_t P = parts.names.size();
  if (b.vertices.size() != mesh.vertex_count() || b.z0.size() != P || b.z1.size() != P)
    throw std::runtime_error("the FFD binding does not fit the mesh");
  for (const auto& v : b.vertices)
    for (const auto& in : v)
      if (in.part >= P) throw std::runtime_error("the FFD binding does not fit the mesh");
  std::vector<const Lattice*> lat(P);
  for (size_t p = 0; p < P; ++p)
    if (!(lat[p] = target.find(parts.names[p])))
      throw std::runtime_error(shape::missing_part_message(parts.names[p], "target lattice", target.names(), parts.names));
  std::vector<glm::vec3> out(mesh.vertex_count());
  for (size_t v = 0; v < out.size(); ++v) {
    glm::dvec3 acc(0);
    for (const auto& in : b.vertices[v]) {
      const glm::dvec2 xy = evaluate_net(*lat[in.part], in.uvw.x, in.uvw.y) + in.residual;
      // Depth is the source's: the paper's lattices work in the front profile.
      const double z = b.z0[in.part] + in.uvw.z * (b.z1[in.part] - b.z0[in.part]);
      acc += double(in.weight) * glm::dvec3(xy, z);
    }
    out[v] = glm::vec3(acc);
  }
  place_props(mesh, parts, out);
  return out;
}

}  // namespace scaffold::deform
