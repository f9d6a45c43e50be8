// scaffold — nodes. SPDX-License-Identifier: MIT
// Segment: one part label per vertex, smooth per-part weights, and the skeleton used.
#include "graph/schema.h"
#include "graph/atomic_file.h"
#include "nodes/mesh/heat.h"
#include "nodes/mesh/segment.h"

namespace scaffold {
namespace {

const graph::NodeSchema& segment_schema() {
  static const graph::NodeSchema s =
      graph::NodeSchema("Segment", 1,
                        "Cut a mesh into the anatomy's body parts: per-vertex labels, smooth weights and the skeleton used "
                        "(paper 4 a). Methods: skin (the mesh's own skin weights through the anatomy's bone-name patterns), "
                        "heat (bone heat from the anatomy's skeleton at the joints file's positions); auto: skin, else heat")
          .input("mesh", "Mesh", "the mesh")
          .resource_file("anatomy", "humanoid16", ".anatomy", false, "the anatomy (a shipped name or a file)")
          .choice("method", "auto", {"auto", "skin", "heat"}, "skin: from the mesh's skin; heat: bone heat; auto: skin when the mesh has one, else heat")
          .optional_input_file("joints", "joint positions for heat: {\"format\": 1, \"joints\": {\"neck\": [x, y, z], ...}}")
          .output("parts", "Parts", "labels, weights summing to 1 per vertex, and the skeleton")
          .compute([](graph::NodeContext& ctx) {
            auto mesh = ctx.input<Mesh>("mesh");
            const anatomy::Anatomy an = anatomy::load_anatomy(ctx.input_file("anatomy"));
            std::string method = ctx.string("method");
            if (method == "auto") method = mesh->skin ? "skin" : "heat";
            std::vector<std::string> warnings;
            std::shared_ptr<Parts> parts;
            if (method == "skin") {
              if (!mesh->skin) throw graph::NodeError(mesh->source + ": the mesh has no skin; use method = \"heat\" with a joints file");
              parts = std::make_shared<Parts>(segment_from_skin(*mesh, an, warnings));
            } else {
              const std::string joints = ctx.input_file("joints");
              if (joints.empty())
                throw graph::NodeError("method \"heat\" needs a joints file (automatic skeleton embedding is not available yet)");
              parts = std::make_shared<Parts>(segment_by_heat(*mesh, an, load_joints(graph::read_file(joints), joints), warnings));
            }
            for (const auto& w : warnings) ctx.warn(w);
            ctx.set_output("parts", parts);
          });
  return s;
}
const graph::NodeRegistration kRegistration(segment_schema);

}  // namespace
}  // namespace scaffold
