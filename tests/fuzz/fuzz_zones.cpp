// scaffold — fuzzing. SPDX-License-Identifier: MIT
// Zone files: each either parses or throws std::runtime_error ("path:line: message"), checked
// against humanoid16's parts and against any, and a parsed one answers zone lookups, wrapping t
// included. Sanitizers catch the rest.
#include <cstdint>
#include <cstdio>
#include <cstdlib>
#include <stdexcept>
#include <string>
#include <vector>

#include "nodes/deform/zones.h"

extern "C" int LLVMFuzzerTestOneInput(const uint8_t* data, size_t size) {
  using namespace scaffold::deform;
  const std::string text(reinterpret_cast<const char*>(data), size);
  static const std::vector<std::string> humanoid = {"abdomen", "chest", "neck", "head", "upper_arm_l", "forearm_l", "hand_l", "upper_arm_r",
                                                    "forearm_r", "hand_r", "thigh_l", "shin_l", "foot_l", "thigh_r", "shin_r", "foot_r"};
  for (const auto* parts : {&humanoid, static_cast<const std::vector<std::string>*>(nullptr)}) {
    try {
      const Zones z = parse_zones(text, "fuzz.zones", parts ? *parts : std::vector<std::string>{});
      for (const Zone& zone : z.zones)
        for (double t : {0.0, 0.25, 7.9, 8.0})
          for (const TRange& r : zone.t) (void)zone.contains(0.5, t), (void)r.depth(t);
    } catch (const std::runtime_error& e) {
      if (std::string(e.what()).rfind("fuzz.zones", 0) != 0) {
        std::fprintf(stderr, "an error that does not name the file: %s\n", e.what());
        std::abort();
      }
    }
  }
  return 0;
}
