// scaffold — nodes. SPDX-License-Identifier: MIT
// Metrics: how well a deformed mesh follows the sketch, and what it cost the surface, as JSON.
#include "graph/schema.h"
#include "nodes/deform/metrics.h"

namespace scaffold {
namespace {

const graph::NodeSchema& metrics_schema() {
  static const graph::NodeSchema s =
      graph::NodeSchema("Metrics", 2,
                        "Measure a deformation: per part the IoU of its front hull with the drawn outline and its refitted "
                        "vector against the target; flipped triangles, edge stretch and smoothness across part borders; to JSON")
          .input("mesh", "Mesh", "the deformed mesh")
          .input("original", "Mesh", "the mesh before deformation (same topology)")
          .input("parts", "Parts", "the parts (Segment)")
          .optional_input("outlines", "Outlines", "the sketch's outlines, in mesh space (LoadSketch with a target mesh)")
          .optional_input("target", "ShapeVectors", "the target vectors")
          .output_file("path", "the .json report to write", {".json"})
          .compute([](graph::NodeContext& ctx) {
            const deform::Metrics m = deform::measure(*ctx.input<Mesh>("original"), *ctx.input<Mesh>("mesh"), *ctx.input<Parts>("parts"),
                                                      ctx.input<shape::Outlines>("outlines").get(),
                                                      ctx.input<shape::ShapeVectors>("target").get());
            if (m.flipped_triangles) ctx.warn(std::to_string(m.flipped_triangles) + " triangles flipped");
            ctx.write_output("path", deform::metrics_to_json(m));
          });
  return s;
}
const graph::NodeRegistration kRegistration(metrics_schema);

}  // namespace
}  // namespace scaffold
