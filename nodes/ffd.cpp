// scaffold — nodes. SPDX-License-Identifier: MIT
// FFD: Sederberg-Parry free-form deformation from the source lattices to the target ones, each
// vertex blending the lattices of its parts by Segment's smooth weights (paper 5).
#include "graph/schema.h"
#include "nodes/deform/lattice.h"
#include "nodes/deform/morphs.h"

namespace scaffold {
namespace {

const graph::NodeSchema& ffd_schema() {
  static const graph::NodeSchema s =
      graph::NodeSchema("FFD", 5,
                        "Deform a mesh from source to target lattices (trivariate Bernstein FFD, each vertex inverted into its "
                        "parts' source lattices by Newton's method and blended by the smooth part weights)")
          .input("mesh", "Mesh", "the mesh")
          .input("parts", "Parts", "its parts (Segment), whose smooth weights blend the lattices")
          .input("source", "Lattices", "lattices from the mesh's vectors (BuildLattice)")
          .input("target", "Lattices", "lattices from the target vectors (BuildLattice)")
          .output("mesh", "Mesh", "the deformed mesh, normals recomputed, UVs, vertex colours and materials kept, the skin's joints, its animations and the blend shapes moved with it")
          .compute([](graph::NodeContext& ctx) {
            auto mesh = ctx.input<Mesh>("mesh");
            auto parts = ctx.input<Parts>("parts");
            // A vertex's place in its source lattice is read in the target's: a net of other
            // divisions takes it elsewhere (source 5 x 5, target 4 x 5: 274 folds on human.zae with
            // the heavy sketch, and its parts misshapen, with no word why).
            const auto source = ctx.input<deform::Lattices>("source");
            const auto target = ctx.input<deform::Lattices>("target");
            for (const auto& from : source->items)
              if (const deform::Lattice* to = target->find(from.part); to && (to->nx != from.nx || to->ny != from.ny))
                throw graph::NodeError("part '" + from.part + "': its target lattice is " + std::to_string(to->nx) + " x " +
                                       std::to_string(to->ny) + " control points across and along, its source lattice " +
                                       std::to_string(from.nx) + " x " + std::to_string(from.ny) +
                                       ": build both with the same divisions (BuildLattice's divisions)");
            // The inversion reads neither the target nor anything a sketch edit changes: cached.
            const auto b = ctx.memo<deform::FfdBinding>("binding", {"mesh", "parts", "source"}, {}, [&] {
              return std::make_shared<deform::FfdBinding>(deform::bind_ffd(*mesh, *parts, *source));
            });
            // Built from the mesh's own vectors, a part's lattice holds nearly all of its vertices
            // (human.zae: all but 29 of 15,593); built from the sketch's (source and target
            // swapped), 5,832 lie outside.
            if (b->unconverged)
              ctx.warn(std::to_string(b->unconverged) + " vertices lie outside their own part's source lattice and follow its nearest point" +
                       (b->unconverged > mesh->vertex_count() / 20
                            ? std::string(": a twentieth of the mesh or more, so the source lattices are not the mesh's own: `source` should "
                                          "be BuildLattice of the mesh's own vectors (FitVector of its Hull), `target` of the sketch's")
                            : std::string()));
            auto out = std::make_shared<Mesh>(*mesh);
            out->positions = deform::apply_ffd(*mesh, *parts, *b, *target);
            deform::finish_deformation(*mesh, *parts, *out);
            ctx.set_output("mesh", out);
          });
  return s;
}
const graph::NodeRegistration kRegistration(ffd_schema);

}  // namespace
}  // namespace scaffold
