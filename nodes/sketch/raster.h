// scaffold — sketch library. SPDX-License-Identifier: MIT
// Raster sketches: a scan or photo of a doodle, dark strokes on a light background, read with
// OpenImageIO and traced with potrace.
#pragma once

#include <string>
#include <vector>

#include "nodes/sketch/sketch.h"

namespace scaffold::sketch {

// One closed outline per closed stroke, in pixels (y down); `shapes`, how many closed shapes the
// drawing holds when that is known (0: not). Throws std::runtime_error naming the file for an
// unreadable or empty image, or one with no closed strokes.
std::vector<Drawn> trace_raster(const std::string& path, size_t shapes = 0);

}  // namespace scaffold::sketch
