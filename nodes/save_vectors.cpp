// scaffold — nodes. SPDX-License-Identifier: MIT
// SaveVectors: shape vectors to the JSON users edit by hand, atomically.
#include "graph/schema.h"
#include "nodes/shape/values.h"

namespace scaffold {
namespace {

const graph::NodeSchema& save_vectors_schema() {
  static const graph::NodeSchema s =
      graph::NodeSchema("SaveVectors", 1, "Write shape vectors as JSON (format 1), for editing by hand")
          .input("vectors", "ShapeVectors", "the vectors")
          .output_file("path", "the .json file to write", {".json"})
          .compute([](graph::NodeContext& ctx) {
            ctx.write_output("path", shape::vectors_to_json(*ctx.input<shape::ShapeVectors>("vectors")));
          });
  return s;
}
const graph::NodeRegistration kRegistration(save_vectors_schema);

}  // namespace
}  // namespace scaffold
