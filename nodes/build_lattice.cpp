// scaffold — nodes. SPDX-License-Identifier: MIT
// BuildLattice: one FFD lattice per part from its shape vector (paper 5 a-d).
#include "graph/schema.h"
#include "nodes/deform/lattice.h"

namespace scaffold {
namespace {

const graph::NodeSchema& build_lattice_schema() {
  static const graph::NodeSchema s =
      graph::NodeSchema("BuildLattice", 1,
                        "Build one FFD lattice per part from its shape vector: boundary points at regular {s,t} intervals on the "
                        "blend, interior points interpolated along rows, placed as the vector says (paper 5)")
          .input("vectors", "ShapeVectors", "one vector per part (source or target)")
          .number_list("divisions", {5, 5, 2}, graph::Range{2, 64}, "control points across, along and in depth")
          .number("depth", 0, graph::Range{0, 1e9}, "the lattices' z extent; 0: from each part's z extent on the mesh, with a margin")
          .output("lattices", "Lattices", "one lattice per part")
          .compute([](graph::NodeContext& ctx) {
            const auto d = ctx.number_list("divisions");
            if (d.size() != 3) throw graph::NodeError("divisions takes three numbers [across, along, depth], not " + std::to_string(d.size()));
            auto out = std::make_shared<deform::Lattices>();
            for (const auto& [name, v] : ctx.input<shape::ShapeVectors>("vectors")->items)
              out->items.push_back(deform::build_lattice(name, v, static_cast<int>(d[0]), static_cast<int>(d[1]), static_cast<int>(d[2]),
                                                         ctx.number("depth")));
            ctx.set_output("lattices", out);
          });
  return s;
}
const graph::NodeRegistration kRegistration(build_lattice_schema);

}  // namespace
}  // namespace scaffold
