# One GoogleTest executable per unit: tests/residuals/NAME_test.cc tests residuals/NAME.{h,cc}.
file(GLOB WAVEFIT_TEST_SOURCES CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/*_test.cc)
foreach(src ${WAVEFIT_TEST_SOURCES})
  get_filename_component(name ${src} NAME_WE)
  wavefit_add_test(residuals_${name} SOURCES ${src} DEPS wavefit::residuals)
endforeach()
