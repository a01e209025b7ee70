# Mesh module suites (CGAL-backed): reading, checking, repair, remeshing and MCF extraction.
# The extraction tests that run MCF on many meshes (tens of seconds) are labelled e2e.
evbatch_add_test(evbatch_mesh_test
  SOURCES read_mesh_test.cpp check_mesh_test.cpp extract_skeleton_test.cpp repair_mesh_test.cpp
    canonical_order_test.cpp
  LIBS evbatch::mesh evbatch::core
  LABEL fast
  E2E ExtractSkeleton.DeterministicAcrossHeapLayouts
      ExtractSkeleton.BrokenMeshesAreRepairedAndSkeletonised
      ExtractSkeleton.TheOrderOfTheFileChangesNothing)
