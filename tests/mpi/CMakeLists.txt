# End-to-end tests of `fasp` under mpirun, CTest label `mpi`. Registered only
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

# fasp_mpi_shadowed_rank: dist/ in a program whose first dependency, ahead of the MPI
# library, is Debian's sequential MUMPS (named by ipopt.pc; see the top-level
# CMakeLists.txt), so that MUMPS's MPI_Comm_rank stand-in is the one it calls: dist::Init
# must end the job.
foreach(lib IN LISTS IPOPT_LINK_LIBRARIES)
  if(lib MATCHES "/libdmumps_seq[^/]*\\.so$")
    set(fasp_mumps_seq ${lib})
  endif()
endforeach()
if(fasp_mumps_seq)
  add_executable(fasp_mpi_shadowed_rank shadowed_rank_main.cpp)
  target_link_libraries(fasp_mpi_shadowed_rank PRIVATE fasp_dist)
  fasp_target_defaults(fasp_mpi_shadowed_rank)
  target_link_options(fasp_mpi_shadowed_rank PRIVATE LINKER:--push-state,--no-as-needed ${fasp_mumps_seq}
                      LINKER:--pop-state)
  target_compile_definitions(fasp_mpi_tests PRIVATE FASP_SHADOWED_RANK_BINARY="$<TARGET_FILE:fasp_mpi_shadowed_rank>")
  add_dependencies(fasp_mpi_tests fasp_mpi_shadowed_rank)
endif()
catch_discover_tests(fasp_mpi_tests TEST_PREFIX "mpi: " PROPERTIES LABELS mpi TIMEOUT 300)
