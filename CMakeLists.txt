# fasp — friction-aware speed planning (see README.md, ../shared/ARCHITECTURE.md).
cmake_minimum_required(VERSION 3.25)
project(fasp VERSION 0.1.0 LANGUAGES CXX)

set(CMAKE_EXPORT_COMPILE_COMMANDS ON)
if(NOT CMAKE_BUILD_TYPE AND NOT CMAKE_CONFIGURATION_TYPES)
  set(CMAKE_BUILD_TYPE Release CACHE STRING "Build type" FORCE)
endif()
include(GNUInstallDirs)

find_package(Eigen3 3.3 REQUIRED NO_MODULE)
find_package(PkgConfig REQUIRED)
pkg_check_modules(IPOPT REQUIRED IMPORTED_TARGET ipopt)
# A shared libipopt is linked alone: it records its own dependencies (DT_NEEDED), which
# ipopt.pc also lists for static linking. One of them, Debian's sequential MUMPS
# (libdmumps_seq), exports stand-in C functions MPI_Init, MPI_Comm_rank, MPI_Finalize and
# MPI_Wtime. Named on the link line ahead of libmpi (fasp_controller comes before fasp_dist)
# they take precedence over Open MPI's wherever every library on the line becomes a
# dependency in command-line order, as under -fsanitize (Debian's GCC then drops
# --as-needed): every rank would be rank 0 and MPI_Finalize would do nothing. Loaded as
# libipopt's dependency, MUMPS comes after libmpi in the symbol search order.
list(GET IPOPT_LINK_LIBRARIES 0 fasp_ipopt_library)
if(fasp_ipopt_library MATCHES "/libipopt\\.so$")
  set_property(TARGET PkgConfig::IPOPT PROPERTY INTERFACE_LINK_LIBRARIES "${fasp_ipopt_library}")
endif()
pkg_check_modules(IMGUI REQUIRED IMPORTED_TARGET imgui stb)
pkg_check_modules(OSMESA REQUIRED IMPORTED_TARGET osmesa)
find_package(tomlplusplus REQUIRED)
find_package(nlohmann_json 3 REQUIRED)
find_package(CLI11 REQUIRED)
# OpenDRIVE road files ([road] opendrive, sim/scenario/opendrive.cpp).
find_package(pugixml REQUIRED)
# The tests and the benchmarks are built by default when their packages are found (Catch2;
# Google Benchmark and zlib), and then required when asked for explicitly. `make run` builds
# neither (so it needs neither Catch2 nor Google Benchmark); `make test` both.
find_package(Catch2 2 QUIET)
find_package(benchmark QUIET)
find_package(ZLIB QUIET)
if(Catch2_FOUND)
  set(fasp_tests_default ON)
else()
  set(fasp_tests_default OFF)
endif()
if(benchmark_FOUND AND ZLIB_FOUND)
  set(fasp_benchmarks_default ON)
else()
  set(fasp_benchmarks_default OFF)
endif()
option(FASP_BUILD_TESTS "Build the test suite (needs Catch2)" ${fasp_tests_default})
option(FASP_BUILD_BENCHMARKS "Build the benchmarks (needs Google Benchmark and zlib)" ${fasp_benchmarks_default})
if(FASP_BUILD_TESTS)
  find_package(Catch2 2 REQUIRED)
endif()
if(FASP_BUILD_BENCHMARKS)
  find_package(benchmark REQUIRED)
  find_package(ZLIB REQUIRED)
endif()
message(STATUS "fasp: tests ${FASP_BUILD_TESTS}, benchmarks ${FASP_BUILD_BENCHMARKS}")
find_package(Threads REQUIRED)
# A fresh build compiles the files of the largest targets (the app, sim, results, reports,
# render, scene) in batches of 10 per translation unit: their headers (CLI11, nlohmann/json,
# toml++) are parsed and their templates instantiated once per batch instead of once per file,
# about a third of the fresh build's compiler time. Results do not depend on it (no fast-math,
# no FP contraction in ISO C++20). OFF compiles file by file (quicker edit-compile cycles).
option(FASP_UNITY_BUILD "Compile the large targets in batches of files (faster fresh builds)" ON)

# fasp_target_defaults(<target>): what every fasp target compiles with — C++20 without
# GNU extensions and the warning set. Per target (issue 14 §7), not global, so that a parent
# project (fuzz/) or a consumer of an installed module keeps its own settings.
function(fasp_target_defaults tgt)
  get_target_property(type ${tgt} TYPE)
  if(type STREQUAL "INTERFACE_LIBRARY")
    target_compile_features(${tgt} INTERFACE cxx_std_20)
  else()
    target_compile_features(${tgt} PUBLIC cxx_std_20)
    set_target_properties(${tgt} PROPERTIES CXX_EXTENSIONS OFF)
    target_compile_options(${tgt} PRIVATE -Wall -Wextra -Wpedantic)
  endif()
endfunction()

# fasp_test_defaults(<target>): a test executable (or the Catch2 runner). Test code is
# compiled at -O1 in Release: the code under test is the module libraries, built at -O3, while
# the test files are Catch2 expansions whose -O3 compile cost dominated the build (the runner
# alone took 49 s of CPU at -O3); see DEVELOPERS.md "Build time".
function(fasp_test_defaults tgt)
  fasp_target_defaults(${tgt})
  target_compile_options(${tgt} PRIVATE $<$<CONFIG:Release>:-O1>)
endfunction()

# fasp_unity_build(<target>): batches of 10 files per translation unit when FASP_UNITY_BUILD is on.
# File-local names (anonymous namespaces) must then differ between the files of the target.
function(fasp_unity_build tgt)
  if(FASP_UNITY_BUILD)
    set_target_properties(${tgt} PROPERTIES UNITY_BUILD ON UNITY_BUILD_BATCH_SIZE 10)
  endif()
