# `cmake --install` into a fresh prefix, then the installed fasp runs
# `fasp paper --runs 3 --no-frames` from a folder outside the source and build trees:
# it must find its assets (scenarios, calibration roads, vehicles, the paper's reference
# tables, the report's style) without the source tree, and no source-tree path may be
# compiled into it. The video frames read no assets, so they are skipped here (they are most of
# the run's time; their own tests cover them).
#   cmake -DBUILD_DIR=... -DPREFIX=... -DSOURCE_DIR=... -P install_test.cmake
file(REMOVE_RECURSE ${PREFIX})
file(MAKE_DIRECTORY ${PREFIX}/work)
execute_process(COMMAND ${CMAKE_COMMAND} --install ${BUILD_DIR} --prefix ${PREFIX}
  RESULT_VARIABLE rc OUTPUT_QUIET)
if(NOT rc EQUAL 0)
  message(FATAL_ERROR "cmake --install failed (${rc})")
endif()
foreach(f bin/fasp share/fasp/assets/scenarios/table1_aeb_risk.toml share/fasp/assets/calibration share/fasp/assets/vehicles)
  if(NOT EXISTS ${PREFIX}/${f})
    message(FATAL_ERROR "not installed: ${PREFIX}/${f}")
  endif()
endforeach()
if(IS_SYMLINK ${PREFIX}/share/fasp/assets)
  message(FATAL_ERROR "share/fasp/assets is a link (into the source tree?), not a copy")
endif()
if(SANITIZED)
  file(STRINGS ${PREFIX}/bin/fasp baked REGEX "${SOURCE_DIR}/assets")
else()
  file(STRINGS ${PREFIX}/bin/fasp baked REGEX "${SOURCE_DIR}/(assets|app|sim)")
endif()
if(baked)
  message(FATAL_ERROR "the installed fasp names the source tree: ${baked}")
endif()
# Run with a clean environment as far as fasp is concerned: no FASP_ASSETS_DIR.
execute_process(COMMAND ${CMAKE_COMMAND} -E env --unset=FASP_ASSETS_DIR
    ${PREFIX}/bin/fasp paper --runs 3 --no-frames --jobs 2 --out ${PREFIX}/work/paper
  WORKING_DIRECTORY ${PREFIX}/work RESULT_VARIABLE rc OUTPUT_VARIABLE out ERROR_VARIABLE err)
if(NOT rc EQUAL 0)
  message(FATAL_ERROR "installed fasp paper --runs 3 --no-frames exited ${rc}:\n${out}\n${err}")
endif()
foreach(f index.html table1/table.json table2/table.json table4/table.json)
  if(NOT EXISTS ${PREFIX}/work/paper/${f})
    message(FATAL_ERROR "installed fasp paper did not write ${f}")
  endif()
endforeach()
file(REMOVE_RECURSE ${PREFIX})
