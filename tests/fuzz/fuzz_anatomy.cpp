// scaffold — fuzzing. SPDX-License-Identifier: MIT
// Anatomy files: each either parses or throws std::runtime_error ("path:line: message"), and a
// parsed one answers what Segment and the embedding ask of it. Sanitizers catch the rest.
#include <cstdint>
#include <cstdio>
#include <cstdlib>
#include <stdexcept>
#include <string>

#include "nodes/anatomy/anatomy.h"

extern "C" int LLVMFuzzerTestOneInput(const uint8_t* data, size_t size) {
  using namespace scaffold::anatomy;
  const std::string text(reinterpret_cast<const char*>(data), size);
  try {
    const Anatomy a = parse_anatomy(text, "fuzz.anatomy");
    (void)a.root();
    for (size_t p = 0; p < a.parts.size(); ++p) (void)a.spine_of(static_cast<int>(p));
    for (const char* bone : {"mixamorig:LeftUpLeg", "Armature|spine_01", "Bip01 L Forearm", ""}) (void)a.part_of_bone(bone);
    (void)anatomical_axes(a);
  } catch (const std::runtime_error& e) {
    if (std::string(e.what()).rfind("fuzz.anatomy", 0) != 0) {
      std::fprintf(stderr, "an error that does not name the file: %s\n", e.what());
      std::abort();
    }
  }
  return 0;
}
