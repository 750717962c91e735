# wavefit::core: synthetic captures, the batch and sequential solvers, the adaptive wavelet loop.
file(GLOB WAVEFIT_CORE_SOURCES CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/*.cc ${CMAKE_CURRENT_SOURCE_DIR}/*.h)
if(WAVEFIT_CORE_SOURCES)
  set(WAVEFIT_CORE_DEPS wavefit::io wavefit::basis wavefit::kinematics)
  if(TARGET wavefit_residuals)
    list(APPEND WAVEFIT_CORE_DEPS wavefit::residuals Ceres::ceres)
  endif()
  wavefit_add_library(core SOURCES ${WAVEFIT_CORE_SOURCES} DEPS ${WAVEFIT_CORE_DEPS})
endif()
