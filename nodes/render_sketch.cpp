// scaffold — nodes. SPDX-License-Identifier: MIT
// RenderSketch: outlines with their fitted vectors overlaid and each part's name, to PNG, so a
// user checks a fit by looking.
#include "graph/schema.h"
#include "nodes/render/canvas.h"
#include "nodes/shape/values.h"

namespace scaffold {
namespace {

const graph::NodeSchema& render_sketch_schema() {
  static const graph::NodeSchema s =
      graph::NodeSchema("RenderSketch", 2,
                        "Draw outlines (solid) with their fitted shape vectors (dashed, with the axis) and part names, to PNG")
          .input("outlines", "Outlines", "the outlines")
          .optional_input("vectors", "ShapeVectors", "vectors to overlay, matched to outlines by part name")
          .integer("size", 800, graph::Range{64, 8192}, "the picture's height in pixels; the width follows the drawing")
          .output_file("path", "the .png to write", {".png"})
          .compute([](graph::NodeContext& ctx) {
            auto outlines = ctx.input<shape::Outlines>("outlines");
            auto vectors = ctx.input<shape::ShapeVectors>("vectors");
            glm::dvec2 lo(1e300), hi(-1e300);
            for (const auto& o : outlines->items)
              for (const auto& p : o.points) lo = glm::min(lo, p), hi = glm::max(hi, p);
            if (vectors)
              for (const auto& v : vectors->items)
                for (const auto& p : v.vector.outline(8)) lo = glm::min(lo, p), hi = glm::max(hi, p);
            if (!(hi.x >= lo.x)) throw graph::NodeError("nothing to draw: no outlines");
            // Room for the part names, which stand centred on their parts and may overhang.
            const double pad = 0.12 * std::max(hi.x - lo.x, hi.y - lo.y);
            lo -= glm::dvec2(pad, pad * 0.25), hi += glm::dvec2(pad, pad * 0.25);
            const int h = static_cast<int>(ctx.integer("size"));
            const double aspect = (hi.x - lo.x) / std::max(hi.y - lo.y, 1e-12);
            const int w = std::clamp(static_cast<int>(h * aspect), 64, 8192);
            render::Canvas canvas(w, h, lo, hi);
            const int thick = std::max(1, h / 400);
            for (size_t i = 0; i < outlines->items.size(); ++i) {
              const auto& o = outlines->items[i];
              canvas.polyline(o.points, true, render::palette(i), thick);
            }
            const render::Color ink{0.1f, 0.1f, 0.1f};
            if (vectors)
              for (const auto& [name, v] : vectors->items) {
                canvas.dashed(v.outline(12), true, ink, thick);
                // The axis from the centre to the top of the box: which way the part points.
                canvas.line(v.center, v.center + 0.5 * v.height * v.axis(), ink, thick);
              }
            for (size_t i = 0; i < outlines->items.size(); ++i) {
              const auto& o = outlines->items[i];
              glm::dvec2 c{0, 0};
              for (const auto& p : o.points) c += p;
              c /= double(o.points.size());
              canvas.text(c, o.name, render::palette(i), std::max(10, h / 60));
            }
            ctx.write_output("path", canvas.png());
          });
  return s;
}
const graph::NodeRegistration kRegistration(render_sketch_schema);

}  // namespace
}  // namespace scaffold
