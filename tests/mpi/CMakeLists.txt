# End-to-end tests of `fasp` under mpirun (issue 16), CTest label `mpi`. Registered only
# when fasp is built with MPI (dist/CMakeLists.txt); without it `ctest -L mpi` runs nothing.
if(NOT FASP_MPI_FOUND OR NOT MPIEXEC_EXECUTABLE)
  message(STATUS "fasp: MPI tests not registered (no MPI)")
  return()
endif()
add_executable(fasp_mpi_tests mpi_cli_test.cpp)
target_link_libraries(fasp_mpi_tests PRIVATE fasp_catch_main)
fasp_target_defaults(fasp_mpi_tests)
fasp_include_root(fasp_mpi_tests PRIVATE tests ${PROJECT_SOURCE_DIR}/tests)
target_compile_definitions(fasp_mpi_tests PRIVATE FASP_SOURCE_DIR="${PROJECT_SOURCE_DIR}"
  FASP_BINARY="$<TARGET_FILE:fasp>" MPIEXEC="${MPIEXEC_EXECUTABLE}")
add_dependencies(fasp_mpi_tests fasp)
catch_discover_tests(fasp_mpi_tests TEST_PREFIX "mpi: " PROPERTIES LABELS mpi TIMEOUT 300)
