// scaffold — fuzzing. SPDX-License-Identifier: MIT
// LoadMesh's readers that run in scaffold's own process (load_mesh): glTF (tinygltf parses the
// file, and scaffold's own code then reads its accessors, skin, morph targets, animations,
// materials and images into a Mesh, so every index, offset and count in the file is scaffold's to
// check), and OBJ, PLY, OFF and STL (scaffold's checks of the file, then OpenMesh, then scaffold's
// reading of what OpenMesh gives). The formats Assimp reads are read in a child process, and are
// not here. The first byte picks the format (its remainder by 6: .glb, .gltf, .obj, .ply, .off,
// .stl); the rest is the file, written to a folder of this process's own (the readers read from
// a path, and a .gltf's buffers and images, an OBJ's .mtl, beside it). What must hold: the file is
// read, or the error is a std::runtime_error beginning with its path; and a mesh read is written
// as a .glb that reads back with as many vertices and triangles. Sanitizers catch the rest.
#include <cstdint>
#include <cstdio>
#include <cstdlib>
#include <stdexcept>
#include <string>

#include "nodes/mesh/mesh_io.h"
#include "tests/fuzz/scratch_file.h"

namespace {
[[noreturn]] void fail(const std::string& what) {
  std::fprintf(stderr, "%s\n", what.c_str());
  std::abort();
}
}  // namespace

// OpenMesh's omerr() makes 16 bytes at its first call that nothing points to (inside its own
// library, once a process); LeakSanitizer reports every leak at once whenever an input leaves
// memory behind, so this one would be reported with every such input.
extern "C" const char* __lsan_default_suppressions() { return "leak:libOpenMeshCore.so\n"; }

extern "C" int LLVMFuzzerTestOneInput(const uint8_t* data, size_t size) {
  using namespace scaffold;
  if (size < 1) return 0;
  static const char* const kExtensions[] = {".glb", ".gltf", ".obj", ".ply", ".off", ".stl"};
  const std::string path =
      fuzz::scratch_file("fuzz-mesh", std::string("m") + kExtensions[data[0] % 6], std::string(reinterpret_cast<const char*>(data + 1), size - 1));
  std::shared_ptr<Mesh> mesh;
  try {
    mesh = load_mesh(path);
  } catch (const std::runtime_error& e) {
    if (std::string(e.what()).rfind(path, 0) != 0) fail("an error that does not name the file: " + std::string(e.what()));
    return 0;
  }
  // What was read is written, and reads back.
  try {
    const std::string again = fuzz::scratch_file("fuzz-mesh", "again.glb", encode_mesh(*mesh, nullptr, "again.glb").bytes);
    const auto back = load_mesh(again);
    if (back->vertex_count() != mesh->vertex_count() || back->triangles.size() != mesh->triangles.size())
      fail("read back with " + std::to_string(back->vertex_count()) + " vertices and " + std::to_string(back->triangles.size()) +
           " triangles, written with " + std::to_string(mesh->vertex_count()) + " and " + std::to_string(mesh->triangles.size()));
  } catch (const std::runtime_error& e) {
    fail("a mesh read could not be written and read back: " + std::string(e.what()));
  }
  return 0;
}
