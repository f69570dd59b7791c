# The scene layer between sim and render (issue 14 §5, MuJoCo's mjv_ between mj_ and mjr_).
# fasp_scene_data: scene/scene.h alone — the plain data render draws (header only, no
# dependencies), so render neither compiles against nor links gp.
# fasp_scene: the builders, from sim's logs, the scenario and gp's field to that data.
add_library(fasp_scene_data INTERFACE)
target_include_directories(fasp_scene_data INTERFACE ${PROJECT_SOURCE_DIR})
fasp_module(scene DEPS fasp_scene_data fasp_sim fasp_gp)
