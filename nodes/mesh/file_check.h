// scaffold — mesh library. SPDX-License-Identifier: MIT
// A check of OBJ, OFF and PLY files before OpenMesh reads them.
//
// Written by hand because OpenMesh 9's readers trust their input: an OBJ face naming a vertex the
// file lacks corrupts the heap ("double free or corruption"), a PLY header with a misspelt type or
// a face index out of range crashes, and an OFF file cut short after its counts, or a PLY that
// claims millions of vertices it does not hold, hangs (found by fuzzing LoadMesh; Assimp's PLY
// reader crashes and hangs on the same files). Reading the files ourselves would mean a second
// reader; this only walks them, as OpenMesh will, and refuses what it could not survive, naming
// the line.
#pragma once

#include <string>
#include <string_view>

namespace scaffold::detail {

// Throws std::runtime_error "path:line: what is wrong" for a file of `ext` (".obj", ".off",
// ".ply"; others pass) that OpenMesh could not read safely: a face corner that is not an index or
// names a vertex (texture coordinate, normal) the file does not have, a vertex that is not three
// finite numbers, a PLY header OpenMesh does not know, counts the file is too short to hold.
void check_mesh_file(const std::string& path, std::string_view bytes, const std::string& ext);

}  // namespace scaffold::detail
