// scaffold — render library. SPDX-License-Identifier: MIT
// A small software rasteriser: orthographic front and side views of a mesh with a z-buffer and
// flat shading, into a Canvas. Written here because the pictures need nothing more, and no
// Debian library renders offscreen without a GPU or a window.
#pragma once

#include <functional>
#include <vector>

#include "nodes/mesh/mesh.h"
#include "nodes/render/canvas.h"
#include "nodes/render/image_plugin.h"

namespace scaffold::render {

enum class View {
  Front,  // seen from the front (+Z): the character's left (+X) on the viewer's right
  Side,   // seen from the character's right (-X): it faces the viewer's right
};

// Where a mesh point lands in the canvas's world plane for a view; the side view is shifted
// right by `side_offset` so that both views share one canvas.
glm::dvec2 project(View v, glm::vec3 p, double side_offset);

// A triangle's colour at a point of it: (triangle index, the point's barycentric coordinates).
using Paint = std::function<Color(size_t triangle, double l0, double l1, double l2)>;

// Draws the triangles flat-shaded in the colours `paint` gives, hidden surfaces removed.
void draw_mesh(Canvas& canvas, const Mesh& mesh, const Paint& paint, View view, double side_offset);
// Each triangle in the colour of its first vertex's entry in `colours` (one per vertex).
void draw_mesh(Canvas& canvas, const Mesh& mesh, const std::vector<Color>& colours, View view, double side_offset);

// A mesh's own look, as a glTF viewer shows it unlit: each triangle in its material's base colour
// times its texture at the point's UV (nearest texel, wrapping) times its vertices' colours
// (interpolated), multiplied in linear light and shown sRGB-encoded; light grey where it has
// neither a material nor vertex colours. `textures`: per material, its image decoded (empty: none).
Paint material_paint(const Mesh& mesh, const std::vector<Image>& textures);

}  // namespace scaffold::render
