# End-to-end tests of the `fasp` executable (exit codes, messages, JSON output).
file(GLOB test_srcs CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/*_test.cpp)
add_executable(fasp_app_tests ${test_srcs})
target_link_libraries(fasp_app_tests PRIVATE fasp_catch_main fasp_all_modules nlohmann_json::nlohmann_json)
target_compile_definitions(fasp_app_tests PRIVATE
  FASP_SOURCE_DIR="${PROJECT_SOURCE_DIR}" FASP_BINARY="$<TARGET_FILE:fasp>"
  FASP_BUILT_WITH_MPI=$<BOOL:${FASP_MPI_FOUND}>)
add_dependencies(fasp_app_tests fasp)
fasp_test_defaults(fasp_app_tests)
fasp_unity_build(fasp_app_tests)
fasp_include_root(fasp_app_tests PRIVATE tests ${PROJECT_SOURCE_DIR}/tests)
catch_discover_tests(fasp_app_tests TEST_PREFIX "app: " PROPERTIES LABELS app)

# The installed fasp (cmake --install into a temporary prefix) runs the reduced paper without
# the source tree.
# A sanitizer build names its source files in the binary (for its reports): the install test
# then checks only that no asset path is baked in.
string(FIND "${CMAKE_CXX_FLAGS}" "-fsanitize" fasp_sanitized_at)
if(fasp_sanitized_at EQUAL -1)
  set(fasp_sanitized OFF)
else()
  set(fasp_sanitized ON)
endif()
add_test(NAME "app: installed fasp runs fasp paper (3 runs, no frames) without the source tree"
  COMMAND ${CMAKE_COMMAND} -DBUILD_DIR=${PROJECT_BINARY_DIR} -DSANITIZED=${fasp_sanitized}
    -DPREFIX=${CMAKE_CURRENT_BINARY_DIR}/install_test_prefix -DSOURCE_DIR=${PROJECT_SOURCE_DIR}
    -P ${CMAKE_CURRENT_SOURCE_DIR}/install_test.cmake)
set_tests_properties("app: installed fasp runs fasp paper (3 runs, no frames) without the source tree"
  PROPERTIES LABELS "app;install" TIMEOUT 600)
