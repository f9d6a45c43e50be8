// scaffold — deformation library. SPDX-License-Identifier: MIT
// Shape-based geometry warping (paper 6.1): every vertex is mapped through the {s,t} space of its
// part's cage, source to target, and of the neighbouring cage its zone names, and the results
// blend by Eqn 3 (lost from the thesis's text): w_i = (1/s_i) / sum_j (1/s_j).
#pragma once

#include <string>
#include <vector>

#include "nodes/deform/zones.h"
#include "nodes/mesh/mesh.h"
#include "nodes/shape/values.h"

namespace scaffold::deform {

struct WarpOptions {
  bool follow_depth = true;  // scale z about each part's centre by target/source width
  double feather = 0.1;      // zone borders blend over this much s and t; 0: the paper's hard rule
};

// What depends only on the mesh, its parts, the source vectors and the zones: each vertex's
// {s,t} in its own cage and in the neighbouring cage that pulls on it. Computed once; a sketch
// edit only changes the target.
struct Binding {
  struct Vertex {
    uint16_t own = 0;
    float s = 0, t = 0;          // in the own source cage, t in the anatomical frame
    int16_t other = -1;          // the neighbouring part, or -1
    float s2 = 0, t2 = 0;        // in the other source cage, anatomical frame
    float pull = 0;              // the zone's weight on the neighbour, 0..1 (feathered)
  };
  std::vector<Vertex> vertices;
  std::vector<std::string> parts;      // Parts' names, the cages' order
  std::vector<shape::ShapeVector> source;
  std::vector<int> source_turn;        // 0 or 4: how far the source cage's t is from the anatomical frame
  std::vector<double> depth_centre;    // per part, the mean z of its vertices
};

// Throws std::runtime_error naming a part that has no source vector, or a zone naming a part the
// mesh does not have.
Binding bind_st_warp(const Mesh& mesh, const Parts& parts, const shape::ShapeVectors& source, const Zones& zones,
                     const WarpOptions& options);

// The warped positions for a target. Throws naming a part without a target vector.
std::vector<glm::vec3> apply_st_warp(const Mesh& mesh, const Binding& binding, const shape::ShapeVectors& target,
                                     const Zones& zones, const WarpOptions& options);

// 0 or 4: the half turn that brings a cage's t into the anatomical frame the zones are written in,
// judged from where each zone's neighbour stands in `vectors`.
int anatomical_turn(const std::string& part, const shape::ShapeVectors& vectors, const Zones& zones);

}  // namespace scaffold::deform
