// scaffold — fuzzing. SPDX-License-Identifier: MIT
// scaffold's own readers of mesh files, run before Assimp and OpenMesh see a file: the checks of
// OBJ, PLY and OFF text, the OBJ face reader, the .mtl reader and the FBX animation-curve
// rewriter (binary and ASCII). The first byte picks the reader. Each either reads or throws
// std::runtime_error, a check's naming the file. Sanitizers catch the rest.
#include <cstdint>
#include <cstdio>
#include <cstdlib>
#include <stdexcept>
#include <string>

#include "nodes/mesh/fbx_curves.h"
#include "nodes/mesh/file_check.h"

extern "C" int LLVMFuzzerTestOneInput(const uint8_t* data, size_t size) {
  using namespace scaffold;
  if (size < 1) return 0;
  const int reader = data[0] % 6;
  const std::string bytes(reinterpret_cast<const char*>(data + 1), size - 1);
  try {
    switch (reader) {
      case 0: (void)edited_fbx_curves(bytes, linear_fbx_curve); break;
      case 1: detail::check_mesh_file("/fuzz/m.obj", bytes, ".obj"); (void)detail::obj_triangles(bytes); break;
      case 2: detail::check_mesh_file("/fuzz/m.ply", bytes, ".ply"); break;
      case 3: detail::check_mesh_file("/fuzz/m.off", bytes, ".off"); break;
      case 4: (void)detail::mtl_materials(bytes); (void)detail::mtl_map(bytes); break;
      case 5:  // a rewrite that lengthens every curve by a key
        (void)edited_fbx_curves(bytes, [](FbxCurve& c) {
          c.values.push_back(1);
          c.times.push_back(c.times.empty() ? 0 : c.times.back() + 1);
          return true;
        });
        break;
    }
  } catch (const std::runtime_error& e) {
    if (reader >= 1 && reader <= 3 && std::string(e.what()).rfind("/fuzz/m.", 0) != 0) {
      std::fprintf(stderr, "an error that does not name the file: %s\n", e.what());
      std::abort();
    }
  }
  return 0;
}
