# evbatch_core: the pure matching core (paper §3-§5). In-memory data only: no files, JSON,
# printing or threads. Sources are listed explicitly (a missing one fails the generate step); one
# algorithm per header/source pair.
set(EVBATCH_CORE_SOURCES
  src/skeleton_graph.cpp
  src/skeletal_geodesics.cpp
  src/skeleton_descriptors.cpp
  src/mds_embedding.cpp
  src/feature_graph.cpp
  src/pruning_tests.cpp
  src/electors_search.cpp
  src/electors_search_breadth_first.cpp
  src/voting.cpp
  src/assignment_baseline.cpp
  src/match_feature_graphs.cpp
  src/refine_siblings.cpp
  src/resolve_mirror_flips.cpp
  src/terminal_chirality.cpp
  src/compatible_skeletons.cpp
  src/collection_consistency.cpp
  src/simplify_skeleton.cpp
  src/consensus_skeleton.cpp
)
add_library(evbatch_core STATIC ${EVBATCH_CORE_SOURCES})
add_library(evbatch::core ALIAS evbatch_core)
target_include_directories(evbatch_core PUBLIC
  $<BUILD_INTERFACE:${CMAKE_CURRENT_SOURCE_DIR}/include>
  PRIVATE ${CMAKE_CURRENT_SOURCE_DIR}/src)
target_link_libraries(evbatch_core PUBLIC Eigen3::Eigen)
target_compile_features(evbatch_core PUBLIC cxx_std_20)
# No fused multiply-add contraction: T4 tests two candidates per vector (rotation_kernel.h) and
# must round exactly like the scalar reference, and results must not depend on the target CPU.
target_compile_options(evbatch_core PRIVATE $<$<CXX_COMPILER_ID:GNU,Clang>:-ffp-contract=off>)
# The search counts candidates with popcount on every expanded node; without -mpopcnt GCC calls
# libgcc's software version. POPCNT is in every x86-64 CPU since 2008 (x86-64-v2).
if(CMAKE_SYSTEM_PROCESSOR MATCHES "x86_64|AMD64")
  set_source_files_properties(src/electors_search.cpp PROPERTIES COMPILE_OPTIONS "-mpopcnt")
endif()
# pruning_tests.cpp holds T4's AVX2 / AVX-512 entry points. GCC's -Wpsabi notes that 256/512-bit
# vectors are passed differently with and without AVX; every helper that takes or returns one is
# inlined into its entry point (flatten + always_inline), so no such call exists: silence it.
if(CMAKE_CXX_COMPILER_ID STREQUAL "GNU")
  set_source_files_properties(src/pruning_tests.cpp PROPERTIES COMPILE_OPTIONS "-Wno-psabi")
endif()
