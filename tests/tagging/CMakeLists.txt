# Tagging shape components and compatible skeletons (paper §7). The sources live next to their
# modules' other tests; each is its own executable.
evbatch_add_test(evbatch_compatible_skeletons_tests
  SOURCES ../core/compatible_skeletons_test.cpp
  LIBS evbatch::core evbatch::testing)
evbatch_add_test(evbatch_tagging_tests
  SOURCES ../eval/tagging_test.cpp
  LIBS evbatch::eval evbatch::core evbatch::testing)
