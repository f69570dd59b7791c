# Process-level parallelism: MPI when it is found, otherwise one process. The
# same fasp binary runs alone or under mpirun; only this library includes <mpi.h>.
# The C API is called from C++ (MPI_CXX_SKIP_MPICXX: not the deprecated C++ bindings).
# -DFASP_WITH_MPI=OFF builds without MPI even where it is installed.
option(FASP_WITH_MPI "Build mpirun support when MPI is found" ON)
if(FASP_WITH_MPI)
  set(MPI_CXX_SKIP_MPICXX ON)
  find_package(MPI COMPONENTS CXX)
endif()
fasp_module(dist)
if(FASP_WITH_MPI AND MPI_CXX_FOUND)
  target_link_libraries(fasp_dist PRIVATE MPI::MPI_CXX)
  target_compile_definitions(fasp_dist PRIVATE FASP_WITH_MPI=1)
  set(FASP_MPI_FOUND ON CACHE INTERNAL "fasp was built with MPI")
  message(STATUS "fasp: MPI found (${MPI_CXX_LIBRARIES}): mpirun -n R fasp mc|calibrate|paper distributes runs")
else()
  set(FASP_MPI_FOUND OFF CACHE INTERNAL "fasp was built with MPI")
  message(STATUS "fasp: built without MPI: one process (install libopenmpi-dev for mpirun support)")
endif()
