# fasp_test_support: code shared by tests and benchmarks that is not production code
# (closed-loop MPC problem sequences for comparing backends).
add_library(fasp_test_support STATIC problem_sequences.cpp)
fasp_target_defaults(fasp_test_support)
# Included as "tests/support/x.h".
fasp_include_root(fasp_test_support PUBLIC tests ${PROJECT_SOURCE_DIR}/tests)
target_link_libraries(fasp_test_support PUBLIC fasp_controller fasp_gp)
