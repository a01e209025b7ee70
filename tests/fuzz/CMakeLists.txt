# libFuzzer harnesses over evbatch's file readers, built with AddressSanitizer and
# UndefinedBehaviorSanitizer (scripts/fuzz.sh configures, builds and runs them). The readers come
# from instrumented copies of the evbatch libraries (evbatch_fuzz_library below) that leave out
# the heavy sources no reader reaches (the MCF, the run's stages, the CLI).
# Clang 16 or newer: libFuzzer is clang's, and the sources use C++20 lambda captures of
# structured bindings (pipeline/src/config.cpp), which clang 14 rejects.
if(NOT CMAKE_CXX_COMPILER_ID STREQUAL "Clang" OR CMAKE_CXX_COMPILER_VERSION VERSION_LESS 16)
  message(FATAL_ERROR "EVBATCH_BUILD_FUZZ needs clang 16 or newer (found "
                      "${CMAKE_CXX_COMPILER_ID} ${CMAKE_CXX_COMPILER_VERSION}); configure with "
                      "-DCMAKE_CXX_COMPILER=clang++-16 (scripts/fuzz.sh does; Debian: "
                      "scripts/install-deps.sh --fuzz)")
endif()

include(CheckCXXSourceCompiles)
set(CMAKE_REQUIRED_FLAGS "-fsanitize=fuzzer,address,undefined")
set(CMAKE_REQUIRED_LINK_OPTIONS "-fsanitize=fuzzer,address,undefined")
check_cxx_source_compiles([[
#include <cstddef>
#include <cstdint>
extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t*, std::size_t) { return 0; }
]] EVBATCH_HAVE_LIBFUZZER)
unset(CMAKE_REQUIRED_FLAGS)
unset(CMAKE_REQUIRED_LINK_OPTIONS)
if(NOT EVBATCH_HAVE_LIBFUZZER)
  message(FATAL_ERROR "clang cannot link -fsanitize=fuzzer,address,undefined: the libFuzzer and "
                      "sanitizer runtimes are missing (Debian: apt-get install libclang-rt-16-dev, "
                      "or scripts/install-deps.sh --fuzz)")
endif()

if(NOT TARGET evbatch_pipeline)
  message(FATAL_ERROR "EVBATCH_BUILD_FUZZ needs EVBATCH_BUILD_PIPELINE=ON (the config and "
                      "skeleton readers live in the pipeline libraries)")
endif()

# The imported targets the evbatch libraries link, visible here too.
find_package(CGAL 5.5 REQUIRED)
# CGAL's config returns early once its targets exist, without adding its module folder.
list(APPEND CMAKE_MODULE_PATH "${CGAL_DIR}")
include(CGAL_Eigen3_support)
find_package(nlohmann_json 3.2 REQUIRED)
find_package(TBB REQUIRED)
find_package(CLI11 REQUIRED)
find_package(SQLite3 REQUIRED)

# Sanitizers on everything under test; a UBSan report aborts so that libFuzzer records it.
set(EVBATCH_FUZZ_SANITIZERS -fsanitize=address,undefined -fno-sanitize-recover=all
                            -fno-omit-frame-pointer)

# evbatch_fuzz_library(REAL [EXCLUDE regex]): evbatch_fuzzed_<name>, a copy of the evbatch
# library REAL (evbatch_<name>) compiled with the sanitizers and libFuzzer's coverage
# instrumentation. The copy takes REAL's source list, per-source compile options, include
# directories, definitions, options, features and link libraries (evbatch ones replaced by their
# fuzzed copies, which must be made first), so it follows REAL as that changes. Sources whose
# file name or path below REAL's folder matches EXCLUDE are left out, and so are generated ones (the report's embedded
# assets): no fuzzed reader reaches them, and leaving them out saves compile time; a reader that
# comes to need one fails to link, naming the symbol. A static archive: each fuzzer links only
# the objects it references.
function(evbatch_fuzz_library real)
  cmake_parse_arguments(ARG "" "EXCLUDE" "" ${ARGN})
  if(NOT TARGET ${real})
    message(FATAL_ERROR "evbatch_fuzz_library: no target ${real}")
  endif()
  string(REGEX REPLACE "^evbatch_" "evbatch_fuzzed_" copy ${real})
  get_target_property(sources ${real} SOURCES)
  get_target_property(source_dir ${real} SOURCE_DIR)
  set(files)
  foreach(source IN LISTS sources)
    get_filename_component(file "${source}" ABSOLUTE BASE_DIR "${source_dir}")
    get_filename_component(name "${file}" NAME)
    file(RELATIVE_PATH relative "${source_dir}" "${file}")
    get_source_file_property(generated "${file}" DIRECTORY "${source_dir}" GENERATED)
    if(generated OR (ARG_EXCLUDE AND (name MATCHES "${ARG_EXCLUDE}" OR relative MATCHES "${ARG_EXCLUDE}")))
      continue()
    endif()
    if(NOT EXISTS "${file}")
      message(FATAL_ERROR "evbatch_fuzz_library(${real}): source ${file} does not exist")
    endif()
    list(APPEND files "${file}")
    get_source_file_property(options "${file}" DIRECTORY "${source_dir}" COMPILE_OPTIONS)
    if(options)
      set_source_files_properties("${file}" PROPERTIES COMPILE_OPTIONS "${options}")
    endif()
  endforeach()

  add_library(${copy} STATIC ${files})
  foreach(kind INCLUDE_DIRECTORIES COMPILE_DEFINITIONS COMPILE_OPTIONS COMPILE_FEATURES)
    get_target_property(private ${real} ${kind})
    get_target_property(public ${real} INTERFACE_${kind})
    if(NOT private)
      set(private)
    endif()
    if(NOT public)
      set(public)
    endif()
    if(kind STREQUAL "INCLUDE_DIRECTORIES")
      target_include_directories(${copy} PRIVATE ${private} INTERFACE ${public})
    elseif(kind STREQUAL "COMPILE_DEFINITIONS")
      target_compile_definitions(${copy} PRIVATE ${private} INTERFACE ${public})
    elseif(kind STREQUAL "COMPILE_OPTIONS")
      target_compile_options(${copy} PRIVATE ${private} INTERFACE ${public})
    else()
      target_compile_features(${copy} PRIVATE ${private} INTERFACE ${public})
    endif()
  endforeach()
  get_target_property(links ${real} LINK_LIBRARIES)
  set(mapped)
  foreach(link IN LISTS links)
    if(TARGET ${link})
      get_target_property(aliased ${link} ALIASED_TARGET)
      if(aliased)
        set(link ${aliased})
      endif()
    endif()
    if(link MATCHES "^evbatch_")
      string(REGEX REPLACE "^evbatch_" "evbatch_fuzzed_" link ${link})
      if(NOT TARGET ${link})
        message(FATAL_ERROR "evbatch_fuzz_library(${real}): make ${link} before it")
      endif()
    elseif(link MATCHES "::" AND NOT TARGET ${link})
      message(FATAL_ERROR "evbatch_fuzz_library(${real}): ${link} is not a target here "
                          "(find_package it in tests/fuzz/CMakeLists.txt)")
    endif()
    list(APPEND mapped ${link})
  endforeach()
  target_link_libraries(${copy} PUBLIC ${mapped})
  # -Wno-psabi: clang's notes on the core's AVX entry points (core/CMakeLists.txt silences
  # GCC's the same way).
  target_compile_options(${copy} PRIVATE ${EVBATCH_FUZZ_SANITIZERS} -fsanitize=fuzzer-no-link
                                         -Wno-psabi)
  target_link_options(${copy} INTERFACE ${EVBATCH_FUZZ_SANITIZERS})
