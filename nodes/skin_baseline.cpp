// scaffold — nodes. SPDX-License-Identifier: MIT
// SkinBaseline: the skeletal comparison deformer (linear blend skinning toward the target vectors).
#include "graph/schema.h"
#include "nodes/deform/morphs.h"
#include "nodes/deform/skin_baseline.h"

namespace scaffold {
namespace {

const graph::NodeSchema& skin_baseline_schema() {
  static const graph::NodeSchema s =
      graph::NodeSchema("SkinBaseline", 2,
                        "The skeletal baseline for comparison (thesis Fig. 12): linear blend skinning, each part's bone scaled and "
                        "turned toward its target vector, blended by Segment's smooth weights")
          .input("mesh", "Mesh", "the mesh")
          .input("parts", "Parts", "its parts (Segment)")
          .input("source", "ShapeVectors", "the mesh's part vectors")
          .input("target", "ShapeVectors", "the target vectors")
          .output("mesh", "Mesh", "the deformed mesh, normals recomputed, the skin's joints, its animations and the blend shapes moved with it")
          .compute([](graph::NodeContext& ctx) {
            auto mesh = ctx.input<Mesh>("mesh");
            auto parts = ctx.input<Parts>("parts");
            auto out = std::make_shared<Mesh>(*mesh);
            out->positions = deform::skin_baseline(*mesh, *parts, *ctx.input<shape::ShapeVectors>("source"),
                                                   *ctx.input<shape::ShapeVectors>("target"));
            deform::finish_deformation(*mesh, *parts, *out);
            ctx.set_output("mesh", out);
          });
  return s;
}
const graph::NodeRegistration kRegistration(skin_baseline_schema);

}  // namespace
}  // namespace scaffold
