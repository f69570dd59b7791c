# The fuzzing build (`make fuzz`): the fasp modules and a libFuzzer target, all compiled
# with Debian clang and -fsanitize=fuzzer-no-link,address,undefined, in their own build
# folder. Configure this folder directly (not the repository root):
#   CC=clang CXX=clang++ cmake -S fuzz -B build-fuzz -DCMAKE_BUILD_TYPE=RelWithDebInfo
cmake_minimum_required(VERSION 3.25)
project(fasp_fuzz LANGUAGES CXX)
set(CMAKE_CXX_STANDARD 20)
set(CMAKE_CXX_STANDARD_REQUIRED ON)

if(NOT CMAKE_CXX_COMPILER_ID MATCHES "Clang")
  message(FATAL_ERROR "fuzz/: libFuzzer needs clang (configure with CXX=clang++)")
endif()
set(FASP_SANITIZE_FLAGS "-fsanitize=address,undefined -fno-sanitize-recover=undefined -fno-omit-frame-pointer")
set(CMAKE_CXX_FLAGS "${CMAKE_CXX_FLAGS} ${FASP_SANITIZE_FLAGS} -fsanitize=fuzzer-no-link")
set(CMAKE_EXE_LINKER_FLAGS "${CMAKE_EXE_LINKER_FLAGS} ${FASP_SANITIZE_FLAGS}")

# The whole project as a subproject; only what the fuzzer links is built.
add_subdirectory(${CMAKE_CURRENT_SOURCE_DIR}/.. fasp EXCLUDE_FROM_ALL)

add_executable(fasp_scenario_fuzzer scenario_fuzzer.cpp)
target_link_libraries(fasp_scenario_fuzzer PRIVATE fasp_sim)
target_include_directories(fasp_scenario_fuzzer PRIVATE ${CMAKE_CURRENT_SOURCE_DIR}/..)
target_link_options(fasp_scenario_fuzzer PRIVATE -fsanitize=fuzzer)
# Inputs are parsed as a file in assets/scenarios/, so the corpus's extends and vehicle
# references resolve (fuzz/scenario_fuzz_target.h).
target_compile_definitions(fasp_scenario_fuzzer PRIVATE FASP_SOURCE_DIR="${CMAKE_CURRENT_SOURCE_DIR}/..")
