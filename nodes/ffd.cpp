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
      graph::NodeSchema("FFD", 4,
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
            // The inversion reads neither the target nor anything a sketch edit changes: cached.
            const auto b = ctx.memo<deform::FfdBinding>("binding", {"mesh", "parts", "source"}, {}, [&] {
              return std::make_shared<deform::FfdBinding>(deform::bind_ffd(*mesh, *parts, *ctx.input<deform::Lattices>("source")));
            });
            if (b->unconverged)
              ctx.warn(std::to_string(b->unconverged) + " vertices lie outside their own part's source lattice and follow its nearest point");
            auto out = std::make_shared<Mesh>(*mesh);
            out->positions = deform::apply_ffd(*mesh, *parts, *b, *ctx.input<deform::Lattices>("target"));
            deform::finish_deformation(*mesh, *parts, *out);
            ctx.set_output("mesh", out);
          });
  return s;
}
const graph::NodeRegistration kRegistration(ffd_schema);

}  // namespace
}  // namespace scaffold
