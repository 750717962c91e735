cmake_minimum_required(VERSION 3.16)
project(wavefit VERSION 0.1.0 LANGUAGES CXX)

# wavefit: smooth joint trajectories for humanoid robots from motion capture, after Ude, Atkeson
# & Riley, "Planning of joint trajectories for humanoid robots using B-spline wavelets" (2000).

option(WAVEFIT_BUILD_TESTS "Build the GoogleTest suite" ON)
option(WAVEFIT_BUILD_TOOLS "Build the wavefit command-line program" ON)
option(WAVEFIT_BUILD_BENCHMARKS "Build the Google Benchmark programs (not run by ctest)" OFF)
option(WAVEFIT_BUILD_FUZZERS "Build the libFuzzer targets (needs clang)" OFF)
option(WAVEFIT_SANITIZE "Build with -fsanitize=address,undefined" OFF)
option(BUILD_SHARED_LIBS "Build the wavefit libraries shared (OFF: static)" ON)

if(NOT CMAKE_BUILD_TYPE AND NOT CMAKE_CONFIGURATION_TYPES)
  set(CMAKE_BUILD_TYPE Release CACHE STRING "Build type" FORCE)
endif()

set(CMAKE_CXX_STANDARD 17)
set(CMAKE_CXX_STANDARD_REQUIRED ON)
set(CMAKE_CXX_EXTENSIONS OFF)
set(CMAKE_POSITION_INDEPENDENT_CODE ON)
set(CMAKE_RUNTIME_OUTPUT_DIRECTORY ${PROJECT_BINARY_DIR}/bin)
set(CMAKE_EXPORT_COMPILE_COMMANDS ON)

list(APPEND CMAKE_MODULE_PATH ${PROJECT_SOURCE_DIR}/cmake)
include(GNUInstallDirs)
include(WavefitHelpers)

find_package(Eigen3 3.3 REQUIRED NO_MODULE)
find_package(Ceres 2.1 REQUIRED)
find_package(gflags REQUIRED)
find_package(glog REQUIRED)
find_package(urdfdom REQUIRED)
find_package(nlohmann_json 3 REQUIRED)

if(WAVEFIT_SANITIZE)
  add_compile_options(-fsanitize=address,undefined -fno-omit-frame-pointer -fno-sanitize-recover=undefined)
  add_link_options(-fsanitize=address,undefined)
endif()

# Dependencies run one way: core/io (file formats and whole-file reading; Eigen, zlib), the
# ground floor, <- basis (Eigen), kinematics (Eigen, urdfdom; io to read its files) <- residuals
# <- core <- tools; inside core, fit <- analysis, setup, export, synth <- pipeline
# (core/CMakeLists.txt).
add_subdirectory(core/io)
add_subdirectory(basis)
add_subdirectory(kinematics)
add_subdirectory(residuals)
add_subdirectory(core)
if(WAVEFIT_BUILD_TOOLS)
  add_subdirectory(tools)
endif()

if(WAVEFIT_BUILD_TESTS)
  enable_testing()
  find_package(GTest REQUIRED)
  include(GoogleTest)
  add_subdirectory(tests)
endif()

include(CMakePackageConfigHelpers)
configure_package_config_file(cmake/wavefitConfig.cmake.in
  ${PROJECT_BINARY_DIR}/wavefitConfig.cmake
  INSTALL_DESTINATION ${CMAKE_INSTALL_LIBDIR}/cmake/wavefit)
write_basic_package_version_file(${PROJECT_BINARY_DIR}/wavefitConfigVersion.cmake
  COMPATIBILITY SameMinorVersion)
install(EXPORT wavefitTargets NAMESPACE wavefit:: DESTINATION ${CMAKE_INSTALL_LIBDIR}/cmake/wavefit)
install(FILES ${PROJECT_BINARY_DIR}/wavefitConfig.cmake ${PROJECT_BINARY_DIR}/wavefitConfigVersion.cmake
  DESTINATION ${CMAKE_INSTALL_LIBDIR}/cmake/wavefit)
install(DIRECTORY configs/ DESTINATION ${CMAKE_INSTALL_DATADIR}/wavefit/configs)
