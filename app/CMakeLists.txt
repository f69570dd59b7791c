# The `fasp` command line: one file per subcommand, it only wires modules together.
file(GLOB app_srcs CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/*.cpp)
add_executable(fasp ${app_srcs})
target_include_directories(fasp PRIVATE ${PROJECT_SOURCE_DIR})
target_compile_definitions(fasp PRIVATE FASP_VERSION="${PROJECT_VERSION}"
  FASP_GIT_COMMIT="${FASP_GIT_COMMIT}" FASP_SOURCE_DIR="${PROJECT_SOURCE_DIR}")
target_link_libraries(fasp PRIVATE fasp_all_modules CLI11::CLI11)
# CLI11 2.1 (Debian 12) is header-only and costs ~9 s of compiler time per subcommand file at
# -O3; one precompiled header shortens the fresh build of `make run` (issue 15 §4).
target_precompile_headers(fasp PRIVATE <CLI/CLI.hpp>)

# Everything, for the app, benchmarks and end-to-end tests.
add_library(fasp_all_modules INTERFACE)
target_link_libraries(fasp_all_modules INTERFACE fasp_reports fasp_render fasp_scene fasp_sim fasp_controller fasp_gp fasp_results)
