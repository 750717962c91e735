# Tests of the wavefit program itself (exit codes, one-line errors, outputs), run as a subprocess.
if(TARGET wavefit_tools_batch)
  add_subdirectory(batch)
endif()
file(GLOB WAVEFIT_TEST_SOURCES CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/*_test.cc)
list(FILTER WAVEFIT_TEST_SOURCES EXCLUDE REGEX "term_registry_test\\.cc$")
foreach(src ${WAVEFIT_TEST_SOURCES})
  get_filename_component(name ${src} NAME_WE)
  wavefit_add_test(tools_${name} SOURCES ${src} DEPS wavefit::core)
  # The command line's own test reads the option table and the term registry in process.
  if(name STREQUAL "cli_test")
    target_link_libraries(tools_${name} PRIVATE wavefit_cli)
  endif()
  if(TARGET wavefit)
    add_dependencies(tools_${name} wavefit)
  endif()
endforeach()

# The command line's term registry, in process: the registrations of tools/cli/terms/ with it.
file(GLOB WAVEFIT_TERM_SOURCES CONFIGURE_DEPENDS ${PROJECT_SOURCE_DIR}/tools/cli/terms/*.cc)
wavefit_add_test(tools_term_registry_test
  SOURCES term_registry_test.cc ${PROJECT_SOURCE_DIR}/tools/cli/term_registry.cc ${WAVEFIT_TERM_SOURCES}
  DEPS wavefit::residuals)

# The public API from outside: install into a temporary prefix, build tools/examples/custom_term
# against it with find_package(wavefit), run it on the bundled clip. Not in the sanitized build,
# whose instrumentation an outside project does not link.
if(NOT WAVEFIT_SANITIZE)
  add_test(NAME tools_install_example_test
    COMMAND ${CMAKE_CURRENT_SOURCE_DIR}/install_example_test.sh ${PROJECT_BINARY_DIR} ${PROJECT_SOURCE_DIR})
  set_tests_properties(tools_install_example_test PROPERTIES TIMEOUT 900)
endif()

# tools/scripts/compare_solvers.py and tools/scripts/plot_fit.py end to end on a tiny synthetic capture (about
# 30 s). Debian's python3 has python3-numpy and python3-matplotlib (tools/setup.sh); another
# python3 first on PATH may not.
if(TARGET wavefit)
  find_program(WAVEFIT_SCRIPTS_PYTHON3 NAMES python3 PATHS /usr/bin NO_DEFAULT_PATH)
  set(WAVEFIT_SCRIPTS_PYTHON3_OK 1)
  if(WAVEFIT_SCRIPTS_PYTHON3)
    execute_process(COMMAND ${WAVEFIT_SCRIPTS_PYTHON3} -c "import numpy, matplotlib"
      RESULT_VARIABLE WAVEFIT_SCRIPTS_PYTHON3_OK OUTPUT_QUIET ERROR_QUIET)
  endif()
  if(WAVEFIT_SCRIPTS_PYTHON3_OK EQUAL 0)
    add_test(NAME tools_scripts_test
      COMMAND ${WAVEFIT_SCRIPTS_PYTHON3} ${CMAKE_CURRENT_SOURCE_DIR}/scripts_test.py)
    set_tests_properties(tools_scripts_test PROPERTIES
      TIMEOUT 600
      ENVIRONMENT "MPLBACKEND=Agg;WAVEFIT_BIN_DIR=$<TARGET_FILE_DIR:wavefit>")
  else()
    message(WARNING "/usr/bin/python3 with numpy and matplotlib not found: tools_scripts_test is "
                    "not registered (install python3-numpy python3-matplotlib)")
  endif()
endif()

# tools/scripts/score_data_quality.py on hand-made reports (composed swaps, 3-label cycles): plain python3.
find_program(WAVEFIT_SCORER_PYTHON3 NAMES python3)
if(WAVEFIT_SCORER_PYTHON3)
  add_test(NAME tools_score_data_quality_test
    COMMAND ${WAVEFIT_SCORER_PYTHON3} ${CMAKE_CURRENT_SOURCE_DIR}/score_data_quality_test.py)
  set_tests_properties(tools_score_data_quality_test PROPERTIES TIMEOUT 120)
endif()

# The exports (motion.npz, coordinates.mot, unitree.csv) read back with numpy, a few seconds.
if(TARGET wavefit)
  find_program(WAVEFIT_EXPORT_PYTHON3 NAMES python3 PATHS /usr/bin NO_DEFAULT_PATH)
  set(WAVEFIT_EXPORT_PYTHON3_OK 1)
  if(WAVEFIT_EXPORT_PYTHON3)
    execute_process(COMMAND ${WAVEFIT_EXPORT_PYTHON3} -c "import numpy"
      RESULT_VARIABLE WAVEFIT_EXPORT_PYTHON3_OK OUTPUT_QUIET ERROR_QUIET)
  endif()
  if(WAVEFIT_EXPORT_PYTHON3_OK EQUAL 0)
    add_test(NAME tools_export_test COMMAND ${WAVEFIT_EXPORT_PYTHON3} ${CMAKE_CURRENT_SOURCE_DIR}/export_test.py)
    set_tests_properties(tools_export_test PROPERTIES
      TIMEOUT 300 ENVIRONMENT "WAVEFIT_BIN_DIR=$<TARGET_FILE_DIR:wavefit>")
  else()
    message(WARNING "/usr/bin/python3 with numpy not found: tools_export_test is not registered "
                    "(install python3-numpy)")
  endif()
endif()

# The page of `wavefit view`: node's test runner on its data code (and a page read back), and
# headless Chromium on the demo's page (tools/viewer/test/browser_test.mjs, about 20 s).
if(TARGET wavefit AND WAVEFIT_HAVE_VIEWER)
  add_test(NAME tools_viewer_data_test
    COMMAND ${WAVEFIT_NODE} --test ${PROJECT_SOURCE_DIR}/tools/viewer/test/data.test.mjs)
  set_tests_properties(tools_viewer_data_test PROPERTIES
    TIMEOUT 120 ENVIRONMENT "WAVEFIT_BIN_DIR=$<TARGET_FILE_DIR:wavefit>")
  find_program(WAVEFIT_CHROMIUM NAMES chromium chromium-browser)
  if(WAVEFIT_CHROMIUM)
    add_test(NAME tools_viewer_browser_test
      COMMAND ${WAVEFIT_NODE} ${PROJECT_SOURCE_DIR}/tools/viewer/test/browser_test.mjs
        --wavefit=$<TARGET_FILE:wavefit> --source=${PROJECT_SOURCE_DIR} --work=${PROJECT_BINARY_DIR}/viewer_test)
    set_tests_properties(tools_viewer_browser_test PROPERTIES
      TIMEOUT 600 ENVIRONMENT "WAVEFIT_CHROMIUM=${WAVEFIT_CHROMIUM}")
  else()
    message(WARNING "chromium not found: tools_viewer_browser_test is not registered (tools/setup.sh installs it)")
  endif()
endif()