endfunction()

evbatch_fuzz_library(evbatch_core)
# The MCF skeleton extraction: no reader reaches it.
evbatch_fuzz_library(evbatch_mesh EXCLUDE "^extract_skeleton")
# Scoring, tables, the report and tagging: the landmarks and config readers need none of them
# (the config checks the labelling options, so label_feature_nodes and text_format stay).
evbatch_fuzz_library(evbatch_eval
  EXCLUDE "report|tables|tagging|tag_leave|score_pair")
evbatch_fuzz_library(evbatch_pipeline_io)
# The run's stages and the CLI: the config reader needs none of them.
evbatch_fuzz_library(evbatch_pipeline
  EXCLUDE "stage|batch_run|extract_worker|shard|merge|commands|results_db")

add_custom_target(evbatch_fuzz)

# evbatch_add_fuzzer(NAME SOURCE LIBS...): a libFuzzer executable (libFuzzer provides main()).
function(evbatch_add_fuzzer name source)
  add_executable(${name} ${source})
  target_link_libraries(${name} PRIVATE ${ARGN})
  target_include_directories(${name} PRIVATE ${CMAKE_CURRENT_SOURCE_DIR})
  target_compile_options(${name} PRIVATE ${EVBATCH_FUZZ_SANITIZERS} -fsanitize=fuzzer)
  target_link_options(${name} PRIVATE ${EVBATCH_FUZZ_SANITIZERS} -fsanitize=fuzzer)
  target_compile_features(${name} PRIVATE cxx_std_20)
  add_dependencies(evbatch_fuzz ${name})
endfunction()

evbatch_add_fuzzer(evbatch_fuzz_read_mesh fuzz_read_mesh.cpp evbatch_fuzzed_mesh)
evbatch_add_fuzzer(evbatch_fuzz_landmarks fuzz_landmarks.cpp evbatch_fuzzed_eval)
evbatch_add_fuzzer(evbatch_fuzz_config fuzz_config.cpp evbatch_fuzzed_pipeline)
evbatch_add_fuzzer(evbatch_fuzz_skeleton_json fuzz_skeleton_json.cpp evbatch_fuzzed_pipeline_io)
# evbatch_fuzzed_pipeline for kExtractionPayloadVersion (pipeline/extract_worker.h).
evbatch_add_fuzzer(evbatch_fuzz_skeleton_cache fuzz_skeleton_cache.cpp evbatch_fuzzed_pipeline_io
                   evbatch_fuzzed_pipeline)

# Writes the generated seed inputs (small meshes in every format and encoding, skeleton JSON,
# cache entries, a config with every option) for scripts/fuzz.sh.
add_executable(evbatch_fuzz_seeds make_seeds.cpp)
target_link_libraries(evbatch_fuzz_seeds PRIVATE evbatch_fuzzed_pipeline evbatch_fuzzed_pipeline_io)
target_include_directories(evbatch_fuzz_seeds PRIVATE ${CMAKE_CURRENT_SOURCE_DIR})
target_compile_options(evbatch_fuzz_seeds PRIVATE ${EVBATCH_FUZZ_SANITIZERS})
target_compile_features(evbatch_fuzz_seeds PRIVATE cxx_std_20)
add_dependencies(evbatch_fuzz evbatch_fuzz_seeds)
