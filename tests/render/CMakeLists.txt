# Render tests. Own CMakeLists (replacing the default glob): the figure and video tests build
# their scenes from real closed-loop runs, so they link fasp_scene (and through it sim) beside
# fasp_render; a test that needs ffprobe and does not find it prints "SKIPPED:" and CTest
# reports it as skipped, not passed.
file(GLOB render_test_srcs CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/*_test.cpp)
add_executable(fasp_render_tests ${render_test_srcs})
# PkgConfig::IMGUI: renderer_test draws reference frames through ImGui's own OpenGL2 backend.
target_link_libraries(fasp_render_tests PRIVATE fasp_catch_main fasp_render fasp_scene PkgConfig::IMGUI)
target_compile_definitions(fasp_render_tests PRIVATE FASP_SOURCE_DIR="${PROJECT_SOURCE_DIR}")
fasp_test_defaults(fasp_render_tests)
fasp_unity_build(fasp_render_tests)
catch_discover_tests(fasp_render_tests TEST_PREFIX "render: "
  PROPERTIES LABELS render SKIP_REGULAR_EXPRESSION "SKIPPED: ")
