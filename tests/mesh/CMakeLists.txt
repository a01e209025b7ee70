# Mesh module suites (CGAL-backed) and the skeleton simplification unit tests.
if(TARGET evbatch_mesh)
  evbatch_add_test(evbatch_mesh_test
    SOURCES read_mesh_test.cpp check_mesh_test.cpp extract_skeleton_test.cpp repair_mesh_test.cpp
    LIBS evbatch::mesh evbatch::core)
endif()
# simplify_skeleton is pure core code; its suite is registered here (tests/core is the lead's).
if(EXISTS "${CMAKE_CURRENT_SOURCE_DIR}/../../core/src/simplify_skeleton.cpp")
  evbatch_add_test(evbatch_simplify_skeleton_test
    SOURCES ${CMAKE_CURRENT_SOURCE_DIR}/../core/simplify_skeleton_test.cpp
    LIBS evbatch::core)
endif()
