evbatch_add_test(evbatch_eval_tests
  SOURCES
    json_parse_test.cpp
    landmarks_test.cpp
    label_feature_nodes_test.cpp
    score_pair_test.cpp
    tables_test.cpp
    tagging_test.cpp
    run_files_test.cpp
  LIBS evbatch::eval evbatch::core evbatch::testing
  LABEL fast)
