# libFuzzer targets for the text scaffold reads before any library does: graph files (with
# --set edits and `scaffold set`), anatomy files and zone files. Built only with
# -DSCAFFOLD_FUZZ=ON and clang (README.md here says how to run them); not part of CI.
if(NOT CMAKE_CXX_COMPILER_ID STREQUAL "Clang")
  message(FATAL_ERROR "SCAFFOLD_FUZZ needs clang (libFuzzer): configure with -DCMAKE_CXX_COMPILER=clang++")
endif()
set(SCAFFOLD_FUZZ_FLAGS -g -O1 -fno-omit-frame-pointer -fsanitize=address,undefined -fno-sanitize-recover=undefined)

# The engine and the two parsers again, instrumented for coverage and the sanitizers.
add_library(scaffold_fuzz_text STATIC
  ${CMAKE_SOURCE_DIR}/graph/atomic_file.cpp
  ${CMAKE_SOURCE_DIR}/graph/cache.cpp
  ${CMAKE_SOURCE_DIR}/graph/checker.cpp
  ${CMAKE_SOURCE_DIR}/graph/describe.cpp
  ${CMAKE_SOURCE_DIR}/graph/diagnostics.cpp
  ${CMAKE_SOURCE_DIR}/graph/edit.cpp
  ${CMAKE_SOURCE_DIR}/graph/evaluator.cpp
  ${CMAKE_SOURCE_DIR}/graph/parser.cpp
  ${CMAKE_SOURCE_DIR}/graph/schema.cpp
  ${CMAKE_SOURCE_DIR}/graph/serialize.cpp
  ${CMAKE_SOURCE_DIR}/graph/watch.cpp
  ${CMAKE_SOURCE_DIR}/nodes/anatomy/anatomy.cpp
  ${CMAKE_SOURCE_DIR}/nodes/deform/zones.cpp
)
target_include_directories(scaffold_fuzz_text PUBLIC ${CMAKE_SOURCE_DIR})
target_compile_options(scaffold_fuzz_text PUBLIC ${SCAFFOLD_FUZZ_FLAGS} PRIVATE -fsanitize=fuzzer-no-link)
target_link_options(scaffold_fuzz_text PUBLIC -fsanitize=address,undefined)
target_compile_definitions(scaffold_fuzz_text PUBLIC SCAFFOLD_VERSION="${PROJECT_VERSION}"
  PRIVATE SCAFFOLD_DATA_DIR="${CMAKE_SOURCE_DIR}/nodes/anatomy" SCAFFOLD_INSTALLED_DATA="${SCAFFOLD_INSTALLED_DATA}")
target_link_libraries(scaffold_fuzz_text PUBLIC Threads::Threads PkgConfig::XXHASH zstd::libzstd_shared)

foreach(target fuzz_graph fuzz_anatomy fuzz_zones)
  add_executable(${target} ${target}.cpp)
  target_compile_options(${target} PRIVATE -fsanitize=fuzzer)
  target_link_options(${target} PRIVATE -fsanitize=fuzzer)
  target_link_libraries(${target} PRIVATE scaffold_fuzz_text)
endforeach()
