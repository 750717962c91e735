# wavefit::replay: an exported motion replayed on the robot's own MuJoCo model (MuJoCo 2.2,
# Debian's libmujoco-dev). Its CMake package file names an OpenGL dependency and a qhull include
# folder Debian does not install, so MuJoCo is found by its header and library instead.
find_path(WAVEFIT_MUJOCO_INCLUDE_DIR mujoco/mujoco.h)
find_library(WAVEFIT_MUJOCO_LIBRARY mujoco)
if(NOT WAVEFIT_MUJOCO_INCLUDE_DIR OR NOT WAVEFIT_MUJOCO_LIBRARY)
  message(FATAL_ERROR "MuJoCo not found: install libmujoco-dev (tools/setup.sh)")
endif()
wavefit_add_library(replay SOURCES
  geom_lowest.cc geom_lowest.h mjcf_prepass.cc mjcf_prepass.h motion.cc motion.h replay.cc replay.h
  replay_report.cc replay_report.h robot_model.cc robot_model.h urdf_mjcf.cc urdf_mjcf.h internal/xml_scan.cc internal/xml_scan.h
  DEPS wavefit::io Eigen3::Eigen)
target_include_directories(wavefit_replay SYSTEM PUBLIC ${WAVEFIT_MUJOCO_INCLUDE_DIR})
target_link_libraries(wavefit_replay PUBLIC ${WAVEFIT_MUJOCO_LIBRARY} PRIVATE nlohmann_json::nlohmann_json)
