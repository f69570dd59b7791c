# HTML report assembly. Reads only files on disk (JSON via nlohmann/json), so it does not
# link the simulator. The stylesheet, viewer script and the paper's tables are compiled in
# (generated embedded_assets.cpp), so an installed `fasp report` needs no source tree.
fasp_module(reports DEPS fasp_results nlohmann_json::nlohmann_json PRIVATE_DEPS pugixml::pugixml)

set(report_assets
  ${PROJECT_SOURCE_DIR}/assets/report/report.css
  ${PROJECT_SOURCE_DIR}/assets/report/report.js
  ${PROJECT_SOURCE_DIR}/assets/paper/tables.json)
set(embedded_cpp ${CMAKE_CURRENT_BINARY_DIR}/embedded_assets.cpp)
add_custom_command(OUTPUT ${embedded_cpp}
  COMMAND ${CMAKE_COMMAND}
    -DCSS=${PROJECT_SOURCE_DIR}/assets/report/report.css
    -DJS=${PROJECT_SOURCE_DIR}/assets/report/report.js
    -DTABLES=${PROJECT_SOURCE_DIR}/assets/paper/tables.json
    -DOUT=${embedded_cpp}
    -P ${CMAKE_CURRENT_SOURCE_DIR}/embed_assets.cmake
  DEPENDS ${report_assets} ${CMAKE_CURRENT_SOURCE_DIR}/embed_assets.cmake
  COMMENT "Embedding report assets"
  VERBATIM)
target_sources(fasp_reports PRIVATE ${embedded_cpp})

fasp_unity_build(fasp_reports)
