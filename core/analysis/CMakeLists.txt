# wavefit::analysis: what a fit is judged by: data quality (swaps, outliers, dropouts), the
# automatic smoothing weight, the uncertainty, the self-check, physics and limit reports.
wavefit_add_folder_library(analysis DEPS wavefit::fit nlohmann_json::nlohmann_json)
# CHOLMOD (SuiteSparse, which Ceres' sparse solvers use too): the supernodal factorisations of
# the automatic smoothing weight's grid.
find_path(WAVEFIT_CHOLMOD_INCLUDE_DIR cholmod.h PATH_SUFFIXES suitesparse)
find_library(WAVEFIT_CHOLMOD_LIBRARY cholmod)
if(NOT WAVEFIT_CHOLMOD_INCLUDE_DIR OR NOT WAVEFIT_CHOLMOD_LIBRARY)
  message(FATAL_ERROR "CHOLMOD not found: install libsuitesparse-dev (tools/setup.sh)")
endif()
target_include_directories(wavefit_analysis SYSTEM PRIVATE ${WAVEFIT_CHOLMOD_INCLUDE_DIR})
target_link_libraries(wavefit_analysis PRIVATE ${WAVEFIT_CHOLMOD_LIBRARY})
