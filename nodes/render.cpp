// scaffold — nodes. SPDX-License-Identifier: MIT
// Render: a mesh's front and side views, coloured by part, with hulls, vectors and the skeleton
// overlaid, to PNG, so a segmentation or a deformation is judged by looking at it.
#include "graph/schema.h"
#include "nodes/deform/folds.h"
#include "nodes/deform/morphs.h"
#include "nodes/deform/rig.h"
#include "nodes/mesh/mesh.h"
#include "nodes/render/image_plugin.h"
#include "nodes/render/mesh_raster.h"
#include "nodes/shape/values.h"

namespace scaffold {
namespace {

const render::Color kFoldRed{0.9f, 0.05f, 0.05f};

// Outlines, over everything drawn so far, each triangle the deformation from `original` to `mesh`
// flipped (as Metrics counts them), so that a fold under an overlap or smaller than a pixel
// shows; returns how many.
size_t outline_folds(render::Canvas& canvas, const Mesh& mesh, const Mesh& original, const Parts& parts, bool front, bool side,
                     double side_offset, int thickness) {
  const auto turns = deform::part_turns(original, mesh.positions, parts.labels, parts.names.size());
  const auto flipped = deform::flipped_triangles(original, mesh.positions, parts.labels, turns);
  for (const render::View v : {render::View::Front, render::View::Side}) {
    if (v == render::View::Front ? !front : !side) continue;
    auto at = [&](uint32_t k) { return render::project(v, mesh.positions[k], side_offset); };
    for (uint32_t i : flipped) canvas.polyline({at(mesh.triangles[i].x), at(mesh.triangles[i].y), at(mesh.triangles[i].z)}, true, kFoldRed, thickness);
  }
  return flipped.size();
}

// A skinned mesh's own rig in the front view: each joint joined to its parent.
void draw_rig(render::Canvas& canvas, const Skin& rig, int thickness) {
  auto at = [&](int j) { return render::project(render::View::Front, glm::vec3(rig.rest_world[j][3]), 0); };
  for (size_t j = 0; j < rig.joint_count(); ++j)
    if (rig.parents[j] >= 0) canvas.line(at(static_cast<int>(j)), at(rig.parents[j]), {1, 1, 1}, thickness);
}

// The mesh, and its rig, posed at `time` of its animation `name`: its blend shapes at their
// weights then, and its skin's joints where the animation has them.
std::shared_ptr<const Mesh> posed(const std::shared_ptr<const Mesh>& mesh, const std::string& name, float time) {
  std::string known;
  for (const auto& a : mesh->animations) {
    if (a.name != name) {
      known += (known.empty() ? "" : ", ") + ("'" + a.name + "'");
      continue;
    }
    auto out = std::make_shared<Mesh>(*mesh);
    out->positions = deform::shaped(*mesh, &a, time);
    if (mesh->skin) {
      const auto joints = deform::pose_at(*mesh->skin, a, time);
      out->positions = deform::skinned(*out, joints);
      out->skin->rest_world = joints;
    }
    compute_normals(*out, normal_classes(*mesh));
    return out;
  }
  throw graph::NodeError("animation: the mesh has no animation '" + name + "'" + (known.empty() ? " (it has none)" : "; it has " + known));
}

const graph::NodeSchema& render_schema() {
  static const graph::NodeSchema s =
      graph::NodeSchema("Render", 8,
                        "Draw a mesh's front and side views, coloured by part, with hulls, fitted vectors and the skeleton "
                        "overlaid on the front view, to PNG")
          .input("mesh", "Mesh", "the mesh")
          .optional_input("parts", "Parts", "colour by part, and draw the skeleton")
          .optional_input("hulls", "Outlines", "outlines to overlay on the front view (Hull)")
          .optional_input("vectors", "ShapeVectors", "shape vectors to overlay on the front view (FitVector)")
          .optional_input("original", "Mesh",
                          "the mesh before a deformation: with parts, the triangles it flipped (as Metrics counts them) are outlined "
                          "in red on top, and counted")
          .choice("view", "front+side", {"front", "side", "front+side"}, "which views")
          .choice("colour", "parts", {"parts", "material"},
                  "what the surface shows: the parts' colours (grey without parts), or the mesh's own materials, their colours and "
                  "textures, times its vertex colours, and their glow, as a viewer would show it unlit, its silhouette "
                  "outlined in grey (a white material shows on the white paper)")
          .integer("size", 800, graph::Range{64, 8192}, "the picture's height in pixels")
          .boolean("skeleton", true, "draw the parts' skeleton, Segment's (off for a deformed mesh: a deformer moves a skinned mesh's rig, drawn by rig, not this)")
          .boolean("rig", false, "draw a skinned mesh's own rig, its joints joined to their parents (deformers move it with the mesh)")
          .string("animation", "", "draw the mesh posed by this animation of it (its name; its skin's joints and its blend shapes' weights), at `time`; \"\": at rest")
          .number("time", 0, graph::Range{0, 1e6}, "seconds into `animation`")
          .output_file("path", "the .png to write", {".png"})
          .compute([](graph::NodeContext& ctx) {
            auto mesh = ctx.input<Mesh>("mesh");
            if (const std::string name = ctx.string("animation"); !name.empty()) mesh = posed(mesh, name, static_cast<float>(ctx.number("time")));
            auto parts = ctx.input<Parts>("parts");
            auto hulls = ctx.input<shape::Outlines>("hulls");
            auto vectors = ctx.input<shape::ShapeVectors>("vectors");
            if (parts && parts->labels.size() != mesh->vertex_count()) throw graph::NodeError("parts do not fit the mesh");
            const std::string view = ctx.string("view");
            const bool front = view != "side", side = view != "front";
            const int h = static_cast<int>(ctx.integer("size"));
            render::MeshFrame frame = render::frame_mesh(*mesh, front, side, h);
            render::Canvas& canvas = frame.canvas;
            const double side_offset = frame.side_offset, pad = frame.pad;
            const glm::dvec2 wlo = frame.lo, whi = frame.hi;
            std::vector<render::Color> colours(mesh->vertex_count(), render::Color{0.75f, 0.75f, 0.78f});
            if (parts)
              for (size_t v = 0; v < colours.size(); ++v) {
                colours[v] = render::palette(parts->labels[v]);
                if (parts->on_prop(v))  // a prop: a paler shade of the part holding it
                  for (float& c : colours[v]) c = 0.45f * c + 0.55f;
              }
            render::Paint paint = [&](size_t t, double, double, double) { return colours[mesh->triangles[t].x]; };
            std::vector<render::MaterialImages> images;  // per material
            if (ctx.string("colour") == "material") {
              if (mesh->materials.empty() && mesh->colors.empty()) ctx.warn("the mesh has no materials and no vertex colours: drawn grey");
              for (const auto& m : mesh->materials) {
                auto& own = images.emplace_back();
                for (auto [texture, image, what] : {std::tuple(&m.base_texture, &own.base, "colour"), std::tuple(&m.emissive, &own.emissive, "emissive")}) {
                  if (texture->bytes.empty()) continue;
                  if (texture->mime == "image/ktx2") {  // Basis Universal texels: no transcoder here
                    ctx.warn("material '" + m.name + "': its " + what + " texture is KTX2 (Basis Universal), which Render does not decode; drawn without it");
                    continue;
                  }
                  try {
                    *image = render::decode_image(texture->bytes, image_extension(texture->mime));
                  } catch (const std::exception& e) {
                    ctx.warn("material '" + m.name + "': its " + what + " texture: " + e.what() + "; drawn without it");
                  }
                }
              }
              paint = render::material_paint(*mesh, images);
            }
            // A material as light as the paper (a clay model's white, unlit) is outlined, so that
            // it shows; the parts' colours need no outline.
            const bool own_look = ctx.string("colour") == "material";
            std::vector<uint8_t> covered;
            if (front) render::draw_mesh(canvas, *mesh, paint, render::View::Front, side_offset, own_look ? &covered : nullptr);
            if (side) render::draw_mesh(canvas, *mesh, paint, render::View::Side, side_offset, own_look ? &covered : nullptr);
            const int thick = std::max(1, h / 500);
            if (own_look) render::outline_covered(canvas, covered, {0.55f, 0.55f, 0.58f}, thick);
            const render::Color ink{0.05f, 0.05f, 0.05f};
            if (front && hulls)
              for (const auto& o : hulls->items) canvas.polyline(o.points, true, ink, thick);
            if (front && vectors)
              for (const auto& [name, v] : vectors->items) {
                canvas.dashed(v.outline(12), true, {0.9f, 0.1f, 0.1f}, thick);
                canvas.line(v.center, v.center + 0.5 * v.height * v.axis(), {0.9f, 0.1f, 0.1f}, thick);
              }
            if (auto original = ctx.input<Mesh>("original"); original && parts) {
              // Posed alike, so that the outlines show what the deformation folded, not the pose.
              if (const std::string name = ctx.string("animation"); !name.empty()) original = posed(original, name, static_cast<float>(ctx.number("time")));
              if (original->vertex_count() != mesh->vertex_count() || original->triangles != mesh->triangles)
                throw graph::NodeError("original: not the mesh this one was deformed from (its vertices or triangles differ)");
              const size_t flipped = outline_folds(canvas, *mesh, *original, *parts, front, side, side_offset, 2 * thick);
              canvas.text({(wlo.x + whi.x) / 2, wlo.y + 0.5 * pad},
                          std::to_string(flipped) + (flipped == 1 ? " flipped triangle" : " flipped triangles") + (flipped ? " (red)" : ""),
                          flipped ? kFoldRed : ink, std::max(9, h / 60));
            }
            if (front && mesh->skin && ctx.boolean("rig")) draw_rig(canvas, *mesh->skin, 2 * thick);
            if (front && parts) {
              // Segment's skeleton is the rest pose's: not drawn over a posed mesh.
              if (ctx.boolean("skeleton") && ctx.string("animation").empty())
                for (size_t b = 0; b < parts->bones.size(); ++b)
                  canvas.line(render::project(render::View::Front, parts->joint_positions[parts->bones[b].x], 0),
                              render::project(render::View::Front, parts->joint_positions[parts->bones[b].y], 0), {1, 1, 1}, thick);
              // Part names at their vertices' centres.
              std::vector<size_t> count;
              const auto centre = part_centres(*mesh, *parts, &count);
              std::vector<std::pair<glm::dvec2, std::string>> names;
              for (size_t p = 0; p < centre.size(); ++p)
                if (count[p]) names.emplace_back(glm::dvec2(centre[p]), parts->names[p]);
              canvas.labels(names, ink, std::max(9, h / 70));
            }
            ctx.write_output("path", canvas.png());
          });
  return s;
}
const graph::NodeRegistration kRegistration(render_schema);

}  // namespace
}  // namespace scaffold
