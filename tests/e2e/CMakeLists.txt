# End-to-end suites: the evbatch binary run on real meshes (zoo from libcgal-demo, SMAL_r from
# EVBATCH_SHARED_DIR). Tests skip with a message when the data is absent.
if(NOT EVBATCH_BUILD_PIPELINE)
  message(FATAL_ERROR "tests/e2e runs the evbatch binary: configure with EVBATCH_BUILD_PIPELINE=ON "
                      "or leave e2e out of EVBATCH_TEST_SUITES")
endif()

find_package(nlohmann_json 3.2 REQUIRED)
find_package(SQLite3 REQUIRED)  # the tests read results.sqlite back

evbatch_add_test(e2e_test
  SOURCES e2e_support.cpp cli_test.cpp skeleton_test.cpp run_test.cpp shard_test.cpp hostile_test.cpp
  LIBS nlohmann_json::nlohmann_json SQLite::SQLite3
  LABEL e2e)
target_compile_definitions(e2e_test PRIVATE EVBATCH_BINARY="$<TARGET_FILE:evbatch>")
# The tests run the binary: build it with them.
add_dependencies(e2e_test evbatch)
