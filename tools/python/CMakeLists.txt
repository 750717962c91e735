# The Python package `wavefit` (tools/python/wavefit/) around the extension module _wavefit.
# Build tree: build/python is an importable package root (PYTHONPATH=build/python). Install: the
# package goes to <prefix>/lib/python3.X/dist-packages/wavefit (Debian's site directory for
# /usr/local and /usr), finding the wavefit libraries through its RPATH.
file(GLOB WAVEFIT_BINDING_SOURCES CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/*.cc)
pybind11_add_module(_wavefit NO_EXTRAS ${WAVEFIT_BINDING_SOURCES})
target_compile_options(_wavefit PRIVATE ${WAVEFIT_WARNINGS})
target_include_directories(_wavefit PRIVATE ${PROJECT_SOURCE_DIR})
target_link_libraries(_wavefit PRIVATE wavefit_cli)

set(WAVEFIT_PYTHON_BUILD_DIR ${PROJECT_BINARY_DIR}/python)
set(WAVEFIT_PYTHON_INSTALL_DIR
  ${CMAKE_INSTALL_LIBDIR}/python3.${Python_VERSION_MINOR}/dist-packages
  CACHE STRING "Where the wavefit Python package is installed, relative to the prefix")
file(RELATIVE_PATH _wavefit_to_libs
  ${CMAKE_INSTALL_PREFIX}/${WAVEFIT_PYTHON_INSTALL_DIR}/wavefit
  ${CMAKE_INSTALL_PREFIX}/${CMAKE_INSTALL_LIBDIR})
set_target_properties(_wavefit PROPERTIES
  LIBRARY_OUTPUT_DIRECTORY ${WAVEFIT_PYTHON_BUILD_DIR}/wavefit
  INSTALL_RPATH "$ORIGIN/${_wavefit_to_libs}")

# The package's Python files, copied next to the extension whenever they change.
file(GLOB WAVEFIT_PYTHON_SOURCES CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/wavefit/*.py)
set(_copied)
foreach(src ${WAVEFIT_PYTHON_SOURCES})
  get_filename_component(name ${src} NAME)
  set(dst ${WAVEFIT_PYTHON_BUILD_DIR}/wavefit/${name})
  add_custom_command(OUTPUT ${dst} COMMAND ${CMAKE_COMMAND} -E copy ${src} ${dst} DEPENDS ${src})
  list(APPEND _copied ${dst})
endforeach()
add_custom_target(wavefit_python ALL DEPENDS _wavefit ${_copied})

install(TARGETS _wavefit LIBRARY DESTINATION ${WAVEFIT_PYTHON_INSTALL_DIR}/wavefit)
install(FILES ${WAVEFIT_PYTHON_SOURCES} DESTINATION ${WAVEFIT_PYTHON_INSTALL_DIR}/wavefit)

# The pytest suite (tools/python/tests) is registered from tests/, where ctest looks.
set(WAVEFIT_PYTHON_EXECUTABLE ${Python_EXECUTABLE} CACHE INTERNAL "The Python the module is built for")
