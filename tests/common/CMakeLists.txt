# One GoogleTest executable per unit: tests/common/NAME_test.cc tests common/NAME.{h,cc}.
file(GLOB WAVEFIT_TEST_SOURCES CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/*_test.cc)
foreach(src ${WAVEFIT_TEST_SOURCES})
  get_filename_component(name ${src} NAME_WE)
  wavefit_add_test(common_${name} SOURCES ${src} DEPS wavefit::common)
endforeach()
