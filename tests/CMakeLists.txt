find_package(GTest REQUIRED)
include(GoogleTest)

# Real data used by the end-to-end suites; tests skip with a message when it is absent.
get_filename_component(EVBATCH_SHARED_DIR "${PROJECT_SOURCE_DIR}/../shared" ABSOLUTE)

# evbatch_add_test(NAME sources... LIBS libs...)
function(evbatch_add_test name)
  cmake_parse_arguments(ARG "" "" "SOURCES;LIBS" ${ARGN})
  add_executable(${name} ${ARG_SOURCES})
  target_link_libraries(${name} PRIVATE ${ARG_LIBS} GTest::gtest GTest::gtest_main)
  target_compile_features(${name} PRIVATE cxx_std_20)
  target_compile_definitions(${name} PRIVATE
    EVBATCH_SHARED_DIR="${EVBATCH_SHARED_DIR}"
    EVBATCH_SOURCE_DIR="${PROJECT_SOURCE_DIR}"
    EVBATCH_TEST_DATA_DIR="${CMAKE_CURRENT_SOURCE_DIR}/data")
  gtest_discover_tests(${name} DISCOVERY_TIMEOUT 60 PROPERTIES TIMEOUT 900)
endfunction()

add_subdirectory(support)
set(EVBATCH_TEST_SUITES "core;mesh;eval;pipeline;e2e;report;tagging" CACHE STRING "Test suites to build")
foreach(suite IN LISTS EVBATCH_TEST_SUITES)
  if(EXISTS "${CMAKE_CURRENT_SOURCE_DIR}/${suite}/CMakeLists.txt")
    add_subdirectory(${suite})
  endif()
endforeach()
