// scaffold — render library. SPDX-License-Identifier: MIT
// A small software rasteriser: orthographic front and side views of a mesh with a z-buffer and
// flat shading, into a Canvas. Written here because the pictures need nothing more, and no
// Debian library renders offscreen without a GPU or a window.
#pragma once

#include <vector>

#include "nodes/mesh/mesh.h"
#include "nodes/render/canvas.h"

namespace scaffold::render {

enum class View {
  Front,  // seen from the front (+Z): the character's left (+X) on the viewer's right
  Side,   // seen from the character's right (-X): it faces the viewer's right
};

// Where a mesh point lands in the canvas's world plane for a view; the side view is shifted
// right by `side_offset` so that both views share one canvas.
glm::dvec2 project(View v, glm::vec3 p, double side_offset);

// Draws the triangles flat-shaded, each in the colour of its first vertex's entry in `colours`
// (one per vertex), hidden surfaces removed.
void draw_mesh(Canvas& canvas, const Mesh& mesh, const std::vector<Color>& colours, View view, double side_offset);

}  // namespace scaffold::render
