# Helpers shared by every folder's CMakeLists.txt.

# Warnings for our own targets only.
set(WAVEFIT_WARNINGS -Wall -Wextra)

# wavefit_add_library(NAME SOURCES src... [DEPS target...])
# Creates wavefit_NAME with alias wavefit::NAME, includes rooted at the repository, installed and
# exported. Headers listed in SOURCES that end in .h are installed under include/wavefit/<folder>.
function(wavefit_add_library name)
  cmake_parse_arguments(ARG "" "" "SOURCES;DEPS" ${ARGN})
  # Shared or static as BUILD_SHARED_LIBS says: the libraries hold no self-registering code (the
  # command and term registrations are compiled into the program), so both work alike.
  add_library(wavefit_${name} ${ARG_SOURCES})
  add_library(wavefit::${name} ALIAS wavefit_${name})
  # Installed side by side, each library finds the others next to itself: an application that
  # links wavefit::core needs no LD_LIBRARY_PATH for core's own dependencies.
  set_target_properties(wavefit_${name} PROPERTIES EXPORT_NAME ${name} OUTPUT_NAME wavefit_${name}
    INSTALL_RPATH "$ORIGIN")
  target_compile_features(wavefit_${name} PUBLIC cxx_std_17)
  target_compile_options(wavefit_${name} PRIVATE ${WAVEFIT_WARNINGS})
  target_include_directories(wavefit_${name} PUBLIC
    $<BUILD_INTERFACE:${PROJECT_SOURCE_DIR}>
    $<INSTALL_INTERFACE:${CMAKE_INSTALL_INCLUDEDIR}/wavefit>)
  target_link_libraries(wavefit_${name} PUBLIC ${ARG_DEPS})
  # A shared library that uses a symbol of a library it does not list fails to link, so the
  # one-way dependencies between the libraries are checked by every build.
  if(BUILD_SHARED_LIBS AND NOT WAVEFIT_SANITIZE)
    target_link_options(wavefit_${name} PRIVATE -Wl,--no-undefined)
  endif()
  install(TARGETS wavefit_${name} EXPORT wavefitTargets
    ARCHIVE DESTINATION ${CMAKE_INSTALL_LIBDIR}
    LIBRARY DESTINATION ${CMAKE_INSTALL_LIBDIR})
  file(RELATIVE_PATH folder ${PROJECT_SOURCE_DIR} ${CMAKE_CURRENT_SOURCE_DIR})
  foreach(src ${ARG_SOURCES})
    if(src MATCHES "\\.h$")
      get_filename_component(abs ${src} ABSOLUTE)
      file(RELATIVE_PATH rel ${CMAKE_CURRENT_SOURCE_DIR} ${abs})
      get_filename_component(sub ${rel} DIRECTORY)
      install(FILES ${src} DESTINATION ${CMAKE_INSTALL_INCLUDEDIR}/wavefit/${folder}/${sub})
    endif()
  endforeach()
endfunction()

# wavefit_add_folder_library(NAME [DEPS target...]): wavefit_add_library over every .cc and .h of the
# calling folder and its internal/ folder.
function(wavefit_add_folder_library name)
  cmake_parse_arguments(ARG "" "" "DEPS" ${ARGN})
  file(GLOB sources CONFIGURE_DEPENDS RELATIVE ${CMAKE_CURRENT_SOURCE_DIR}
    ${CMAKE_CURRENT_SOURCE_DIR}/*.cc ${CMAKE_CURRENT_SOURCE_DIR}/*.h
    ${CMAKE_CURRENT_SOURCE_DIR}/internal/*.cc ${CMAKE_CURRENT_SOURCE_DIR}/internal/*.h)
  wavefit_add_library(${name} SOURCES ${sources} DEPS ${ARG_DEPS})
endfunction()

# wavefit_add_test(NAME SOURCES src... [DEPS target...])
# One GoogleTest executable per unit, its tests discovered by ctest. Tests find the shared data
# through WAVEFIT_SHARED_DATA_DIR (../shared/data beside the checkout) and skip when it is absent.
function(wavefit_add_test name)
  cmake_parse_arguments(ARG "" "" "SOURCES;DEPS" ${ARGN})
  add_executable(${name} ${ARG_SOURCES})
  target_compile_options(${name} PRIVATE ${WAVEFIT_WARNINGS})
  target_link_libraries(${name} PRIVATE ${ARG_DEPS} wavefit_test_support GTest::gtest GTest::gtest_main)
  set_target_properties(${name} PROPERTIES RUNTIME_OUTPUT_DIRECTORY ${PROJECT_BINARY_DIR}/tests)
  # Test names carry the executable's name ("io_trc_test.ReadTrc.CrlfLines"), so
  # `ctest -R io_` selects a folder and `ctest -R trc` a unit.
  gtest_discover_tests(${name} DISCOVERY_TIMEOUT 60 TEST_PREFIX "${name}."
    WORKING_DIRECTORY ${PROJECT_BINARY_DIR}
    PROPERTIES ENVIRONMENT "WAVEFIT_BIN_DIR=${PROJECT_BINARY_DIR}/bin")
endfunction()
