# scaffold: reshape a 3D character mesh to follow a 2D scaffold sketch.
cmake_minimum_required(VERSION 3.25)
project(scaffold VERSION 0.1.0 LANGUAGES CXX)

set(CMAKE_CXX_STANDARD 20)
set(CMAKE_CXX_STANDARD_REQUIRED ON)
set(CMAKE_CXX_EXTENSIONS OFF)
if(NOT CMAKE_BUILD_TYPE)
  set(CMAKE_BUILD_TYPE Release CACHE STRING "" FORCE)
endif()
add_compile_options(-Wall -Wextra)
# GCC 12 reports a false -Wrestrict inside libstdc++'s std::string (GCC bug 105329).
if(CMAKE_CXX_COMPILER_ID STREQUAL "GNU" AND CMAKE_CXX_COMPILER_VERSION VERSION_LESS 13)
  add_compile_options(-Wno-restrict)
endif()

include(GNUInstallDirs)
# Where an installed scaffold (`cmake --install`) keeps its plugins and shipped data, from its
# bin folder: found relative to the executable, so that the installed tree can move.
file(RELATIVE_PATH SCAFFOLD_INSTALLED_PLUGINS "${CMAKE_INSTALL_FULL_BINDIR}" "${CMAKE_INSTALL_FULL_LIBDIR}/scaffold")
file(RELATIVE_PATH SCAFFOLD_INSTALLED_DATA "${CMAKE_INSTALL_FULL_BINDIR}" "${CMAKE_INSTALL_FULL_DATADIR}/scaffold/anatomy")

option(SCAFFOLD_TESTS "Build the tests" ON)
option(SCAFFOLD_BENCH "Build the benchmarks" ON)
option(SCAFFOLD_FUZZ "Build the libFuzzer targets (clang only; tests/fuzz/README.md)" OFF)
if(SCAFFOLD_FUZZ)
  # Everything built here is instrumented for libFuzzer's coverage and the sanitizers: a build
  # folder of its own, for the targets in tests/fuzz.
  if(NOT CMAKE_CXX_COMPILER_ID STREQUAL "Clang")
    message(FATAL_ERROR "SCAFFOLD_FUZZ needs clang (libFuzzer): configure with -DCMAKE_CXX_COMPILER=clang++ -DCMAKE_C_COMPILER=clang")
  endif()
  add_compile_options(-g -O1 -fno-omit-frame-pointer -fsanitize=fuzzer-no-link,address,undefined -fno-sanitize-recover=undefined)
  add_link_options(-fsanitize=address,undefined)
endif()

# OpenMesh and Eigen before CGAL: CGAL prepends its own Find modules, which shadow theirs
# (../shared/BUILD-NOTES.md).
find_package(Threads REQUIRED)
find_package(OpenMesh CONFIG REQUIRED)
find_package(Eigen3 CONFIG REQUIRED)
find_package(glm REQUIRED)
find_package(TinyGLTF REQUIRED)
find_package(assimp REQUIRED)
find_package(draco CONFIG REQUIRED)
find_package(meshoptimizer CONFIG REQUIRED)
find_package(CLI11 REQUIRED)
find_package(nlohmann_json REQUIRED)
find_package(pugixml REQUIRED)
find_package(zstd REQUIRED)
find_package(ZLIB REQUIRED)
find_package(CGAL REQUIRED)
find_package(PNG REQUIRED)
find_package(Freetype REQUIRED)
find_package(PkgConfig REQUIRED)
# OpenImageIO's own CMake config is broken on Debian 12; pkg-config works.
pkg_check_modules(OIIO REQUIRED IMPORTED_TARGET OpenImageIO)
pkg_check_modules(XXHASH REQUIRED IMPORTED_TARGET libxxhash)
pkg_check_modules(QPDF REQUIRED IMPORTED_TARGET libqpdf)
pkg_check_modules(MINIZIP REQUIRED IMPORTED_TARGET minizip)
# potrace ships neither a CMake file nor a .pc.
find_path(POTRACE_INCLUDE_DIR potracelib.h REQUIRED)
find_library(POTRACE_LIBRARY potrace REQUIRED)
add_library(potrace UNKNOWN IMPORTED)
set_target_properties(potrace PROPERTIES IMPORTED_LOCATION ${POTRACE_LIBRARY} INTERFACE_INCLUDE_DIRECTORIES ${POTRACE_INCLUDE_DIR})

