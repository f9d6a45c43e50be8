# Benchmarks (Google Benchmark). Built with the tests, run by hand:
#   ./build/tests/bench/scaffold_bench
find_package(benchmark REQUIRED)
add_executable(scaffold_bench rerun_bench.cpp fit_bench.cpp mesh_bench.cpp bench_meshes.cpp)
target_include_directories(scaffold_bench PRIVATE ${CMAKE_SOURCE_DIR})
target_link_libraries(scaffold_bench PRIVATE scaffold_nodes benchmark::benchmark benchmark::benchmark_main)
target_compile_definitions(scaffold_bench PRIVATE SCAFFOLD_BIN="$<TARGET_FILE:scaffold>" SCAFFOLD_SOURCE_DIR="${CMAKE_SOURCE_DIR}")
add_dependencies(scaffold_bench scaffold)
