# One GoogleTest executable per unit: tests/kinematics/NAME_test.cc tests kinematics/NAME.{h,cc}.
# urdfdom is linked directly so tests can build independent references from urdfdom's own tree.
# Tests that load the configs' marker-set files use core's reader (core/fit/model_files.h).
set(WAVEFIT_KINEMATICS_TESTS_READING_FILES forward_kinematics_test)
file(GLOB WAVEFIT_TEST_SOURCES CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/*_test.cc)
foreach(src ${WAVEFIT_TEST_SOURCES})
  get_filename_component(name ${src} NAME_WE)
  set(deps wavefit::kinematics urdfdom::urdfdom_model)
  if(name IN_LIST WAVEFIT_KINEMATICS_TESTS_READING_FILES)
    list(APPEND deps wavefit::fit)
  endif()
  wavefit_add_test(kinematics_${name} SOURCES ${src} DEPS ${deps})
endforeach()

# Layering: kinematics is plain maths over Eigen and urdfdom that reads its files with core/io's
# reader, the ground floor; it includes no header of the folders above it (residuals, the rest of
# core, tools).
add_test(NAME kinematics_includes_nothing_from_above
  COMMAND sh -c "! grep -rnE '#include \"(residuals/|core/[^i]|core/i[^o]|tools/)' '${PROJECT_SOURCE_DIR}/kinematics'")
