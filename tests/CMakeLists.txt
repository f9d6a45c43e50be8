find_package(GTest REQUIRED)
include(GoogleTest)

add_executable(scaffold_tests
  graph/parser_test.cpp
  graph/checker_test.cpp
  graph/atomic_file_test.cpp
  graph/cache_test.cpp
  graph/evaluator_test.cpp
  graph/edit_test.cpp
  graph/watch_test.cpp
  graph/test_nodes.cpp
  nodes/mesh_io_test.cpp
  nodes/shape_test.cpp
  nodes/sketch_test.cpp
  nodes/save_sketch_test.cpp
  nodes/render_zones_test.cpp
  nodes/anatomy_test.cpp
  nodes/segment_test.cpp
  nodes/st_warp_test.cpp
  nodes/ffd_test.cpp
  nodes/rig_test.cpp
  nodes/props_test.cpp
  e2e/cli_test.cpp
  e2e/blender_test.cpp
  e2e/inkscape_test.cpp
  test_util.cpp
  bench/bench_meshes.cpp
)
target_include_directories(scaffold_tests PRIVATE ${CMAKE_SOURCE_DIR} ${CMAKE_CURRENT_SOURCE_DIR})
target_link_libraries(scaffold_tests PRIVATE scaffold_nodes ZLIB::ZLIB GTest::gtest GTest::gmock GTest::gtest_main)
target_compile_definitions(scaffold_tests PRIVATE
  SCAFFOLD_BIN="$<TARGET_FILE:scaffold>"
  SCAFFOLD_STALE_PLUGIN_DIR="${CMAKE_BINARY_DIR}/stale_plugin"
  SCAFFOLD_IMAGE_READER="$<TARGET_FILE:scaffold_image_reader>"
  SCAFFOLD_IMAGE_READER_HASH="${SCAFFOLD_IMAGE_READER_HASH}"
  SCAFFOLD_SOURCE_DIR="${CMAKE_SOURCE_DIR}"
  SCAFFOLD_VALIDATOR="${CMAKE_CURRENT_SOURCE_DIR}/gltf_validator/validate.js")
add_dependencies(scaffold_tests scaffold scaffold_pdf_stale scaffold_image_stale)
# The PDF and image plugins as a stale build would leave them (built from another pdf_page.h and
# image_plugin.h), in a folder of their own, which scaffold must refuse (e2e/cli_test.cpp).
add_library(scaffold_pdf_stale MODULE ${CMAKE_SOURCE_DIR}/nodes/sketch/pdf_plugin.cpp)
target_include_directories(scaffold_pdf_stale PRIVATE ${CMAKE_SOURCE_DIR})
target_link_libraries(scaffold_pdf_stale PRIVATE PkgConfig::QPDF glm::glm)
target_compile_definitions(scaffold_pdf_stale PRIVATE POINTERHOLDER_TRANSITION=4 SCAFFOLD_PDF_PAGE_HASH="another build")
set_target_properties(scaffold_pdf_stale PROPERTIES OUTPUT_NAME scaffold_pdf PREFIX "lib" LIBRARY_OUTPUT_DIRECTORY ${CMAKE_BINARY_DIR}/stale_plugin)
add_library(scaffold_image_stale MODULE ${CMAKE_SOURCE_DIR}/nodes/render/image_plugin.cpp)
target_include_directories(scaffold_image_stale PRIVATE ${CMAKE_SOURCE_DIR})
target_link_libraries(scaffold_image_stale PRIVATE PkgConfig::OIIO)
target_compile_definitions(scaffold_image_stale PRIVATE SCAFFOLD_IMAGE_PLUGIN_HASH="another build")
set_target_properties(scaffold_image_stale PROPERTIES OUTPUT_NAME scaffold_image PREFIX "lib" LIBRARY_OUTPUT_DIRECTORY ${CMAKE_BINARY_DIR}/stale_plugin)
gtest_discover_tests(scaffold_tests DISCOVERY_TIMEOUT 60 PROPERTIES TIMEOUT 300)

if(SCAFFOLD_BENCH)
  add_subdirectory(bench)
endif()
