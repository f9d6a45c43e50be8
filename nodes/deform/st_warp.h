// scaffold — deformation library. SPDX-License-Identifier: MIT
// Shape-based geometry warping (paper 6.1): every vertex is mapped through the {s,t} space of its
// part's cage, source to target, and of the neighbouring cage its zone names, and the results
// blend by Eqn 3 (lost from the thesis's text): w_i = (1/s_i) / sum_j (1/s_j).
#pragma once

#include <string>
#include <vector>

#include "graph/serialize.h"
#include "graph/value.h"
#include "nodes/deform/folds.h"
#include "nodes/deform/zones.h"
#include "nodes/mesh/mesh.h"
#include "nodes/shape/values.h"

namespace scaffold::deform {

struct WarpOptions {
  bool follow_depth = true;  // scale z about each part's centre by target/source width
  double feather = 0.1;      // zone borders blend over this much s and t; 0: the paper's hard rule
  // How far on each side of a part border (geodesic, over the mesh's height) the two parts' warps
  // blend, half and half at the border; 0 is the paper's rule alone (each vertex through its own
  // part's cage and its zone's neighbour), which can tear where the own part changes.
  double border = 0;
  Unfold unfold = Unfold::Outline;  // repair the folds the warp makes (folds.h)
  // A mesh of at least `coarse_from` welded vertices has its folds repaired first on a coarse copy
  // (folds.h, CoarseCopy) of about `coarse_vertices`, or a third of its welded vertices if that is
  // fewer; coarse_vertices = 0: never. (12,000 rather than 8,000 since the copy keeps its vertices
  // where the surface bends, geometry/decimate.h: measured on the four sketches at 60K, 104K and
  // 235K vertices, 0.88-0.92 of the time, and 23 folds left in all against 64.)
  size_t coarse_from = kFineMeshVertices;
  size_t coarse_vertices = 12000;
  // Measure each vertex's s against its part's own front outline (the convex hull of its
  // vertices), for the zones, Eqn 3's weights and, given the drawn outlines, for landing the
  // part's outline on its drawn one; false: against the source vector's shape, as the thesis
  // does, so that a part misses its drawing by as much as its vector misses its outline.
  bool s_from_outline = true;
  // A zone's neighbour that has turned by d more than the part itself pulls with its weight times
  // cos(d / 2) ^ turn_fade, so that a raised arm drags less of the chest's side with it; 0: the
  // paper's rule.
  double turn_fade = 4;
};

// What depends only on the mesh, its parts, the source vectors and the zones: each vertex's
// influences. Computed once; a sketch edit only changes the target.
//
// The paper maps a vertex through its own part's cage and the neighbour its zone names, which can
// jump where the own part changes: the two sides of a part border go through different cages.
// So within `border` of another part, that part maps the vertex too, as if it were its own, by the
// paper's rule (its cage, the neighbour its zone names, Eqn 3), and the two results blend, half
// and half at the border: the paper's rule deep inside a part, continuous across its borders.
struct Binding : graph::Value {
  static constexpr std::string_view kTypeName = "StWarpBinding";
  struct Influence {
    uint16_t part = 0;
    float weight = 1;            // the part's share of the vertex (Segment's weights, floored)
    float s = 0, t = 0;          // in the part's source cage, t in the anatomical frame
    int16_t other = -1;          // the neighbour the part's zone names, or -1
    float s2 = 0, t2 = 0;        // in the neighbour's source cage, anatomical frame
    float pull = 0;              // the zone's weight on the neighbour, 0..1 (feathered)
    // s is measured against the part's outline (WarpOptions::s_from_outline): s times reach is s
    // in the cage, where its outline stands along the vertex's ray; reach2, the neighbour's.
    float reach = 1, reach2 = 1;
    // depth = "follow": z's offset from the part's midline in depth where the vertex lies along
    // it (deform/st_warp.cpp, `Midline`), which the part's depth scale scales; dz2, the
    // neighbour's.
    float dz = 0, dz2 = 0;
  };
  std::vector<uint32_t> first;         // vertex v's influences: [first[v], first[v + 1])
  std::vector<Influence> influences;
  std::vector<std::string> parts;      // Parts' names, the cages' order
  std::vector<shape::ShapeVector> source;
  std::vector<int> source_turn;        // 0 or 4: how far the source cage's t is from the anatomical frame
  // Per part, whether its depth is a girth that follows its breadth (an arm, the chest) or a
  // length the front view does not show (a foot pointing at the viewer, deeper across its
  // midline than 1.5 times its breadth), which depth = "follow" leaves alone.
  std::vector<uint8_t> depth_is_girth;
  std::vector<uint16_t> labels;        // Segment's, for the folds' repair
  FoldTopology folds;
  std::vector<uint8_t> outline;        // per welded vertex, on its part's front outline (folds.h)
  CoarseCopy coarse;                   // for a fine mesh, where its folds are repaired first
  // Segment's props, which the warp moves rigidly with their parts (deform/props.h); their
  // vertices have no influences.
  std::vector<Parts::Prop> props;
  std::vector<uint16_t> prop_of;
  // The parts whose source vector misses their front outline on the mesh, each with how (its
  // outline's reach from the vector's centre, as a share of the vector's own, where the mesh's
  // own vectors reach 0.7 to 1.15 of it): a sketch's vectors given as the source, most likely.
  std::vector<std::string> unfit;

  std::string_view type_name() const override { return kTypeName; }
  void serialize(graph::Writer& out) const override;
  static std::shared_ptr<const Binding> deserialize(graph::Reader& in);
};

// Throws std::runtime_error naming a part that has no source vector, or a zone naming a part the
// mesh does not have.
Binding bind_st_warp(const Mesh& mesh, const Parts& parts, const shape::ShapeVectors& source, const Zones& zones,
                     const WarpOptions& options);

// The warped positions for a target. With the outlines the target vectors were fitted to (in mesh
// space), each part's own front outline lands on its drawn one; without, a part keeps its
// outline's difference from its vector. Throws naming a part without a target vector.
std::vector<glm::vec3> apply_st_warp(const Mesh& mesh, const Binding& binding, const shape::ShapeVectors& target,
                                     const Zones& zones, const WarpOptions& options, const shape::Outlines* outlines = nullptr);

// Where {s, t} of part `part`'s source cage lies, t read in the anatomical frame the zones are
// written in (t = 0 at the end the part's axis points to, toward the parts hanging from it).
glm::dvec2 source_point(const Binding& binding, size_t part, double s, double t);

// 0 or 4: the half turn that brings a cage's t into the anatomical frame the zones are written in,
// judged from where each zone's neighbour stands in `vectors`.
int anatomical_turn(const std::string& part, const shape::ShapeVectors& vectors, const Zones& zones);

}  // namespace scaffold::deform
