# libFuzzer targets for wavefit's file readers (C3D, TRC, marker-map CSV, marker-set CSV,
# coefficients.json, contact schedule CSV), built with clang under AddressSanitizer and UBSan. Two ways in:
#   * from the top level: cmake -S . -B build-fuzz -DCMAKE_CXX_COMPILER=clang++ -DWAVEFIT_BUILD_FUZZERS=ON
#     (tools/CMakeLists.txt adds this folder), then build the *_fuzzer targets only;
#   * standalone, needing only Eigen, glog and nlohmann-json (what .ci/run uses, so the fuzzers do
#     not depend on the rest of the tree building): cmake -S tools/fuzz -B build-fuzz -DCMAKE_CXX_COMPILER=clang++
# The readers are compiled again here (wavefit_io_fuzz; basis/ and core/trajectory*.cc in
# wavefit_trajectory_fuzz) with coverage instrumentation for libFuzzer.
# regressions/<fuzzer>/ holds the inputs of past findings: `<fuzzer> regressions/<fuzzer>/*` runs
# them once each; tests/fuzz runs them through the same entry points in the plain build.
if(CMAKE_SOURCE_DIR STREQUAL CMAKE_CURRENT_SOURCE_DIR)
  cmake_minimum_required(VERSION 3.16)
  project(wavefit_fuzz LANGUAGES CXX)
  set(CMAKE_CXX_STANDARD 17)
  set(CMAKE_CXX_STANDARD_REQUIRED ON)
  set(CMAKE_CXX_EXTENSIONS OFF)
  if(NOT CMAKE_BUILD_TYPE)
    set(CMAKE_BUILD_TYPE RelWithDebInfo CACHE STRING "Build type" FORCE)
  endif()
  set(CMAKE_RUNTIME_OUTPUT_DIRECTORY ${PROJECT_BINARY_DIR}/bin)
  find_package(Eigen3 3.3 REQUIRED NO_MODULE)
  find_package(glog REQUIRED)
  find_package(nlohmann_json 3 REQUIRED)
  get_filename_component(WAVEFIT_FUZZ_ROOT ${CMAKE_CURRENT_SOURCE_DIR}/../.. ABSOLUTE)
else()
  set(WAVEFIT_FUZZ_ROOT ${PROJECT_SOURCE_DIR})
endif()

if(NOT CMAKE_CXX_COMPILER_ID MATCHES "Clang")
  message(WARNING "wavefit fuzzers need clang (-DCMAKE_CXX_COMPILER=clang++); not building them")
  return()
endif()

set(WAVEFIT_FUZZ_SANITIZERS -fsanitize=address,undefined -fno-sanitize-recover=undefined -fno-omit-frame-pointer)

file(GLOB WAVEFIT_FUZZ_IO_SOURCES CONFIGURE_DEPENDS ${WAVEFIT_FUZZ_ROOT}/core/io/*.cc
  ${WAVEFIT_FUZZ_ROOT}/core/io/internal/*.cc)
add_library(wavefit_io_fuzz STATIC ${WAVEFIT_FUZZ_IO_SOURCES})
target_include_directories(wavefit_io_fuzz PUBLIC ${WAVEFIT_FUZZ_ROOT})
target_link_libraries(wavefit_io_fuzz PUBLIC Eigen3::Eigen)
target_compile_features(wavefit_io_fuzz PUBLIC cxx_std_17)
target_compile_options(wavefit_io_fuzz PUBLIC ${WAVEFIT_FUZZ_SANITIZERS} -g -Wall -Wextra)
target_compile_options(wavefit_io_fuzz PRIVATE -fsanitize=fuzzer-no-link)
target_link_options(wavefit_io_fuzz PUBLIC -fsanitize=address,undefined)

file(GLOB WAVEFIT_FUZZ_BASIS_SOURCES CONFIGURE_DEPENDS ${WAVEFIT_FUZZ_ROOT}/basis/*.cc)
add_library(wavefit_trajectory_fuzz STATIC ${WAVEFIT_FUZZ_BASIS_SOURCES} ${WAVEFIT_FUZZ_ROOT}/core/fit/trajectory.cc
  ${WAVEFIT_FUZZ_ROOT}/core/fit/blend.cc
  ${WAVEFIT_FUZZ_ROOT}/core/fit/trajectory_json.cc)
target_link_libraries(wavefit_trajectory_fuzz PUBLIC wavefit_io_fuzz glog::glog PRIVATE nlohmann_json::nlohmann_json)
target_compile_options(wavefit_trajectory_fuzz PRIVATE -fsanitize=fuzzer-no-link)

foreach(name c3d trc marker_map marker_set trajectory_json manifest contact_schedule npz)
  add_executable(${name}_fuzzer ${CMAKE_CURRENT_SOURCE_DIR}/${name}_fuzzer.cc)
  target_compile_options(${name}_fuzzer PRIVATE -fsanitize=fuzzer)
  target_link_options(${name}_fuzzer PRIVATE -fsanitize=fuzzer)
  target_link_libraries(${name}_fuzzer PRIVATE wavefit_io_fuzz)
endforeach()
target_link_libraries(trajectory_json_fuzzer PRIVATE wavefit_trajectory_fuzz)
target_sources(manifest_fuzzer PRIVATE ${WAVEFIT_FUZZ_ROOT}/tools/cli/batch/manifest.cc)
target_sources(contact_schedule_fuzzer PRIVATE ${WAVEFIT_FUZZ_ROOT}/residuals/contact_schedule.cc)
# The npz reader inflates deflated members with zlib.
find_package(ZLIB REQUIRED)
target_link_libraries(npz_fuzzer PRIVATE ZLIB::ZLIB)
