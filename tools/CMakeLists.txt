# The command-line program build/bin/wavefit. Each subcommand is one file in tools/commands/ that
# registers itself (WAVEFIT_REGISTER_COMMAND), so adding a subcommand touches no other file.
# Residual terms offered on the command line register the same way, from tools/terms/: compiled
# into the program itself, their registrations run in static and shared builds alike.
file(GLOB WAVEFIT_COMMAND_SOURCES CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/commands/*.cc)
file(GLOB WAVEFIT_TERM_SOURCES CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/terms/*.cc)
add_subdirectory(batch)
add_subdirectory(replay)
add_executable(wavefit wavefit_main.cc command.cc flags.cc term_registry.cc field_names.cc batch/options_hash.cc
  ${WAVEFIT_COMMAND_SOURCES} ${WAVEFIT_TERM_SOURCES} replay/replay_command.cc)
target_compile_options(wavefit PRIVATE ${WAVEFIT_WARNINGS})
target_include_directories(wavefit PRIVATE ${PROJECT_SOURCE_DIR})
foreach(lib io basis kinematics residuals core)
  if(TARGET wavefit_${lib})
    target_link_libraries(wavefit PRIVATE wavefit::${lib})
  endif()
endforeach()
target_link_libraries(wavefit PRIVATE wavefit_tools_batch wavefit::replay gflags glog::glog)
# The installed program finds the installed wavefit libraries beside it, wherever the prefix.
set_target_properties(wavefit PROPERTIES INSTALL_RPATH "$ORIGIN/../${CMAKE_INSTALL_LIBDIR}")
install(TARGETS wavefit RUNTIME DESTINATION ${CMAKE_INSTALL_BINDIR})

if(WAVEFIT_BUILD_BENCHMARKS)
  file(GLOB WAVEFIT_BENCH_DIRS CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/bench/CMakeLists.txt)
  if(WAVEFIT_BENCH_DIRS)
    add_subdirectory(bench)
  endif()
endif()
if(WAVEFIT_BUILD_FUZZERS)
  file(GLOB WAVEFIT_FUZZ_DIRS CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/fuzz/CMakeLists.txt)
  if(WAVEFIT_FUZZ_DIRS)
    add_subdirectory(fuzz)
  endif()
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
