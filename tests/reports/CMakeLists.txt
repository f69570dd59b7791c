# Report tests. Own CMakeLists (replacing the default glob) to add the CTest label
# `browser` to the headless-Chromium test and to build the shared fixture writer.
file(GLOB report_test_srcs CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/*_test.cpp)
add_executable(fasp_reports_tests ${report_test_srcs} ${CMAKE_CURRENT_SOURCE_DIR}/report_fixture.cpp)
target_link_libraries(fasp_reports_tests PRIVATE fasp_catch_main fasp_reports)
target_include_directories(fasp_reports_tests PRIVATE ${CMAKE_CURRENT_SOURCE_DIR})
fasp_test_defaults(fasp_reports_tests)
fasp_unity_build(fasp_reports_tests)
target_compile_definitions(fasp_reports_tests PRIVATE FASP_SOURCE_DIR="${PROJECT_SOURCE_DIR}"
  FASP_REPORTS_TEST_OUTPUT_DIR="${CMAKE_CURRENT_BINARY_DIR}")
catch_discover_tests(fasp_reports_tests TEST_SPEC "~[browser]" TEST_PREFIX "reports: "
  PROPERTIES LABELS reports)
# The browser test gets two labels (reports and browser). catch_discover_tests flattens a
# list-valued PROPERTIES argument, so the labels are set by a script CTest runs after the
# discovered tests are defined.
catch_discover_tests(fasp_reports_tests TEST_SPEC "[browser]" TEST_PREFIX "reports: "
  TEST_LIST fasp_reports_browser_tests PROPERTIES LABELS browser)
file(WRITE ${CMAKE_CURRENT_BINARY_DIR}/browser_labels.cmake
  "if(fasp_reports_browser_tests)\n"
  "  set_tests_properties(\${fasp_reports_browser_tests} PROPERTIES LABELS \"reports;browser\" TIMEOUT 240)\n"
  "endif()\n")
set_property(DIRECTORY APPEND PROPERTY TEST_INCLUDE_FILES ${CMAKE_CURRENT_BINARY_DIR}/browser_labels.cmake)