# The graph engine: no geometry here.
add_library(scaffold_graph STATIC
  graph/atomic_file.cpp
  graph/cache.cpp
  graph/child.cpp
  graph/describe.cpp
  graph/diagnostics.cpp
  graph/edit.cpp
  graph/evaluator.cpp
  graph/heap.cpp
  graph/watch.cpp
  graph/checker.cpp
  graph/parser.cpp
  graph/schema.cpp
  graph/serialize.cpp
)
target_include_directories(scaffold_graph PUBLIC ${CMAKE_SOURCE_DIR})
target_compile_definitions(scaffold_graph PUBLIC SCAFFOLD_VERSION="${PROJECT_VERSION}"
  PRIVATE SCAFFOLD_DATA_DIR="${CMAKE_SOURCE_DIR}/nodes/anatomy" SCAFFOLD_INSTALLED_DATA="${SCAFFOLD_INSTALLED_DATA}")
target_link_libraries(scaffold_graph PUBLIC Threads::Threads PRIVATE PkgConfig::XXHASH zstd::libzstd_shared)

# Geometry shared by the nodes. Heavy headers (tinygltf, Assimp, OpenMesh) each stay behind one .cpp.
add_library(scaffold_geometry STATIC
  nodes/mesh/mesh.cpp
  nodes/mesh/gltf_io.cpp
  nodes/mesh/assimp_io.cpp
  nodes/mesh/fbx_curves.cpp
  nodes/mesh/openmesh_io.cpp
  nodes/mesh/file_check.cpp
  nodes/mesh/mesh_io.cpp
  nodes/shape/shape_vector.cpp
  nodes/shape/st_space.cpp
  nodes/shape/fit.cpp
  nodes/shape/values.cpp
  nodes/shape/json_file.cpp
  nodes/anatomy/anatomy.cpp
  nodes/sketch/svg.cpp
  nodes/sketch/sketch.cpp
  nodes/sketch/raster.cpp
  nodes/sketch/photoshop.cpp
  nodes/sketch/pdf.cpp
  nodes/sketch/paint_files.cpp
  nodes/render/canvas.cpp
  nodes/render/image_loader.cpp
  nodes/render/png_text.cpp
  nodes/sketch/stroke_graph.cpp
  nodes/render/mesh_raster.cpp
  nodes/geometry/hull.cpp
  nodes/geometry/triangle_tree.cpp
  nodes/geometry/decimate.cpp
  nodes/mesh/segment.cpp
  nodes/mesh/props.cpp
  nodes/deform/zones.cpp
  nodes/deform/st_warp.cpp
  nodes/mesh/heat.cpp
  nodes/mesh/surface.cpp
  nodes/mesh/embed.cpp
  nodes/deform/lattice.cpp
  nodes/deform/metrics.cpp
  nodes/deform/folds.cpp
  nodes/deform/skin_baseline.cpp
  nodes/deform/rig.cpp
  nodes/deform/morphs.cpp
  nodes/deform/props.cpp
)
target_include_directories(scaffold_geometry PUBLIC ${CMAKE_SOURCE_DIR})
target_compile_definitions(scaffold_geometry PRIVATE _USE_MATH_DEFINES)
target_link_libraries(scaffold_geometry
  PUBLIC scaffold_graph glm::glm
  PRIVATE TinyGLTF::TinyGLTF draco::draco meshoptimizer::meshoptimizer assimp::assimp OpenMeshCore pugixml::pugixml potrace CGAL::CGAL Eigen3::Eigen PNG::PNG Freetype::Freetype ZLIB::ZLIB PkgConfig::MINIZIP ${CMAKE_DL_LIBS}
  PUBLIC nlohmann_json::nlohmann_json)

