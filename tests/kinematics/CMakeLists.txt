# One GoogleTest executable per unit: tests/kinematics/NAME_test.cc tests kinematics/NAME.{h,cc}.
# urdfdom is linked directly so tests can build independent references from urdfdom's own tree.
file(GLOB WAVEFIT_TEST_SOURCES CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/*_test.cc)
foreach(src ${WAVEFIT_TEST_SOURCES})
  get_filename_component(name ${src} NAME_WE)
  wavefit_add_test(kinematics_${name} SOURCES ${src} DEPS wavefit::kinematics urdfdom::urdfdom_model)
endforeach()
