# Process-level parallelism (issue 16): MPI when it is found, otherwise one process. The
# same fasp binary runs alone or under mpirun; only this library includes <mpi.h>.
find_package(MPI COMPONENTS C)
fasp_module(dist)
if(MPI_C_FOUND)
  target_link_libraries(fasp_dist PRIVATE MPI::MPI_C)
  target_compile_definitions(fasp_dist PRIVATE FASP_WITH_MPI=1)
  set(FASP_MPI_FOUND ON CACHE INTERNAL "fasp was built with MPI")
  message(STATUS "fasp: MPI found (${MPI_C_LIBRARIES}): mpirun -n R fasp mc|calibrate|paper distributes runs")
else()
  set(FASP_MPI_FOUND OFF CACHE INTERNAL "fasp was built with MPI")
  message(STATUS "fasp: MPI not found: one process (install libopenmpi-dev for mpirun support)")
endif()
