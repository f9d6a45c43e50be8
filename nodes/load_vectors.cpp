// scaffold — nodes. SPDX-License-Identifier: MIT
// LoadVectors: hand-edited target vectors (the paper's V1-V3 characters), instead of a sketch.
#include "graph/atomic_file.h"
#include "graph/schema.h"
#include "nodes/shape/values.h"

namespace scaffold {
namespace {

const graph::NodeSchema& load_vectors_schema() {
  static const graph::NodeSchema s =
      graph::NodeSchema("LoadVectors", 2, "Read shape vectors from JSON (format 1), e.g. hand-edited targets")
          .input_file("path", "the .json file")
          .output("vectors", "ShapeVectors", "the vectors, weights rescaled to sum to 1")
          .compute([](graph::NodeContext& ctx) {
            const std::string path = ctx.input_file("path");
            ctx.set_output("vectors", shape::vectors_from_json(graph::read_file(path), path));
          });
  return s;
}
const graph::NodeRegistration kRegistration(load_vectors_schema);

}  // namespace
}  // namespace scaffold
