// scaffold — nodes. SPDX-License-Identifier: MIT
// RenderZones: where a zones file's rules fall on a mesh, to PNG, so that a TD adapting zones to a
// creature sees which neighbour pulls on which vertices before warping anything.
#include <algorithm>
#include <map>

#include "graph/schema.h"
#include "nodes/deform/st_warp.h"
#include "nodes/mesh/mesh.h"
#include "nodes/render/mesh_raster.h"
#include "nodes/shape/values.h"

namespace scaffold {
namespace {

// Each vertex in its part's colour, turned toward the colour of the neighbour its zone names as
// far as that neighbour pulls (feathered): a zone shows as a band of the two parts' mixed colours.
std::vector<render::Color> zone_colours(const deform::Binding& b, size_t vertices) {
  std::vector<render::Color> colours(vertices, render::Color{0.75f, 0.75f, 0.78f});  // props: no influences
  for (size_t v = 0; v < vertices; ++v) {
    if (b.first[v] == b.first[v + 1]) continue;
    const auto& own = b.influences[b.first[v]];  // the part's own influence comes first
    render::Color c = render::palette(own.part);
    if (own.other >= 0)
      for (int k = 0; k < 3; ++k) c[k] += 0.6f * own.pull * (render::palette(static_cast<size_t>(own.other))[k] - c[k]);
    colours[v] = c;
  }
  return colours;
}

// Each zone's name, at the middle (front view) of the vertices its neighbour pulls on at least
// half: a part's zones toward one neighbour share a label (the zone and its extended zone).
std::vector<std::pair<glm::dvec2, std::string>> zone_labels(const Mesh& mesh, const deform::Binding& b, const deform::Zones& zones) {
  std::map<std::pair<int, int>, std::pair<glm::dvec2, size_t>> middles;  // (part, neighbour) -> sum, count
  for (size_t v = 0; v + 1 < b.first.size(); ++v) {
    if (b.first[v] == b.first[v + 1]) continue;
    const auto& own = b.influences[b.first[v]];
    if (own.other < 0 || own.pull < 0.5f) continue;
    auto& [sum, n] = middles[{own.part, own.other}];
    sum += glm::dvec2(mesh.positions[v].x, mesh.positions[v].y), ++n;
  }
  std::vector<std::pair<glm::dvec2, std::string>> out;
  for (const auto& [pair, middle] : middles) {
    std::vector<std::string> names;
    for (const auto& z : zones.zones)
      if (z.part == b.parts[pair.first] && z.other == b.parts[pair.second] && std::find(names.begin(), names.end(), z.name) == names.end())
        names.push_back(z.name);
    std::string label;
    for (const auto& n : names) label += (label.empty() ? "" : "/") + n;
    out.emplace_back(middle.first / double(middle.second), label);
  }
  return out;
}

const graph::NodeSchema& render_zones_schema() {
  static const graph::NodeSchema s =
      graph::NodeSchema("RenderZones", 1,
                        "Draw where zone rules fall on a mesh: each part in its colour, turned toward the colour of the neighbour its "
                        "zone names as far as that neighbour pulls, with the zones' names and the source cages (t ticked in the "
                        "zones' frame), to PNG")
          .input("mesh", "Mesh", "the mesh")
          .input("parts", "Parts", "its parts (Segment)")
          .input("source", "ShapeVectors", "the mesh's part vectors (Hull + FitVector): the cages the zones are read in")
          .input("zones", "Zones", "zone rules (ZoneRules)")
          .number("feather", 0.1, graph::Range{0, 1}, "as StWarp's: zone borders blend over this much s and t")
          .choice("measure", "outline", {"outline", "vector"}, "as StWarp's: what a vertex's s is measured against")
          .choice("view", "front+side", {"front", "side", "front+side"}, "which views")
          .integer("size", 800, graph::Range{64, 8192}, "the picture's height in pixels")
          .output_file("path", "the .png to write", {".png"})
          .compute([](graph::NodeContext& ctx) {
            auto mesh = ctx.input<Mesh>("mesh");
            auto parts = ctx.input<Parts>("parts");
            auto source = ctx.input<shape::ShapeVectors>("source");
            auto zones = ctx.input<deform::Zones>("zones");
            if (parts->labels.size() != mesh->vertex_count()) throw graph::NodeError("parts do not fit the mesh");
            // StWarp's binding, without what only the fold repair needs.
            deform::WarpOptions opt;
            opt.feather = ctx.number("feather");
            opt.s_from_outline = ctx.string("measure") == "outline";
            opt.unfold = deform::Unfold::None;
            const deform::Binding b = deform::bind_st_warp(*mesh, *parts, *source, *zones, opt);

            const std::string view = ctx.string("view");
            const bool front = view != "side", side = view != "front";
            const int h = static_cast<int>(ctx.integer("size"));
            render::MeshFrame frame = render::frame_mesh(*mesh, front, side, h);
            const auto colours = zone_colours(b, mesh->vertex_count());
            if (front) render::draw_mesh(frame.canvas, *mesh, colours, render::View::Front, frame.side_offset);
            if (side) render::draw_mesh(frame.canvas, *mesh, colours, render::View::Side, frame.side_offset);
            if (front) {
              const int thick = std::max(1, h / 500);
              const render::Color ink{0.1f, 0.1f, 0.1f};
              // Each cage dashed, with a tick at every whole t of the frame the zones are written in
              // (t = 0 at the end the part's axis points to), and t = 0 and 2 numbered, so that a
              // range in the file can be read off the picture.
              std::vector<std::pair<glm::dvec2, std::string>> ticks;
              for (size_t p = 0; p < b.parts.size(); ++p) {
                frame.canvas.dashed(b.source[p].outline(12), true, ink, thick);
                for (int t = 0; t < 8; ++t) {
                  frame.canvas.line(deform::source_point(b, p, 0.88, t), deform::source_point(b, p, 1.0, t), ink, thick);
                  if (t == 0 || t == 2) ticks.emplace_back(deform::source_point(b, p, 0.72, t), std::to_string(t));
                }
              }
              frame.canvas.labels(ticks, ink, std::max(8, h / 100));
              frame.canvas.labels(zone_labels(*mesh, b, *zones), {0.05f, 0.05f, 0.05f}, std::max(9, h / 75));
            }
            ctx.write_output("path", frame.canvas.png());
          });
  return s;
}
const graph::NodeRegistration kRegistration(render_zones_schema);

}  // namespace
}  // namespace scaffold
