# Shared test helpers: paths to the shared data and to the source tree.
add_library(wavefit_test_support INTERFACE)
target_include_directories(wavefit_test_support INTERFACE ${PROJECT_SOURCE_DIR})
get_filename_component(WAVEFIT_SHARED_DATA_DIR ${PROJECT_SOURCE_DIR}/../shared/data ABSOLUTE)
target_compile_definitions(wavefit_test_support INTERFACE
  WAVEFIT_SOURCE_DIR="${PROJECT_SOURCE_DIR}"
  WAVEFIT_SHARED_DATA_DIR="${WAVEFIT_SHARED_DATA_DIR}"
  WAVEFIT_BIN_DIR="${PROJECT_BINARY_DIR}/bin")

add_subdirectory(io)
add_subdirectory(basis)
add_subdirectory(kinematics)
add_subdirectory(residuals)
add_subdirectory(core)
add_subdirectory(tools)
add_subdirectory(replay)
add_subdirectory(fuzz)

# The Python bindings' pytest suite, when the module is built (tools/python/).
if(TARGET _wavefit)
  add_subdirectory(${PROJECT_SOURCE_DIR}/tools/python/tests ${CMAKE_CURRENT_BINARY_DIR}/python)
endif()
