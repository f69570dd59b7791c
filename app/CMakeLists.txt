# The `fasp` command line: one file per subcommand, it only wires modules together.
file(GLOB app_srcs CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/*.cpp)

# Version and git commit, read at build time (cmake/build_info.cmake): a new commit rewrites
# one generated file, so it recompiles that file and relinks fasp, nothing else.
set(build_info_cpp ${CMAKE_CURRENT_BINARY_DIR}/build_info.cpp)
add_custom_target(fasp_build_info_gen
  COMMAND ${CMAKE_COMMAND} -DSOURCE_DIR=${PROJECT_SOURCE_DIR} -DVERSION=${PROJECT_VERSION}
    -DOUT=${build_info_cpp} -P ${PROJECT_SOURCE_DIR}/cmake/build_info.cmake
  BYPRODUCTS ${build_info_cpp}
  COMMENT "Reading the git commit"
  VERBATIM)
add_library(fasp_build_info STATIC ${build_info_cpp})
add_dependencies(fasp_build_info fasp_build_info_gen)
fasp_target_defaults(fasp_build_info)

add_executable(fasp ${app_srcs})
fasp_target_defaults(fasp)
fasp_include_root(fasp PRIVATE app ${CMAKE_CURRENT_SOURCE_DIR})
fasp_include_root(fasp_build_info PRIVATE app ${CMAKE_CURRENT_SOURCE_DIR})
target_link_libraries(fasp PRIVATE fasp_all_modules fasp_build_info CLI11::CLI11)
# CLI11 2.1 (Debian 12) is header-only and costs seconds of compiler time per subcommand file
# at -O3; one precompiled header shortens the fresh build of `make run`
# (docs/build_and_speed_notes.md).
target_precompile_headers(fasp PRIVATE <CLI/CLI.hpp>)
fasp_unity_build(fasp)

# Everything, for the app, benchmarks and end-to-end tests.
add_library(fasp_all_modules INTERFACE)
target_link_libraries(fasp_all_modules INTERFACE fasp_reports fasp_render fasp_scene fasp_sim fasp_controller fasp_gp fasp_dist fasp_results)

# The build tree mirrors the installed layout for run-time data: build/app/fasp finds
# build/share/fasp/assets (a link to the source tree's assets), as an installed bin/fasp finds
# share/fasp/assets (app/assets_dir.h).
fasp_build_tree_link(${PROJECT_SOURCE_DIR}/assets ${PROJECT_BINARY_DIR}/${CMAKE_INSTALL_DATADIR}/fasp/assets)

# `cmake --install build [--prefix P]`: P/bin/fasp and P/share/fasp/assets (scenario files,
# the calibration suite, the paper's reference tables). The report's stylesheet and script
# are compiled in; fonts come from the Debian package fonts-dejavu-core.
install(TARGETS fasp RUNTIME DESTINATION ${CMAKE_INSTALL_BINDIR})
install(DIRECTORY ${PROJECT_SOURCE_DIR}/assets/ DESTINATION ${CMAKE_INSTALL_DATADIR}/fasp/assets)
