# Code shared by tests and benchmarks that is not production code, included as
# "tests/support/x.h":
#   fasp_test_files     temporary folders and file reading (files.h); with the header-only
#                       CLI harness (cli_harness.h) and the small scenario texts
#                       (scenario_texts.h). Linked by every test (through fasp_catch_main).
#   fasp_test_support   closed-loop MPC problem sequences for comparing backends.
add_library(fasp_test_files STATIC files.cpp)
fasp_target_defaults(fasp_test_files)
fasp_include_root(fasp_test_files PUBLIC tests ${PROJECT_SOURCE_DIR}/tests)

add_library(fasp_test_support STATIC problem_sequences.cpp)
fasp_target_defaults(fasp_test_support)
fasp_include_root(fasp_test_support PUBLIC tests ${PROJECT_SOURCE_DIR}/tests)
target_link_libraries(fasp_test_support PUBLIC fasp_controller fasp_gp fasp_test_files)
