# evbatch pipeline: file formats, cache, the TBB task graph and the CLI around the pure core.
include(${CMAKE_CURRENT_SOURCE_DIR}/cache.cmake)
find_package(TBB REQUIRED)
find_package(CLI11 REQUIRED)
find_package(SQLite3 REQUIRED)  # results.sqlite (Debian libsqlite3-dev)

add_library(evbatch_pipeline STATIC
  src/options_json.cpp
  src/config.cpp
  src/file_util.cpp
  src/run_files.cpp
  src/results_db.cpp
  src/output_dir.cpp
  src/extract_worker.cpp
  src/model_stage.cpp
  src/pair_stage.cpp
  src/collection_stage.cpp
  src/batch_run.cpp
  src/shard_plan.cpp
  src/merge_shards.cpp
  src/commands.cpp
  src/commands/command_common.cpp
  src/commands/batch.cpp
  src/commands/merge.cpp
  src/commands/collect.cpp
  src/commands/skeleton.cpp
  src/commands/match.cpp
  src/commands/tag.cpp
  src/commands/compatible.cpp)
add_library(evbatch::pipeline ALIAS evbatch_pipeline)
target_include_directories(evbatch_pipeline PUBLIC $<BUILD_INTERFACE:${CMAKE_CURRENT_SOURCE_DIR}/include>)
target_link_libraries(evbatch_pipeline
  PUBLIC evbatch::core evbatch::mesh evbatch::eval evbatch::pipeline_io nlohmann_json::nlohmann_json
  PRIVATE TBB::tbb CLI11::CLI11 SQLite::SQLite3)
target_compile_features(evbatch_pipeline PUBLIC cxx_std_20)
target_compile_definitions(evbatch_pipeline PRIVATE EVBATCH_VERSION="${PROJECT_VERSION}")

add_executable(evbatch src/main.cpp)
target_link_libraries(evbatch PRIVATE evbatch::pipeline)
target_compile_features(evbatch PRIVATE cxx_std_20)
