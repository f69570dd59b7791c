# Benchmarks (Google Benchmark). Speed is measured here, never asserted in tests.
# Each bench/<name>_bench.cpp becomes fasp_<name>_bench linked with every module.
file(GLOB bench_srcs CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/*_bench.cpp)
foreach(src ${bench_srcs})
  get_filename_component(stem ${src} NAME_WE)
  add_executable(fasp_${stem} ${src})
  target_link_libraries(fasp_${stem} PRIVATE benchmark::benchmark fasp_all_modules fasp_test_support)
  fasp_target_defaults(fasp_${stem})
  target_compile_definitions(fasp_${stem} PRIVATE FASP_SOURCE_DIR="${PROJECT_SOURCE_DIR}")
endforeach()
# The render benchmark keeps the previous PNG encoder (stb_image_write + zlib) beside the
# current one (libdeflate) for comparison.
target_link_libraries(fasp_render_bench PRIVATE ZLIB::ZLIB PkgConfig::IMGUI)
