// scaffold — deformation library. SPDX-License-Identifier: MIT
// Lattice-based deformation (paper section 5): one FFD lattice per part built from its shape
// vector, and Sederberg-Parry trivariate Bernstein FFD from the source lattices to the target ones.
#pragma once

#include <string>
#include <vector>

#include "graph/value.h"
#include "nodes/mesh/mesh.h"
#include "nodes/shape/values.h"

namespace scaffold::deform {

struct Lattice {
  std::string part;
  int nx = 5, ny = 5, nz = 2;
  std::vector<glm::dvec2> points;  // the front-view control net, nx * ny, row-major from the top row
  double depth = 0;                // z extent; 0: from the mesh's part (auto)
  shape::ShapeVector frame;        // the vector it was built from: a close first guess for inversion
  glm::dvec2 at(int i, int j) const { return points[static_cast<size_t>(j) * nx + i]; }
};

struct Lattices : graph::Value {
  static constexpr std::string_view kTypeName = "Lattices";
  std::vector<Lattice> items;
  const Lattice* find(const std::string& part) const;
  std::vector<std::string> names() const;  // the parts, in order
  std::string_view type_name() const override { return kTypeName; }
  void serialize(graph::Writer& w) const override;
  static std::shared_ptr<const Lattices> deserialize(graph::Reader& r);
};

// Paper 5 a-c: the unit lattice's boundary points at regular {s,t} intervals on the vector's blend
// (the grid's corners at the primitives' corners, t = 1, 3, 5, 7), interior points interpolated
// along each row, then placed as the vector says. Throws std::invalid_argument for divisions < 2.
Lattice build_lattice(const std::string& part, const shape::ShapeVector& v, int nx, int ny, int nz, double depth);

// Per vertex: its lattice coordinates in the source lattice of each part it belongs to.
struct FfdBinding : graph::Value {
  static constexpr std::string_view kTypeName = "FfdBinding";
  struct Influence {
    uint16_t part;
    float weight;
    glm::dvec3 uvw;
    // What the source lattice's map misses of the vertex at uvw (zero where the inversion
    // converged); carried into the target so that an identity target is exact everywhere.
    glm::dvec2 residual;
  };
  std::vector<std::vector<Influence>> vertices;
  std::vector<double> z0, z1;  // per part, the lattice's depth range (from the mesh for auto depth)
  size_t unconverged = 0;      // vertices whose own part's lattice inversion missed by over 0.1% of it

  std::string_view type_name() const override { return kTypeName; }
  void serialize(graph::Writer& out) const override;
  static std::shared_ptr<const FfdBinding> deserialize(graph::Reader& in);
};

// Inverts every vertex into the source lattices of the parts whose smooth weight on it is at least
// `min_weight`, by Newton's method from its place in the lattice's unit frame (a coarse grid search
// is the fallback). A neighbouring part's lattice that does not reach the vertex fades out.
FfdBinding bind_ffd(const Mesh& mesh, const Parts& parts, const Lattices& source, double min_weight = 0.02);

// The new positions: each influence evaluates its target lattice at the vertex's coordinates, and
// the results blend by the smooth part weights, so that part borders neither tear nor shrink.
std::vector<glm::vec3> apply_ffd(const Mesh& mesh, const Parts& parts, const FfdBinding& binding, const Lattices& target);

// The Bezier map of a lattice's front net at (u, v), and its inverse: exposed for tests. The
// inverse is false for a point outside the net's image, and (u, v) is then the net's nearest point
// to it over [-0.25, 1.25]^2.
glm::dvec2 evaluate_net(const Lattice& l, double u, double v);
bool invert_net(const Lattice& l, glm::dvec2 p, double& u, double& v);
// A box holding the net's image over that domain; bind_ffd tries a neighbour's lattice only on a
// vertex near it.
void net_bounds(const Lattice& l, glm::dvec2& lo, glm::dvec2& hi);

}  // namespace scaffold::deform
