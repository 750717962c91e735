# wavefit replay: the npz reader, the MJCF pre-pass and the replay in process, and the command
# as a subprocess.
if(TARGET wavefit_replay)
  find_package(ZLIB REQUIRED)  # the npz test writes a deflate member itself
  file(GLOB WAVEFIT_REPLAY_TEST_SOURCES CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/*_test.cc)
  foreach(src ${WAVEFIT_REPLAY_TEST_SOURCES})
    get_filename_component(name ${src} NAME_WE)
    wavefit_add_test(replay_${name} SOURCES ${src} DEPS wavefit::replay wavefit::io ZLIB::ZLIB nlohmann_json::nlohmann_json)
    if(TARGET wavefit)
      add_dependencies(replay_${name} wavefit)
    endif()
  endforeach()
endif()
