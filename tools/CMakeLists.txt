# The command-line program build/bin/wavefit, from tools/cli/. Each subcommand is one file in
# cli/commands/ that registers itself (WAVEFIT_REGISTER_COMMAND), so adding a subcommand touches no
# other file. Residual terms offered on the command line register the same way, from cli/terms/.
# All of it is built once, as an object library that the program and the Python module both link:
# unlike a static archive, an object library keeps the registrations nothing refers to.
file(GLOB WAVEFIT_COMMAND_SOURCES CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/cli/commands/*.cc)
file(GLOB WAVEFIT_TERM_SOURCES CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/cli/terms/*.cc)
add_subdirectory(cli/batch)
add_subdirectory(replay)
add_library(wavefit_cli OBJECT cli/command.cc cli/flags.cc cli/term_registry.cc
  cli/batch/options_hash.cc cli/batch/fit_process.cc ${WAVEFIT_COMMAND_SOURCES} ${WAVEFIT_TERM_SOURCES})
target_compile_options(wavefit_cli PRIVATE ${WAVEFIT_WARNINGS})
target_include_directories(wavefit_cli PUBLIC ${PROJECT_SOURCE_DIR})
target_link_libraries(wavefit_cli PUBLIC wavefit::core wavefit::replay wavefit_tools_batch gflags glog::glog)
add_executable(wavefit cli/wavefit_main.cc)
target_compile_options(wavefit PRIVATE ${WAVEFIT_WARNINGS})
target_link_libraries(wavefit PRIVATE wavefit_cli)
# The installed program finds the installed wavefit libraries beside it, wherever the prefix.
set_target_properties(wavefit PROPERTIES INSTALL_RPATH "$ORIGIN/../${CMAKE_INSTALL_LIBDIR}")
install(TARGETS wavefit RUNTIME DESTINATION ${CMAKE_INSTALL_BINDIR})

if(WAVEFIT_BUILD_BENCHMARKS)
  add_subdirectory(bench)
endif()
if(WAVEFIT_BUILD_FUZZERS)
  add_subdirectory(fuzz)
endif()

# The page of `wavefit view` (three.js, bundled at build time).
include(viewer/viewer.cmake)

# The Python bindings (tools/python/), when Debian's pybind11-dev and python3-dev are installed.
# Not in the sanitized build: an uninstrumented interpreter cannot load an instrumented module.
if(NOT WAVEFIT_SANITIZE)
  if(NOT DEFINED Python_EXECUTABLE AND EXISTS /usr/bin/python3)
    set(Python_EXECUTABLE /usr/bin/python3)
  endif()
  set(PYBIND11_FINDPYTHON ON)
  find_package(Python 3 QUIET COMPONENTS Interpreter Development.Module)
  if(Python_FOUND)
    find_package(pybind11 2.6 CONFIG QUIET)
  endif()
  if(pybind11_FOUND)
    add_subdirectory(python)
  endif()
endif()
