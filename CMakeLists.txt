# fasp — friction-aware speed planning (see README.md, ../shared/ARCHITECTURE.md).
cmake_minimum_required(VERSION 3.25)
project(fasp VERSION 0.1.0 LANGUAGES CXX)

set(CMAKE_CXX_STANDARD 20)
set(CMAKE_CXX_STANDARD_REQUIRED ON)
set(CMAKE_CXX_EXTENSIONS OFF)
set(CMAKE_EXPORT_COMPILE_COMMANDS ON)
if(NOT CMAKE_BUILD_TYPE AND NOT CMAKE_CONFIGURATION_TYPES)
  set(CMAKE_BUILD_TYPE Release CACHE STRING "Build type" FORCE)
endif()
add_compile_options(-Wall -Wextra -Wpedantic)

find_package(Eigen3 3.3 REQUIRED NO_MODULE)
find_package(PkgConfig REQUIRED)
pkg_check_modules(IPOPT REQUIRED IMPORTED_TARGET ipopt)
pkg_check_modules(IMGUI REQUIRED IMPORTED_TARGET imgui stb)
pkg_check_modules(OSMESA REQUIRED IMPORTED_TARGET osmesa)
find_package(tomlplusplus REQUIRED)
find_package(nlohmann_json 3 REQUIRED)
find_package(CLI11 REQUIRED)
find_package(Catch2 2 REQUIRED)
find_package(benchmark REQUIRED)
find_package(ZLIB REQUIRED)
find_package(Threads REQUIRED)

# Version and git commit, recorded in `fasp --version` and in report provenance.
execute_process(COMMAND git rev-parse --short=12 HEAD
  WORKING_DIRECTORY ${PROJECT_SOURCE_DIR}
  OUTPUT_VARIABLE FASP_GIT_COMMIT OUTPUT_STRIP_TRAILING_WHITESPACE ERROR_QUIET)
if(NOT FASP_GIT_COMMIT)
  set(FASP_GIT_COMMIT "unknown")
endif()

# fasp_module(<name> [DEPS ...]): a static library fasp_<name> from every .cpp in
# the calling folder; headers are included from the repository root.
function(fasp_module name)
  cmake_parse_arguments(ARG "" "" "DEPS;PRIVATE_DEPS" ${ARGN})
  file(GLOB srcs CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/*.cpp)
  if(srcs)
    add_library(fasp_${name} STATIC ${srcs})
    target_include_directories(fasp_${name} PUBLIC ${PROJECT_SOURCE_DIR})
    target_link_libraries(fasp_${name} PUBLIC ${ARG_DEPS} PRIVATE ${ARG_PRIVATE_DEPS})
  else()
    # A module with headers only (so far).
    add_library(fasp_${name} INTERFACE)
    target_include_directories(fasp_${name} INTERFACE ${PROJECT_SOURCE_DIR})
    target_link_libraries(fasp_${name} INTERFACE ${ARG_DEPS})
  endif()
endfunction()

enable_testing()
include(Catch)

add_subdirectory(results)
add_subdirectory(gp)
add_subdirectory(controller)
add_subdirectory(sim)
add_subdirectory(scene)
add_subdirectory(render)
add_subdirectory(reports)
add_subdirectory(app)
add_subdirectory(tests)
add_subdirectory(bench)
