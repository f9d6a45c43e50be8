// scaffold — nodes. SPDX-License-Identifier: MIT
// ZoneRules: the zones file a TD edits (paper 6.2), checked against its anatomy.
#include "graph/atomic_file.h"
#include "graph/schema.h"
#include "nodes/anatomy/anatomy.h"
#include "nodes/deform/zones.h"

namespace scaffold {
namespace {

const graph::NodeSchema& zone_rules_schema() {
  static const graph::NodeSchema s =
      graph::NodeSchema("ZoneRules", 1,
                        "Read zone rules: per part, zones in {s,t} naming the neighbouring part that also pulls there (paper 6.2)")
          .resource_file("path", "humanoid16", ".zones", false, "the zones file (a shipped name or a file)")
          .resource_file("anatomy", "humanoid16", ".anatomy", true, "the anatomy whose parts the zones name; \"none\": any names")
          .output("zones", "Zones", "the zone rules")
          .compute([](graph::NodeContext& ctx) {
            std::vector<std::string> names;
            if (ctx.input_file("anatomy") != "none")
              for (const auto& p : anatomy::load_anatomy(ctx.input_file("anatomy")).parts) names.push_back(p.name);
            const std::string path = ctx.input_file("path");
            ctx.set_output("zones", std::make_shared<deform::Zones>(deform::parse_zones(graph::read_file(path), path, names)));
          });
  return s;
}
const graph::NodeRegistration kRegistration(zone_rules_schema);

}  // namespace
}  // namespace scaffold
