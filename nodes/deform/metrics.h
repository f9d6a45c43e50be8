// scaffold — deformation library. SPDX-License-Identifier: MIT
// How well a deformed mesh follows its targets, and what it cost the surface.
#pragma once

#include <string>
#include <vector>

#include "nodes/mesh/mesh.h"
#include "nodes/shape/values.h"

namespace scaffold::deform {

struct PartMetrics {
  std::string part;
  double iou = -1;             // deformed part's front hull vs the outline drawn for it; -1: no outline
  double center_error = -1;    // refitted vector vs target: centre distance over the target's height
  double size_error = -1;      // max relative error of width and height
  double rotation_error = -1;  // degrees, modulo the half turn
};

struct Metrics {
  std::vector<PartMetrics> parts;
  double mean_iou = -1, min_iou = -1;
  size_t flipped_triangles = 0;
  double stretch_max = 1, stretch_p99 = 1;         // edge length ratio, max(r, 1/r)
  double border_dihedral_mean = 0, border_dihedral_max = 0;  // degrees of change across part borders
  size_t border_edges = 0;
};

// IoU of two closed polygons, by rasterising both on a 512 x 512 grid over their joint box.
double polygon_iou(const std::vector<glm::dvec2>& a, const std::vector<glm::dvec2>& b);

// `outlines` and `target` may be null (their metrics are then -1). Throws std::runtime_error if
// the meshes' topology differs.
Metrics measure(const Mesh& original, const Mesh& deformed, const Parts& parts, const shape::Outlines* outlines,
                const shape::ShapeVectors* target);

std::string metrics_to_json(const Metrics& m);

}  // namespace scaffold::deform
