// scaffold — nodes. SPDX-License-Identifier: MIT
// Segment: one part label per vertex, smooth per-part weights, and the skeleton used.
#include "graph/schema.h"
#include "graph/atomic_file.h"
#include "nodes/mesh/embed.h"
#include "nodes/mesh/heat.h"
#include "nodes/mesh/props.h"
#include "nodes/mesh/segment.h"

namespace scaffold {
namespace {

const graph::NodeSchema& segment_schema() {
  static const graph::NodeSchema s =
      graph::NodeSchema("Segment", 8,
                        "Cut a mesh into the anatomy's body parts: per-vertex labels, smooth weights and the skeleton used "
                        "(paper 4 a). Methods: skin (the mesh's own skin weights through the anatomy's bone-name patterns), "
                        "heat (bone heat from the anatomy's skeleton at the joints file's positions), embed (the skeleton placed "
                        "automatically, then bone heat); auto: skin, else embed")
          .input("mesh", "Mesh", "the mesh")
          .resource_file("anatomy", "humanoid16", ".anatomy", false, "the anatomy (a shipped name or a file)")
          .choice("method", "auto", {"auto", "skin", "heat", "embed"},
                  "skin: from the mesh's skin; heat: bone heat from the joints file; embed: bone heat from the skeleton placed "
                  "automatically; auto: skin when the mesh has one, else embed")
          .optional_input_file("joints", "joint positions for heat: {\"format\": 1, \"joints\": {\"neck\": [x, y, z], ...}}; "
                               "with embed, the joints it names are kept and the rest placed automatically")
          .string_list("props", {},
                       "the names of the materials, or of the file's meshes (its nodes), that are props a part holds (a sword, a "
                       "shield): the body is cut without them, each goes to the part nearest it, and the deformers move it "
                       "rigidly with that part")
          .output("parts", "Parts", "labels, weights summing to 1 per vertex, and the skeleton")
          .compute([](graph::NodeContext& ctx) {
            auto whole = ctx.input<Mesh>("mesh");
            const anatomy::Anatomy an = anatomy::load_anatomy(ctx.input_file("anatomy"));
            std::string method = ctx.string("method");
            if (method == "auto") method = whole->skin ? "skin" : "embed";
            std::vector<std::string> warnings;
            // With props, the body is cut without them, and they are given to it after.
            auto parts = std::make_shared<Parts>(segment_around_props(*whole, ctx.string_list("props"), warnings, [&](const Mesh& mesh) {
              // Told one thing wrong with its axes, the user is not told another that follows from it.
              const bool told = check_orientation(mesh, an, warnings);
              if (method == "skin") {
                if (!mesh.skin) throw graph::NodeError(mesh.source + ": the mesh has no skin; use method = \"embed\" (or \"heat\" with a joints file)");
                Parts skinned = segment_from_skin(mesh, an, warnings);
                if (!told && !check_sides(mesh, skinned, an, warnings)) check_facing(mesh, an, warnings);
                return skinned;
              }
              if (!told) check_facing(mesh, an, warnings);
              const std::string path = ctx.input_file("joints");
              std::map<std::string, glm::vec3> joints;
              if (!path.empty()) joints = load_joints(graph::read_file(path), path);
              if (method == "heat" && path.empty())
                throw graph::NodeError("method \"heat\" needs a joints file; method \"embed\" places the skeleton automatically");
              if (method == "heat") require_joints(an, joints, path);  // before the heat, naming the file
              if (method == "embed") joints.merge(embed_skeleton(mesh, an, warnings, joints));  // the file's joints win
              return segment_by_heat(mesh, an, joints, warnings);
            }));
            for (const auto& w : warnings) ctx.warn(w);
            ctx.set_output("parts", parts);
          });
  return s;
}
const graph::NodeRegistration kRegistration(segment_schema);

}  // namespace
}  // namespace scaffold