endfunction()

# fasp_build_tree_link(<target> <link>): a symbolic link <link> -> <target> in the build tree
# (its folder created), made once at configure time.
function(fasp_build_tree_link target link)
  if(NOT EXISTS ${link})
    get_filename_component(parent ${link} DIRECTORY)
    file(MAKE_DIRECTORY ${parent})
    file(CREATE_LINK ${target} ${link} SYMBOLIC)
  endif()
endfunction()

# fasp_include_root(<target> <scope> <name> <dir>): makes `#include "<name>/x.h"` resolve to
# <dir>/x.h for <target> and — with scope PUBLIC/INTERFACE — for whatever links it, and
# nothing else: a per-module include root <build>/include/<name>/<name> -> <dir> (a symlink),
# so a module sees exactly the headers of the modules it depends on, never the repository
# root.
function(fasp_include_root tgt scope name dir)
  set(root ${PROJECT_BINARY_DIR}/include/${name})
  fasp_build_tree_link(${dir} ${root}/${name})
  target_include_directories(${tgt} ${scope} $<BUILD_INTERFACE:${root}>)
endfunction()

# fasp_module(<name> [DEPS ...] [PRIVATE_DEPS ...]): a static library fasp_<name> from every
# .cpp in the calling folder; its headers are included as "<name>/x.h" by it and by what links
# it (fasp_include_root).
function(fasp_module name)
  cmake_parse_arguments(ARG "" "" "DEPS;PRIVATE_DEPS" ${ARGN})
  file(GLOB srcs CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/*.cpp)
  if(srcs)
    add_library(fasp_${name} STATIC ${srcs})
    fasp_include_root(fasp_${name} PUBLIC ${name} ${CMAKE_CURRENT_SOURCE_DIR})
    target_link_libraries(fasp_${name} PUBLIC ${ARG_DEPS} PRIVATE ${ARG_PRIVATE_DEPS})
  else()
    # A module with headers only (so far).
    add_library(fasp_${name} INTERFACE)
    fasp_include_root(fasp_${name} INTERFACE ${name} ${CMAKE_CURRENT_SOURCE_DIR})
    target_link_libraries(fasp_${name} INTERFACE ${ARG_DEPS})
  endif()
  fasp_target_defaults(fasp_${name})
endfunction()

# fasp_submodule(<module> <part> [DEPS ...] [PRIVATE_DEPS ...]): a static library
# fasp_<module>_<part> from the .cpp files of <module>/<part>/, its headers included as
# "<module>/<part>/x.h" by it and by what links it, and nothing else.
function(fasp_submodule module part)
  cmake_parse_arguments(ARG "" "" "DEPS;PRIVATE_DEPS" ${ARGN})
  set(tgt fasp_${module}_${part})
  file(GLOB srcs CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/${part}/*.cpp)
  add_library(${tgt} STATIC ${srcs})
  set(root ${PROJECT_BINARY_DIR}/include/${module}_${part})
  fasp_build_tree_link(${CMAKE_CURRENT_SOURCE_DIR}/${part} ${root}/${module}/${part})
  target_include_directories(${tgt} PUBLIC $<BUILD_INTERFACE:${root}>)
  target_link_libraries(${tgt} PUBLIC ${ARG_DEPS} PRIVATE ${ARG_PRIVATE_DEPS})
  fasp_target_defaults(${tgt})
  fasp_unity_build(${tgt})
endfunction()

if(FASP_BUILD_TESTS)
  enable_testing()
  include(Catch)
endif()

add_subdirectory(results)
add_subdirectory(dist)
add_subdirectory(gp)
add_subdirectory(controller)
add_subdirectory(sim)
add_subdirectory(scene)
add_subdirectory(render)
add_subdirectory(reports)
add_subdirectory(app)
if(FASP_BUILD_TESTS)
  add_subdirectory(tests)
elseif(FASP_BUILD_BENCHMARKS)
  add_subdirectory(tests/support)  # the benchmarks' share of the test support
endif()
if(FASP_BUILD_BENCHMARKS)
  add_subdirectory(bench)
endif()

# Known false positives of GCC 12 on libstdc++ code inlined into ours, silenced only in the
# files where they occur and only for GCC 12, so that a real warning stands out:
#   -Wrestrict on `"literal" + std::string` (the memcpy in char_traits.h; GCC PR 105651,
#   fixed in GCC 13);
#   -Wstringop-overflow on std::vector<std::uint8_t>::insert at the end of a reserved vector
#   (the memmove in stl_algobase.h; GCC PR 106199).
if(CMAKE_CXX_COMPILER_ID STREQUAL "GNU" AND CMAKE_CXX_COMPILER_VERSION VERSION_GREATER_EQUAL 12
   AND CMAKE_CXX_COMPILER_VERSION VERSION_LESS 13)
  set_source_files_properties(results/atomic_file.cpp DIRECTORY results PROPERTIES COMPILE_OPTIONS -Wno-restrict)
  set_source_files_properties(sim/scenario/options_schema.cpp DIRECTORY sim PROPERTIES COMPILE_OPTIONS -Wno-restrict)
  set_source_files_properties(reports/reduced_run.cpp DIRECTORY reports PROPERTIES COMPILE_OPTIONS -Wno-restrict)
  if(FASP_BUILD_TESTS)
    set_source_files_properties(tests/mpi/mpi_cli_test.cpp DIRECTORY tests/mpi PROPERTIES COMPILE_OPTIONS -Wno-restrict)
  endif()
  set_source_files_properties(render/image.cpp DIRECTORY render PROPERTIES COMPILE_OPTIONS -Wno-stringop-overflow)
endif()
