evbatch_add_test(evbatch_core_tests
  SOURCES skeleton_graph_test.cpp skeleton_descriptors_test.cpp mds_embedding_test.cpp
          pruning_tests_test.cpp electors_search_test.cpp voting_test.cpp
          assignment_baseline_test.cpp refine_siblings_test.cpp
          collection_consistency_test.cpp simplify_skeleton_test.cpp consensus_skeleton_test.cpp
          compatible_skeletons_test.cpp terminal_chirality_test.cpp
          resolve_mirror_flips_test.cpp
  LIBS evbatch::core evbatch::testing
  LABEL fast)