# OpenImageIO lives in a plugin opened on first use: linked into the executable it would load some
# 270 libraries at every start (nodes/render/image_plugin.h).
add_library(scaffold_image MODULE nodes/render/image_plugin.cpp)
target_include_directories(scaffold_image PRIVATE ${CMAKE_SOURCE_DIR})
target_link_libraries(scaffold_image PRIVATE PkgConfig::OIIO)
set_target_properties(scaffold_image PROPERTIES PREFIX "lib" LIBRARY_OUTPUT_DIRECTORY ${CMAKE_BINARY_DIR})
target_compile_definitions(scaffold_geometry PRIVATE SCAFFOLD_PLUGIN_DIR="${CMAKE_BINARY_DIR}")
# As for the PDF plugin below: scaffold refuses an image plugin built from another image_plugin.h.
set_property(DIRECTORY APPEND PROPERTY CMAKE_CONFIGURE_DEPENDS ${CMAKE_SOURCE_DIR}/nodes/render/image_plugin.h)
file(SHA256 ${CMAKE_SOURCE_DIR}/nodes/render/image_plugin.h SCAFFOLD_IMAGE_PLUGIN_HASH)
target_compile_definitions(scaffold_image PRIVATE SCAFFOLD_IMAGE_PLUGIN_HASH="${SCAFFOLD_IMAGE_PLUGIN_HASH}")
# The picture reader (nodes/render/image_reader.h): OpenImageIO's readers in a process of their own,
# started by scaffold; the two refuse each other if built from another image_reader.h.
set_property(DIRECTORY APPEND PROPERTY CMAKE_CONFIGURE_DEPENDS ${CMAKE_SOURCE_DIR}/nodes/render/image_reader.h)
file(SHA256 ${CMAKE_SOURCE_DIR}/nodes/render/image_reader.h SCAFFOLD_IMAGE_READER_HASH)
set_source_files_properties(nodes/render/image_loader.cpp nodes/render/image_reader_main.cpp PROPERTIES COMPILE_DEFINITIONS
  "SCAFFOLD_IMAGE_PLUGIN_HASH=\"${SCAFFOLD_IMAGE_PLUGIN_HASH}\";SCAFFOLD_INSTALLED_PLUGINS=\"${SCAFFOLD_INSTALLED_PLUGINS}\";SCAFFOLD_IMAGE_READER_HASH=\"${SCAFFOLD_IMAGE_READER_HASH}\"")
