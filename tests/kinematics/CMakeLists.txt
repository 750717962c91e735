# One GoogleTest executable per unit: tests/kinematics/NAME_test.cc tests kinematics/NAME.{h,cc}.
# urdfdom is linked directly so tests can build independent references from urdfdom's own tree.
# Test names get the prefix "kinematics." so `ctest -R kinematics` selects them.
file(GLOB WAVEFIT_TEST_SOURCES CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/*_test.cc)
foreach(src ${WAVEFIT_TEST_SOURCES})
  get_filename_component(name ${src} NAME_WE)
  set(target kinematics_${name})
  add_executable(${target} ${src})
  target_compile_options(${target} PRIVATE ${WAVEFIT_WARNINGS})
  target_link_libraries(${target} PRIVATE wavefit::kinematics urdfdom::urdfdom_model wavefit_test_support
    GTest::gtest GTest::gtest_main)
  set_target_properties(${target} PROPERTIES RUNTIME_OUTPUT_DIRECTORY ${PROJECT_BINARY_DIR}/tests)
  gtest_discover_tests(${target} DISCOVERY_TIMEOUT 60 TEST_PREFIX "kinematics."
    WORKING_DIRECTORY ${PROJECT_BINARY_DIR}
    PROPERTIES ENVIRONMENT "WAVEFIT_BIN_DIR=${PROJECT_BINARY_DIR}/bin")
endforeach()
