// scaffold — mesh library. SPDX-License-Identifier: MIT
// A check of OBJ, OFF and PLY files before OpenMesh reads them, and what OpenMesh's OBJ reader
// leaves out (each face's material, a .mtl's plain colours).
//
// Written by hand because OpenMesh 9's readers trust their input: an OBJ face naming a vertex the
// file lacks corrupts the heap ("double free or corruption"), a PLY header with a misspelt type or
// a face index out of range crashes, and an OFF file cut short after its counts, or a PLY that
// claims millions of vertices it does not hold, hangs (found by fuzzing LoadMesh; Assimp's PLY
// reader crashes and hangs on the same files). Reading the files ourselves would mean a second
// reader; this only walks them, as OpenMesh will, and refuses what it could not survive, naming
// the line.
#pragma once

#include <array>
#include <cstdint>
#include <glm/glm.hpp>
#include <map>
#include <string>
#include <string_view>
#include <vector>

namespace scaffold::detail {

// Throws std::runtime_error "path:line: what is wrong" for a file of `ext` (".obj", ".off",
// ".ply"; others pass) that OpenMesh could not read safely: a face corner that is not an index or
// names a vertex (texture coordinate, normal) the file does not have, a vertex that is not three
// finite numbers, a PLY header OpenMesh does not know, counts the file is too short to hold.
void check_mesh_file(const std::string& path, std::string_view bytes, const std::string& ext);

// What OpenMesh's OBJ reader leaves out, read from the same text: the material each face's
// `usemtl` gave it (OpenMesh keeps a .mtl's colour per face, and leaves a face with no material
// uninitialised, so a colour cannot be told from garbage). Each polygon is a fan of triangles from
// its first corner, as OpenMesh adds it; a triangle two of whose corners are one vertex, which
// OpenMesh does not add, is left out. Call after check_mesh_file.
struct ObjTriangles {
  std::vector<std::string> materials;           // the names `usemtl` gave, each once
  std::vector<std::array<uint32_t, 3>> corners;  // per triangle, its vertices (0-based)
  std::vector<int32_t> material;                // per triangle, into `materials`; -1: before any usemtl
  size_t vertices = 0;                          // the file's `v` lines
  size_t coloured_vertices = 0;                 // of them, those with a colour (`v x y z r g b`)
  std::vector<std::string> libraries;           // the .mtl files `mtllib` names
  std::vector<std::string> objects;             // the names `o` gave, each once
  std::vector<int32_t> object;                  // per triangle, into `objects`; -1: before any `o`
  std::vector<glm::vec3> normals;               // the `vn` lines (a malformed one as (0, 0, 0))
  std::vector<std::array<int32_t, 3>> corner_normals;  // per triangle, each corner's `vn` (0-based; -1: none)
  std::vector<std::array<bool, 3>> corner_textured;    // per triangle, whether each corner names a `vt`
};
ObjTriangles obj_triangles(std::string_view text);

// A .mtl's materials by name: the colour (Kd, and d or 1 - Tr as its alpha; a material with no Kd
// has none), the normal map's statement (what follows map_Bump, bump or norm: mtl_map reads it)
// and the colour texture's (map_Kd), which OpenMesh reads where it finds the .mtl.
struct MtlMaterial {
  bool coloured = false;
  glm::vec4 colour{1.0f};
  std::string normal_map;
  std::string colour_map;  // what follows its first map_Kd (OpenMesh reads it too; see load_openmesh)
  glm::vec3 glow{0};       // Ke, the emissive colour (beyond 1 for a bright one)
  std::string glow_map;    // what follows map_Ke
  std::string opacity_map;  // what follows map_d (not kept: said)
};
std::map<std::string, MtlMaterial> mtl_materials(std::string_view text);

// A .mtl texture statement's argument (what follows `map_Kd`): its options, then the file name,
// which may hold spaces. `-o` and `-s` (each one to three numbers) place the texture on its
// texture coordinates, OBJ's (u, v) looking up (o + s * (u, v)); the other options (-bm 1,
// -clamp on, -mm 0 1, ...) are read past.
struct MtlMap {
  std::string file;
  glm::vec2 offset{0}, scale{1};
  float bump = 1;  // -bm: a bump or normal map's strength
};
MtlMap mtl_map(std::string_view argument);

}  // namespace scaffold::detail
