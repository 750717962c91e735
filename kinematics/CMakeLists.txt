# wavefit::kinematics: twist models (product of exponentials), URDF loading, marker sets (Eigen,
# urdfdom, and wavefit::io's file reader for the URDF and collision files).
# Sources are globbed relative to this folder so headers install under include/wavefit/kinematics/.
file(GLOB WAVEFIT_KINEMATICS_SOURCES CONFIGURE_DEPENDS RELATIVE ${CMAKE_CURRENT_SOURCE_DIR}
  ${CMAKE_CURRENT_SOURCE_DIR}/*.cc ${CMAKE_CURRENT_SOURCE_DIR}/*.h
  ${CMAKE_CURRENT_SOURCE_DIR}/internal/*.cc ${CMAKE_CURRENT_SOURCE_DIR}/internal/*.h)
wavefit_add_library(kinematics SOURCES ${WAVEFIT_KINEMATICS_SOURCES} DEPS Eigen3::Eigen)
target_link_libraries(wavefit_kinematics PRIVATE urdfdom::urdfdom_model wavefit::io)
