# wavefit::residuals: Ceres cost functions (marker observations, smoothness prior, plug-ins).
file(GLOB WAVEFIT_RESIDUALS_SOURCES CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/*.cc ${CMAKE_CURRENT_SOURCE_DIR}/*.h
  ${CMAKE_CURRENT_SOURCE_DIR}/internal/*.cc ${CMAKE_CURRENT_SOURCE_DIR}/internal/*.h)
wavefit_add_library(residuals SOURCES ${WAVEFIT_RESIDUALS_SOURCES} DEPS wavefit::basis wavefit::kinematics Ceres::ceres)
target_link_libraries(wavefit_residuals PRIVATE wavefit::io)
