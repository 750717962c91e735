# wavefit::setup: fitting the model to the performer: calibration,
# marker placement, the link guess for unknown marker sets, OpenSim marker sets, scale checks.
wavefit_add_folder_library(setup DEPS wavefit::fit)
target_link_libraries(wavefit_setup PRIVATE nlohmann_json::nlohmann_json)
# TinyXML (what urdfdom parses with) for OpenSim's .osim marker sets.
find_library(WAVEFIT_TINYXML_LIBRARY tinyxml)
if(NOT WAVEFIT_TINYXML_LIBRARY)
  message(FATAL_ERROR "TinyXML not found: install libtinyxml-dev (tools/setup.sh)")
endif()
target_link_libraries(wavefit_setup PRIVATE ${WAVEFIT_TINYXML_LIBRARY})
