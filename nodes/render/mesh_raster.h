// scaffold — render library. SPDX-License-Identifier: MIT
// A small software rasteriser: orthographic front and side views of a mesh with a z-buffer and
// flat shading, into a Canvas. Written here because the pictures need nothing more, and no
// Debian library renders offscreen without a GPU or a window.
#pragma once

#include <cstdint>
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

// A surface's colour at a point, and how opaque it is there: 1 hides what is behind, 0 is a hole
// (a cut-out's), between the two is blended over what is behind.
struct Painted {
  Painted(Color c, float a = 1) : colour(c), alpha(a) {}
  Color colour;
  float alpha;
};
// A triangle's colour at a point of it: (triangle index, the point's barycentric coordinates).
using Paint = std::function<Painted(size_t triangle, double l0, double l1, double l2)>;

// A canvas framing a mesh's front view, its side view, or both, the side view standing right of
// the front with a gap of 0.15 of the mesh's height between them; a pad of a twentieth of the
// height round the two. `height` is the picture's, in pixels; its width follows (64 to 8192).
struct MeshFrame {
  Canvas canvas;
  double side_offset = 0;  // for project() and draw_mesh()
  glm::dvec2 lo, hi;       // the world box shown, the pad included
  double pad = 0;
};
MeshFrame frame_mesh(const Mesh& mesh, bool front, bool side, int height);

// Draws the triangles flat-shaded in the colours `paint` gives, hidden surfaces removed. A
// translucent point is blended, after the opaque surfaces are drawn, over what lies behind it,
// translucent points further back first, so the picture does not depend on the triangles' order.
// `covered`, if given (the canvas's size), gets 1 at each pixel a surface was drawn on.
void draw_mesh(Canvas& canvas, const Mesh& mesh, const Paint& paint, View view, double side_offset,
               std::vector<uint8_t>* covered = nullptr);
// Draws a line `thickness` pixels wide in `c` round the pixels `covered` marks, outside them: so
// that a surface as light as the background (a white material, unlit) still shows its shape.
void outline_covered(Canvas& canvas, const std::vector<uint8_t>& covered, Color c, int thickness);
// Each triangle in the colour of its first vertex's entry in `colours` (one per vertex).
void draw_mesh(Canvas& canvas, const Mesh& mesh, const std::vector<Color>& colours, View view, double side_offset);

// A material's images, decoded (empty: none).
struct MaterialImages {
  Image base, emissive;
};
// A mesh's own look, as a glTF viewer shows it unlit: each triangle in its material's base colour
// times its texture at the point's UV (nearest texel, wrapping) times its vertices' colours
// (interpolated), plus its emissive colour (times its emissive texture: glowing eyes, a label),
// in linear light and shown sRGB-encoded; light grey where it has neither a material nor vertex
// colours. The alphas multiply too, and the material's alpha mode says what they do: nothing
// (OPAQUE), a hole where below the cutoff (MASK: cut-out hair, leaves), or blend (BLEND).
// `images`: per material.
Paint material_paint(const Mesh& mesh, const std::vector<MaterialImages>& images);

}  // namespace scaffold::render
