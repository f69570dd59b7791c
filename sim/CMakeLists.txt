# toml++ and pugixml are private: only sim's sources read TOML and OpenDRIVE files; no sim
# header includes either.
fasp_module(sim DEPS fasp_results fasp_dist fasp_controller fasp_gp nlohmann_json::nlohmann_json Threads::Threads
  PRIVATE_DEPS tomlplusplus::tomlplusplus pugixml::pugixml)

fasp_unity_build(fasp_sim)
