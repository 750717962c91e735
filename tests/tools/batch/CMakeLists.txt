# Unit tests of tools/cli/batch/ (the manifest parser and the summaries of wavefit batch).
file(GLOB WAVEFIT_TEST_SOURCES CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/*_test.cc)
foreach(src ${WAVEFIT_TEST_SOURCES})
  get_filename_component(name ${src} NAME_WE)
  wavefit_add_test(tools_batch_${name} SOURCES ${src} DEPS wavefit_tools_batch nlohmann_json::nlohmann_json)
endforeach()
