# The simulator in five parts, each a library that may use only the parts below it:
#   plant     the vehicle, the lead vehicle, the friction estimator (plant models)
#   scenario  scenario files, their schema and options, CSV and OpenDRIVE inputs (configuration)
#   run       one closed-loop run, its log, seeds and the truth's random inputs
#   batch     Monte Carlo batches over runs (threads, MPI, checkpoints, progress)
#   studies   what runs batches: calibration, ACC and estimation studies, random roads, the
#             friction survey, rare-event estimation and the worst-road search
# fasp_sim is all of them. toml++ and pugixml are private: no sim header includes either.
fasp_submodule(sim plant DEPS fasp_controller fasp_gp)
fasp_submodule(sim scenario DEPS fasp_sim_plant fasp_controller fasp_gp fasp_results
  PRIVATE_DEPS tomlplusplus::tomlplusplus pugixml::pugixml)
fasp_submodule(sim run DEPS fasp_sim_scenario fasp_results nlohmann_json::nlohmann_json)
fasp_submodule(sim batch DEPS fasp_sim_run fasp_dist Threads::Threads)
fasp_submodule(sim studies DEPS fasp_sim_batch nlohmann_json::nlohmann_json
  PRIVATE_DEPS tomlplusplus::tomlplusplus)

add_library(fasp_sim INTERFACE)
target_link_libraries(fasp_sim INTERFACE fasp_sim_studies fasp_sim_batch fasp_sim_run fasp_sim_scenario
  fasp_sim_plant)
