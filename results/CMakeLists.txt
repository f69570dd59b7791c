# Typed results: what a run and a batch produce and their CSV/JSON forms,
# written by sim, read by reports and app. Knows nothing of gp or controller.
fasp_module(results DEPS nlohmann_json::nlohmann_json)

fasp_unity_build(fasp_results)
