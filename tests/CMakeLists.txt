# One Catch2 executable per module: tests/<module>/*_test.cpp -> fasp_<module>_tests,
# linked against fasp_<module>. A module folder with its own CMakeLists.txt (for
# extra labels or fixtures) is added as a subdirectory instead.
add_library(fasp_catch_main STATIC catch_main.cpp)
target_link_libraries(fasp_catch_main PUBLIC Catch2::Catch2)
# Test support shared with bench/ (tests/support/CMakeLists.txt); every test links its files.
add_subdirectory(support)
target_link_libraries(fasp_catch_main PUBLIC fasp_test_files)
fasp_test_defaults(fasp_catch_main)

foreach(module results gp controller sim scene render reports app mpi)
  if(EXISTS ${CMAKE_CURRENT_SOURCE_DIR}/${module}/CMakeLists.txt)
    add_subdirectory(${module})
  else()
    file(GLOB test_srcs CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/${module}/*_test.cpp)
    if(test_srcs)
      add_executable(fasp_${module}_tests ${test_srcs})
      target_link_libraries(fasp_${module}_tests PRIVATE fasp_catch_main)
      fasp_test_defaults(fasp_${module}_tests)
      # Batched compiles where the files' local names are distinct (the gp, controller and
      # sim tests still share some).
      if(NOT module MATCHES "^(gp|controller|sim)$")
        fasp_unity_build(fasp_${module}_tests)
      endif()
      # Shared test helpers are included as "tests/<module>/x.h".
      fasp_include_root(fasp_${module}_tests PRIVATE tests ${CMAKE_CURRENT_SOURCE_DIR})
      if(TARGET fasp_${module})
        target_link_libraries(fasp_${module}_tests PRIVATE fasp_${module})
      endif()
      target_compile_definitions(fasp_${module}_tests PRIVATE
        FASP_SOURCE_DIR="${PROJECT_SOURCE_DIR}")
      catch_discover_tests(fasp_${module}_tests TEST_PREFIX "${module}: "
        PROPERTIES LABELS ${module})
    endif()
  endif()
endforeach()
target_link_libraries(fasp_controller_tests PRIVATE fasp_test_support)
# The sim tests replay the fuzzer's regression inputs through its target function.
if(TARGET fasp_sim_tests)
  fasp_include_root(fasp_sim_tests PRIVATE fuzz ${PROJECT_SOURCE_DIR}/fuzz)
endif()

# The sources are as clang-format (Debian 12: clang-format 14) leaves them with .clang-format.
find_program(FASP_CLANG_FORMAT NAMES clang-format-14 clang-format)
if(FASP_CLANG_FORMAT)
  add_test(NAME "format: every .h and .cpp is as clang-format leaves it"
    COMMAND sh -c "find gp controller sim scene render reports results dist app bench tests fuzz \\( -name '*.h' -o -name '*.cpp' \\) -not -path 'fuzz/regressions/*' | sort | xargs '${FASP_CLANG_FORMAT}' --dry-run -Werror"
    WORKING_DIRECTORY ${PROJECT_SOURCE_DIR})
  set_tests_properties("format: every .h and .cpp is as clang-format leaves it" PROPERTIES LABELS format)
endif()
