# The scene layer between sim and render (MuJoCo's mjv_ between mj_ and mjr_).
# fasp_scene_data: scene/scene.h alone — the plain data render draws (header only, no
# dependencies), so render neither compiles against nor links gp.
# fasp_scene: the builders, from sim's logs, the scenario and gp's field to that data.
# Its include root holds scene/scene.h alone (a link), so render cannot reach the builders.
add_library(fasp_scene_data INTERFACE)
fasp_target_defaults(fasp_scene_data)
set(scene_data_root ${PROJECT_BINARY_DIR}/include/scene_data)
fasp_build_tree_link(${CMAKE_CURRENT_SOURCE_DIR}/scene.h ${scene_data_root}/scene/scene.h)
target_include_directories(fasp_scene_data INTERFACE $<BUILD_INTERFACE:${scene_data_root}>)
fasp_module(scene DEPS fasp_scene_data fasp_sim fasp_gp)

fasp_unity_build(fasp_scene)
