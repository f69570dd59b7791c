fasp_module(sim DEPS fasp_results fasp_dist fasp_controller fasp_gp tomlplusplus::tomlplusplus nlohmann_json::nlohmann_json Threads::Threads
  PRIVATE_DEPS pugixml::pugixml)

fasp_unity_build(fasp_sim)
