# fasp_test_support: code shared by tests and benchmarks that is not production code
# (closed-loop MPC problem sequences for comparing backends).
add_library(fasp_test_support STATIC problem_sequences.cpp)
target_include_directories(fasp_test_support PUBLIC ${PROJECT_SOURCE_DIR})
target_link_libraries(fasp_test_support PUBLIC fasp_controller fasp_gp)
