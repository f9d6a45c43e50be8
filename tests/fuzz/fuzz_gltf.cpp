// scaffold — fuzzing. SPDX-License-Identifier: MIT
// LoadMesh's glTF reader (load_mesh): tinygltf parses the file, and scaffold's own code then reads its
// accessors, skin, morph targets, animations, materials and images into a Mesh, so every index,
// offset and count in the file is scaffold's to check. The first byte picks .glb or .gltf; the
// rest is the file, written to a folder of this process's own (tinygltf reads from a path, and a
// .gltf's buffers and images beside it). What must hold: the file is read, or the error is a
// std::runtime_error beginning with its path; and a mesh read is written as a .glb that reads
// back with as many vertices and triangles. Sanitizers catch the rest.
#include <unistd.h>

#include <cstdint>
#include <cstdio>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <stdexcept>
#include <string>

#include "nodes/mesh/mesh_io.h"

namespace {
namespace fs = std::filesystem;

const fs::path& folder() {
  static const fs::path dir = [] {
    fs::path d = fs::temp_directory_path() / ("scaffold-fuzz-gltf-" + std::to_string(::getpid()));
    fs::create_directories(d);
    return d;
  }();
  return dir;
}

void put(const std::string& path, const std::string& bytes) {
  std::ofstream out(path, std::ios::binary | std::ios::trunc);
  out.write(bytes.data(), static_cast<std::streamsize>(bytes.size()));
}

[[noreturn]] void fail(const std::string& what) {
  std::fprintf(stderr, "%s\n", what.c_str());
  std::abort();
}
}  // namespace

extern "C" int LLVMFuzzerTestOneInput(const uint8_t* data, size_t size) {
  using namespace scaffold;
  if (size < 1) return 0;
  const bool binary = data[0] % 2 == 0;
  const std::string path = (folder() / (binary ? "m.glb" : "m.gltf")).string();
  put(path, std::string(reinterpret_cast<const char*>(data + 1), size - 1));
  std::shared_ptr<Mesh> mesh;
  try {
    mesh = load_mesh(path);
  } catch (const std::runtime_error& e) {
    if (std::string(e.what()).rfind(path, 0) != 0) fail("an error that does not name the file: " + std::string(e.what()));
    return 0;
  }
  // What was read is written, and reads back.
  const std::string again = (folder() / "again.glb").string();
  try {
    put(again, encode_mesh(*mesh, nullptr, again).bytes);
    const auto back = load_mesh(again);
    if (back->vertex_count() != mesh->vertex_count() || back->triangles.size() != mesh->triangles.size())
      fail("read back with " + std::to_string(back->vertex_count()) + " vertices and " + std::to_string(back->triangles.size()) +
           " triangles, written with " + std::to_string(mesh->vertex_count()) + " and " + std::to_string(mesh->triangles.size()));
  } catch (const std::runtime_error& e) {
    fail("a mesh read could not be written and read back: " + std::string(e.what()));
  }
  return 0;
}
