// scaffold — nodes. SPDX-License-Identifier: MIT
// Segment: one part label per vertex, smooth per-part weights, and the skeleton used.
#include "graph/schema.h"
#include "nodes/mesh/segment.h"

namespace scaffold {
namespace {

const graph::NodeSchema& segment_schema() {
  static const graph::NodeSchema s =
      graph::NodeSchema("Segment", 1,
                        "Cut a mesh into the anatomy's body parts: per-vertex labels, smooth weights and the skeleton used "
                        "(paper 4 a). Methods: skin (the mesh's own skin weights through the anatomy's bone-name patterns); "
                        "auto picks skin")
          .input("mesh", "Mesh", "the mesh")
          .resource_file("anatomy", "humanoid16", ".anatomy", false, "the anatomy (a shipped name or a file)")
          .choice("method", "auto", {"auto", "skin"}, "skin: from the mesh's skin; auto: skin when the mesh has one")
          .output("parts", "Parts", "labels, weights summing to 1 per vertex, and the skeleton")
          .compute([](graph::NodeContext& ctx) {
            auto mesh = ctx.input<Mesh>("mesh");
            const anatomy::Anatomy an = anatomy::load_anatomy(ctx.input_file("anatomy"));
            if (!mesh->skin)
              throw graph::NodeError(mesh->source + ": the mesh has no skin; segmenting an unrigged mesh (bone heat, "
                                     "skeleton embedding) is not available yet");
            std::vector<std::string> warnings;
            auto parts = std::make_shared<Parts>(segment_from_skin(*mesh, an, warnings));
            for (const auto& w : warnings) ctx.warn(w);
            ctx.set_output("parts", parts);
          });
  return s;
}
const graph::NodeRegistration kRegistration(segment_schema);

}  // namespace
}  // namespace scaffold
