// scaffold — nodes. SPDX-License-Identifier: MIT
// Hull: each part's front-view convex hull, the outline FitVector takes (paper 4 b).
#include "graph/schema.h"
#include "nodes/mesh/segment.h"

namespace scaffold {
namespace {

const graph::NodeSchema& hull_schema() {
  static const graph::NodeSchema s =
      graph::NodeSchema("Hull", 2,
                        "Project each part's vertices onto the front plane, take their convex hull and resample it, "
                        "with the part's anatomical direction on this mesh (paper 4 b)")
          .input("mesh", "Mesh", "the mesh")
          .input("parts", "Parts", "its parts (Segment)")
          .integer("samples", 64, graph::Range{8, 4096}, "points per outline, at equal arc-length steps")
          .output("outlines", "Outlines", "one closed outline per part, in mesh space")
          .compute([](graph::NodeContext& ctx) {
            auto mesh = ctx.input<Mesh>("mesh");
            auto parts = ctx.input<Parts>("parts");
            ctx.set_output("outlines", std::make_shared<shape::Outlines>(part_hulls(*mesh, *parts, static_cast<int>(ctx.integer("samples")))));
          });
  return s;
}
const graph::NodeRegistration kRegistration(hull_schema);

}  // namespace
}  // namespace scaffold
