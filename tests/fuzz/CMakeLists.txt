# libFuzzer targets for what scaffold reads itself, before or beside the libraries: graph files
# (with --set edits and `scaffold set`), anatomy and zone files, SVG sketches, its own readers of
# mesh files' text, the mesh readers that run in its own process (glTF, OBJ, PLY, OFF, STL), and
# scanned and painted sketches.
# Built only with -DSCAFFOLD_FUZZ=ON and clang, which instruments the whole build
# (CMakeLists.txt); README.md here says how to run them. Not part of CI.

# The two parsers alone, so that their targets need not wait for the geometry library.
add_library(scaffold_fuzz_text STATIC ${CMAKE_SOURCE_DIR}/nodes/anatomy/anatomy.cpp ${CMAKE_SOURCE_DIR}/nodes/deform/zones.cpp)
target_link_libraries(scaffold_fuzz_text PUBLIC scaffold_graph)

foreach(target fuzz_graph fuzz_anatomy fuzz_zones fuzz_svg fuzz_mesh_text fuzz_mesh fuzz_picture)
  add_executable(${target} ${target}.cpp)
  target_link_options(${target} PRIVATE -fsanitize=fuzzer)
endforeach()
target_link_libraries(fuzz_graph PRIVATE scaffold_graph)
target_link_libraries(fuzz_anatomy PRIVATE scaffold_fuzz_text)
target_link_libraries(fuzz_zones PRIVATE scaffold_fuzz_text)
target_link_libraries(fuzz_svg PRIVATE scaffold_geometry)
target_link_libraries(fuzz_mesh_text PRIVATE scaffold_geometry)
target_link_libraries(fuzz_mesh PRIVATE scaffold_geometry)
target_link_libraries(fuzz_picture PRIVATE scaffold_geometry)
add_dependencies(fuzz_picture scaffold_image)  # the plugin it reads pictures through
target_compile_definitions(fuzz_svg PRIVATE SCAFFOLD_SOURCE_DIR="${CMAKE_SOURCE_DIR}")
