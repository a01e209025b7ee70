# evbatch_eval: landmark ground truth (evbatch.landmarks.v1), the scoring protocol of
# /work/shared/datasets/smal_r/README.md and the result tables. Reads landmark files; the labelling,
# scoring and table functions are pure (no I/O, no global state).
find_package(nlohmann_json 3.2 REQUIRED)

# The report's browser files (three.js, pinned and vendored from npm by scripts/vendor-three.sh,
# and the 3D viewer), compiled in so that every report carries them.
set(EVBATCH_REPORT_ASSET_FILES
  ${CMAKE_CURRENT_SOURCE_DIR}/assets/three/three.min.js
  ${CMAKE_CURRENT_SOURCE_DIR}/assets/three/OrbitControls.js
  ${CMAKE_CURRENT_SOURCE_DIR}/assets/three/LICENSE
  ${CMAKE_CURRENT_SOURCE_DIR}/assets/viewer3d.js)
set(EVBATCH_REPORT_ASSET_PATHS
  assets/three/three.min.js assets/three/OrbitControls.js assets/three/LICENSE assets/viewer3d.js)
foreach(asset IN LISTS EVBATCH_REPORT_ASSET_FILES)
  if(NOT EXISTS ${asset})
    message(FATAL_ERROR "report asset missing: ${asset} (scripts/vendor-three.sh restores three.js)")
  endif()
endforeach()
add_custom_command(
  OUTPUT ${CMAKE_CURRENT_BINARY_DIR}/report_assets.cpp
  COMMAND ${CMAKE_COMMAND} -DOUTPUT=${CMAKE_CURRENT_BINARY_DIR}/report_assets.cpp
          "-DFILES=${EVBATCH_REPORT_ASSET_FILES}" "-DPATHS=${EVBATCH_REPORT_ASSET_PATHS}"
          -P ${CMAKE_CURRENT_SOURCE_DIR}/embed_assets.cmake
  DEPENDS ${EVBATCH_REPORT_ASSET_FILES} ${CMAKE_CURRENT_SOURCE_DIR}/embed_assets.cmake
  COMMENT "Embedding the report's browser assets"
  VERBATIM)

add_library(evbatch_eval STATIC
  ${CMAKE_CURRENT_BINARY_DIR}/report_assets.cpp
  src/json_parse.cpp
  src/method.cpp
  src/run_files.cpp
  src/landmarks.cpp
  src/label_feature_nodes.cpp
  src/score_pair.cpp
  src/text_format.cpp
  src/tables.cpp
  src/render_report.cpp
  src/report_heatmap.cpp
  src/report_pair_page.cpp
  src/report_svg.cpp
  src/tagging.cpp
  src/tag_leave_one_out.cpp
)
add_library(evbatch::eval ALIAS evbatch_eval)
target_include_directories(evbatch_eval PUBLIC
  $<BUILD_INTERFACE:${CMAKE_CURRENT_SOURCE_DIR}/include>
  PRIVATE ${CMAKE_CURRENT_SOURCE_DIR}/src)
target_link_libraries(evbatch_eval PUBLIC evbatch::core Eigen3::Eigen nlohmann_json::nlohmann_json)
target_compile_features(evbatch_eval PUBLIC cxx_std_17)
