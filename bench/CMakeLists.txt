# evbatch_bench: the Google Benchmark executable (docs/performance.md). Links the CGAL-free core,
# the skeleton JSON reader and the mesh module (which keeps CGAL inside its own sources).
find_package(benchmark REQUIRED)

# The synthetic skeleton generators are shared with the tests; build them here when the test
# tree (which normally provides evbatch::testing) is not configured.
if(NOT TARGET evbatch::testing)
  add_library(evbatch_bench_testing STATIC ${PROJECT_SOURCE_DIR}/tests/support/synthetic_skeleton.cpp)
  target_include_directories(evbatch_bench_testing PUBLIC ${PROJECT_SOURCE_DIR}/tests/support)
  target_link_libraries(evbatch_bench_testing PUBLIC evbatch::core)
  target_compile_features(evbatch_bench_testing PUBLIC cxx_std_20)
  add_library(evbatch::testing ALIAS evbatch_bench_testing)
endif()
if(NOT TARGET evbatch::pipeline_io)
  include(${PROJECT_SOURCE_DIR}/pipeline/cache.cmake)
endif()

add_executable(evbatch_bench
  bench_main.cpp
  bench_matching.cpp
  bench_features.cpp
  bench_extraction.cpp
  bench_repair.cpp
  bench_t4.cpp
  synthetic_pairs.cpp
  real_feature_graphs.cpp
  heap_tracker.cpp)
target_link_libraries(evbatch_bench PRIVATE
  evbatch::core evbatch::mesh evbatch::pipeline_io evbatch::testing benchmark::benchmark)
target_compile_features(evbatch_bench PRIVATE cxx_std_20)
get_filename_component(EVBATCH_BENCH_SHARED_DIR "${PROJECT_SOURCE_DIR}/../shared" ABSOLUTE)
target_compile_definitions(evbatch_bench PRIVATE
  EVBATCH_SOURCE_DIR="${PROJECT_SOURCE_DIR}"
  EVBATCH_SHARED_DIR="${EVBATCH_BENCH_SHARED_DIR}")
# The repair benchmarks build their meshes with the mesh suites' generators (header only).
target_include_directories(evbatch_bench PRIVATE ${PROJECT_SOURCE_DIR}/tests/mesh)
