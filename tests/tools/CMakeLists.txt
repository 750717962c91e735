# Tests of the wavefit program itself (exit codes, one-line errors, outputs), run as a subprocess.
file(GLOB WAVEFIT_TEST_SOURCES CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/*_test.cc)
foreach(src ${WAVEFIT_TEST_SOURCES})
  get_filename_component(name ${src} NAME_WE)
  wavefit_add_test(tools_${name} SOURCES ${src} DEPS wavefit::io)
  if(TARGET wavefit)
    add_dependencies(tools_${name} wavefit)
  endif()
endforeach()
