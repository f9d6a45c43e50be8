// scaffold — nodes. SPDX-License-Identifier: MIT
// StWarp: the mesh follows the target vectors through each part's {s,t} space (paper 6.1).
#include "graph/schema.h"
#include "nodes/deform/morphs.h"
#include "nodes/deform/st_warp.h"

namespace scaffold {
namespace {

const graph::NodeSchema& st_warp_schema() {
  static const graph::NodeSchema s =
      graph::NodeSchema("StWarp", 15,
                        "Warp a mesh from its parts' source vectors to target vectors through each part's {s,t} space, "
                        "neighbours pulling by zone rules and blending by 1/s (paper 6.1, Eqn 3)")
          .input("mesh", "Mesh", "the mesh")
          .input("parts", "Parts", "its parts (Segment)")
          .input("source", "ShapeVectors", "the mesh's part vectors (Hull + FitVector)")
          .input("target", "ShapeVectors", "the target vectors (a sketch's, or LoadVectors)")
          .input("zones", "Zones", "zone rules (ZoneRules)")
          .optional_input("outlines", "Outlines",
                          "the outlines the target vectors were fitted to, in mesh space (LoadSketch with a target mesh): each "
                          "part's own front outline then lands on its drawn one")
          .choice("depth", "follow", {"follow", "keep"},
                  "follow: scale each part's depth about its midline by target/source width (not a foot's length); keep: leave z alone, as the "
                  "paper did")
          .number("feather", 0.1, graph::Range{0, 1}, "zone borders blend over this much s and t; 0 is the paper's hard rule")
          .number("border", 0, graph::Range{0, 0.5},
                  "how far on each side of a part border (over the mesh's height) the two parts' warps blend, half and half at "
                  "the border; 0 is the paper's rule alone")
          .choice("unfold", "outline", {"outline", "all", "none"},
                  "repair the folds the warp makes, reshaping flipped triangles and their neighbourhood: outline holds every part's "
                  "front-view outline in place (moving it in depth only) unless a fold persists there; all moves it too; none is "
                  "the paper's method. A mesh of 24,000 welded vertices or more is repaired on a 12,000-vertex copy of itself first")
          .choice("measure", "outline", {"outline", "vector"},
                  "what a vertex's s is measured against: its part's own front outline (the hull of its vertices), so that with "
                  "`outlines` the part's outline lands on its drawn one; vector: the source vector's shape, as the paper did")
          .number("turn_fade", 4, graph::Range{0, 64},
                  "a zone's neighbour that turned by d more than the part pulls with its weight times cos(d/2)^turn_fade, so a "
                  "raised arm drags less of the chest with it; 0 is the paper's rule")
          .output("mesh", "Mesh", "the warped mesh, normals recomputed, UVs, vertex colours and materials kept, the skin's joints, its animations and the blend shapes moved with it")
          .compute([](graph::NodeContext& ctx) {
            auto mesh = ctx.input<Mesh>("mesh");
            deform::WarpOptions opt;
            opt.follow_depth = ctx.string("depth") == "follow";
            opt.feather = ctx.number("feather");
            opt.border = ctx.number("border");
            const std::string unfold = ctx.string("unfold");
            opt.unfold = unfold == "none" ? deform::Unfold::None : unfold == "all" ? deform::Unfold::All : deform::Unfold::Outline;
            opt.s_from_outline = ctx.string("measure") == "outline";
            opt.turn_fade = ctx.number("turn_fade");
            auto zones = ctx.input<deform::Zones>("zones");
            // The binding reads neither the target nor the depth rule: a sketch edit finds it cached.
            const auto b = ctx.memo<deform::Binding>("binding", {"mesh", "parts", "source", "zones"}, {"feather", "border", "unfold", "measure"}, [&] {
              return std::make_shared<deform::Binding>(
                  deform::bind_st_warp(*mesh, *ctx.input<Parts>("parts"), *ctx.input<shape::ShapeVectors>("source"), *zones, opt));
            });
            if (!b->unfit.empty()) {
              std::string list;
              for (size_t k = 0; k < b->unfit.size() && k < 4; ++k) list += (k ? "; " : "") + b->unfit[k];
              if (b->unfit.size() > 4) list += "; and " + std::to_string(b->unfit.size() - 4) + " more";
              ctx.warn("the source vectors miss " + std::to_string(b->unfit.size()) + " of the mesh's parts: " + list +
                       ". `source` should be the mesh's own vectors (FitVector of its Hull) and `target` the sketch's: were they "
                       "swapped, or the sketch's given for both?");
            }
            auto out = std::make_shared<Mesh>(*mesh);
            auto outlines = ctx.input<shape::Outlines>("outlines");
            out->positions = deform::apply_st_warp(*mesh, *b, *ctx.input<shape::ShapeVectors>("target"), *zones, opt, outlines.get());
            deform::finish_deformation(*mesh, *ctx.input<Parts>("parts"), *out);
            ctx.set_output("mesh", out);
          });
  return s;
}
const graph::NodeRegistration kRegistration(st_warp_schema);

}  // namespace
}  // namespace scaffold
