# Pipeline I/O suites: content hashes, the skeleton cache, skeleton serialisation.
if(NOT TARGET evbatch_pipeline_io)
  include(${PROJECT_SOURCE_DIR}/pipeline/cache.cmake)
endif()

evbatch_add_test(pipeline_content_hash_test
  SOURCES content_hash_test.cpp
  LIBS evbatch::pipeline_io PkgConfig::XXHASH
  LABEL fast)
evbatch_add_test(pipeline_skeleton_cache_test
  SOURCES skeleton_cache_test.cpp
  LIBS evbatch::pipeline_io evbatch::testing
  LABEL fast)
evbatch_add_test(pipeline_skeleton_io_test
  SOURCES skeleton_io_test.cpp
  LIBS evbatch::pipeline_io
  LABEL fast)

# Config loading and the options JSON binding (need the full pipeline library).
if(EVBATCH_BUILD_PIPELINE)
  evbatch_add_test(pipeline_config_test
    SOURCES config_test.cpp
    LIBS evbatch::pipeline evbatch::testing
    LABEL fast)
  evbatch_add_test(pipeline_collection_stage_test
    SOURCES collection_stage_test.cpp
    LIBS evbatch::pipeline
    LABEL fast)
  evbatch_add_test(pipeline_options_json_test
    SOURCES options_json_test.cpp
    LIBS evbatch::pipeline
    LABEL fast)
endif()
if(EVBATCH_BUILD_PIPELINE)
  find_package(SQLite3 REQUIRED)  # the test reads results.sqlite back
  evbatch_add_test(pipeline_results_db_test
    SOURCES results_db_test.cpp
    LIBS evbatch::pipeline evbatch::testing SQLite::SQLite3
    LABEL fast)
endif()
