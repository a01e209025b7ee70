# evbatch_mesh: mesh I/O, checking, repair (alpha wrap) and MCF skeleton extraction.
# The only module that includes CGAL; its public headers expose no CGAL types.
find_package(CGAL 5.5 REQUIRED)
include(CGAL_Eigen3_support)  # CGAL's MCF solves its sparse systems with Eigen

add_library(evbatch_mesh STATIC
  src/read_mesh.cpp
  src/canonical_order.cpp
  src/check_mesh.cpp
  src/repair_mesh.cpp
  src/remesh_mesh.cpp
  src/decimate_mesh.cpp
  src/extract_skeleton.cpp)
add_library(evbatch::mesh ALIAS evbatch_mesh)
target_include_directories(evbatch_mesh PUBLIC
  $<BUILD_INTERFACE:${CMAKE_CURRENT_SOURCE_DIR}/include>)
target_link_libraries(evbatch_mesh PUBLIC evbatch::core Eigen3::Eigen PRIVATE CGAL::CGAL)
if(TARGET CGAL::Eigen3_support)
  target_link_libraries(evbatch_mesh PRIVATE CGAL::Eigen3_support)
endif()
target_compile_features(evbatch_mesh PUBLIC cxx_std_17)
if(NOT TARGET CGAL::Eigen3_support)
  target_compile_definitions(evbatch_mesh PRIVATE CGAL_EIGEN3_ENABLED)
endif()
# CGAL's own checks change what CGAL does: in a Debug build they force exact evaluations and
# throw where a Release build carries on (the experimental self-intersection removal has a
# reachable assertion), so the library builds CGAL without them in every build type, for the
# same skeleton bytes from any build.
target_compile_definitions(evbatch_mesh PRIVATE CGAL_NDEBUG)

# Measurement driver behind the table in docs/skeletons.md (usage there).
find_package(nlohmann_json 3 REQUIRED)
add_executable(evbatch_skeleton_table tools/skeleton_table.cpp)
target_link_libraries(evbatch_skeleton_table PRIVATE evbatch::mesh evbatch::core
  nlohmann_json::nlohmann_json)
target_compile_features(evbatch_skeleton_table PRIVATE cxx_std_17)

# Seeded mesh variants for the robustness benchmark (scripts/robustness, docs/robustness.md).
add_executable(evbatch_mesh_variant tools/mesh_variant.cpp)
target_link_libraries(evbatch_mesh_variant PRIVATE evbatch::mesh CGAL::CGAL
  nlohmann_json::nlohmann_json)
if(TARGET CGAL::Eigen3_support)
  target_link_libraries(evbatch_mesh_variant PRIVATE CGAL::Eigen3_support)
endif()
target_compile_features(evbatch_mesh_variant PRIVATE cxx_std_17)
