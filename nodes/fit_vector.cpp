// scaffold — nodes. SPDX-License-Identifier: MIT
// FitVector: one shape vector per outline (paper 3.2).
#include "graph/schema.h"
#include "nodes/shape/fit.h"
#include "nodes/shape/values.h"

namespace scaffold {
namespace {

const graph::NodeSchema& fit_vector_schema() {
  static const graph::NodeSchema s =
      graph::NodeSchema("FitVector", 4, "Fit a circle/triangle/square blend to each closed outline (paper 3.2)")
          .input("outlines", "Outlines", "closed outlines, one per part")
          .number("step", 0.05, graph::Range{0.005, 0.5}, "weight grid step over the simplex")
          .integer("slices", 40, graph::Range{4, 400}, "slices along the medial axis for the fit error")
          .output("vectors", "ShapeVectors", "one shape vector per part")
          .compute([](graph::NodeContext& ctx) {
            auto outlines = ctx.input<shape::Outlines>("outlines");
            shape::FitOptions opt;
            opt.step = ctx.number("step");
            opt.slices = static_cast<int>(ctx.integer("slices"));
            auto out = std::make_shared<shape::ShapeVectors>();
            for (const auto& o : outlines->items) {
              opt.direction = o.direction;
              try {
                out->items.push_back({o.name, shape::fit_shape_vector(o.points, opt)});
              } catch (const std::invalid_argument& e) {
                throw graph::NodeError("part '" + o.name + "'" + (o.origin.empty() ? "" : " (" + o.origin + ")") + ": " + e.what());
              }
            }
            ctx.set_output("vectors", out);
          });
  return s;
}
const graph::NodeRegistration kRegistration(fit_vector_schema);

}  // namespace
}  // namespace scaffold