add_executable(scaffold_image_reader nodes/render/image_reader_main.cpp nodes/render/image_loader.cpp)
target_include_directories(scaffold_image_reader PRIVATE ${CMAKE_SOURCE_DIR})
target_compile_definitions(scaffold_image_reader PRIVATE SCAFFOLD_PLUGIN_DIR="${CMAKE_BINARY_DIR}")
target_link_libraries(scaffold_image_reader PRIVATE scaffold_graph Threads::Threads ${CMAKE_DL_LIBS})
set_target_properties(scaffold_image_reader PROPERTIES OUTPUT_NAME scaffold-image-reader RUNTIME_OUTPUT_DIRECTORY ${CMAKE_BINARY_DIR})
# PDF sketches (nodes/sketch/pdf_page.h): qpdf, with GnuTLS and the eight libraries under it, is
# loaded only when a PDF is read.
add_library(scaffold_pdf MODULE nodes/sketch/pdf_plugin.cpp)
target_include_directories(scaffold_pdf PRIVATE ${CMAKE_SOURCE_DIR})
target_link_libraries(scaffold_pdf PRIVATE PkgConfig::QPDF glm::glm)
target_compile_definitions(scaffold_pdf PRIVATE POINTERHOLDER_TRANSITION=4)  # qpdf 11: std::shared_ptr throughout
# C++17: qpdf 11's JSON.hh holds a vector of its own incomplete class, which clang (14, with
# libstdc++ 12) rejects in C++20, where vector's members are constexpr. The plugin uses nothing
# of C++20, and libstdc++'s types are laid out alike in both, so pdf_page.h's pass as they are.
set_target_properties(scaffold_pdf PROPERTIES CXX_STANDARD 17)
# The plugin and scaffold pass pdf_page.h's types as they are: each is built knowing the header's
# hash, and scaffold refuses a plugin built from another (a stale one left beside a new build).
set_property(DIRECTORY APPEND PROPERTY CMAKE_CONFIGURE_DEPENDS ${CMAKE_SOURCE_DIR}/nodes/sketch/pdf_page.h)
file(SHA256 ${CMAKE_SOURCE_DIR}/nodes/sketch/pdf_page.h SCAFFOLD_PDF_PAGE_HASH)
target_compile_definitions(scaffold_pdf PRIVATE SCAFFOLD_PDF_PAGE_HASH="${SCAFFOLD_PDF_PAGE_HASH}")
set_source_files_properties(nodes/sketch/pdf.cpp PROPERTIES COMPILE_DEFINITIONS SCAFFOLD_PDF_PAGE_HASH="${SCAFFOLD_PDF_PAGE_HASH}")
set_target_properties(scaffold_pdf PROPERTIES PREFIX "lib" LIBRARY_OUTPUT_DIRECTORY ${CMAKE_BINARY_DIR})

# One node type per file. An OBJECT library so that every node's static registration is linked in.
add_library(scaffold_nodes OBJECT
  nodes/build_lattice.cpp
  nodes/ffd.cpp
  nodes/fit_vector.cpp
  nodes/hull.cpp
  nodes/load_mesh.cpp
  nodes/load_sketch.cpp
  nodes/load_vectors.cpp
  nodes/metrics.cpp
  nodes/render.cpp
  nodes/render_sketch.cpp
  nodes/render_zones.cpp
  nodes/save_mesh.cpp
  nodes/save_sketch.cpp
  nodes/save_vectors.cpp
  nodes/segment.cpp
  nodes/skin_baseline.cpp
  nodes/st_warp.cpp
  nodes/zone_rules.cpp
)
target_link_libraries(scaffold_nodes PUBLIC scaffold_geometry)

add_executable(scaffold editor_cli/main.cpp)
target_link_libraries(scaffold PRIVATE scaffold_nodes CLI11::CLI11)
add_dependencies(scaffold scaffold_image scaffold_image_reader scaffold_pdf)

# `cmake --install build --prefix /studio/tools/scaffold`: the executable, its two plugins and its picture reader, the
# shipped anatomy and zone files, the example graphs with their sketches, and the documentation.
install(TARGETS scaffold RUNTIME DESTINATION ${CMAKE_INSTALL_BINDIR})
install(TARGETS scaffold_image scaffold_pdf LIBRARY DESTINATION ${CMAKE_INSTALL_LIBDIR}/scaffold)
install(TARGETS scaffold_image_reader RUNTIME DESTINATION ${CMAKE_INSTALL_LIBDIR}/scaffold)
install(DIRECTORY nodes/anatomy/ DESTINATION ${CMAKE_INSTALL_DATADIR}/scaffold/anatomy
  FILES_MATCHING PATTERN "*.anatomy" PATTERN "*.zones")
install(DIRECTORY graphs/ DESTINATION ${CMAKE_INSTALL_DATADIR}/scaffold/graphs PATTERN out EXCLUDE)
install(DIRECTORY docs/ DESTINATION ${CMAKE_INSTALL_DOCDIR})
install(FILES README.md DESTINATION ${CMAKE_INSTALL_DOCDIR})

if(SCAFFOLD_FUZZ)
  add_subdirectory(tests/fuzz)
endif()
if(SCAFFOLD_TESTS)
  enable_testing()
  add_subdirectory(tests)
endif()
