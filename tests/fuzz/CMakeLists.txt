# The fuzzers' regression inputs (tools/fuzz/regressions/<fuzzer>/) and seeds
# (tools/fuzz/seeds/<fuzzer>/) through the fuzzers' own entry points, in the plain build (gcc, no
# libFuzzer): each fuzzer source is linked with fuzz_regressions_test.cc, which feeds it every file.
set(WAVEFIT_FUZZ_DIR ${PROJECT_SOURCE_DIR}/tools/fuzz)
foreach(name c3d trc marker_map marker_set trajectory_json manifest contact_schedule npz)
  set(deps wavefit::io)
  if(name STREQUAL "manifest")
    if(NOT TARGET wavefit_tools_batch)
      continue()
    endif()
    set(deps wavefit_tools_batch)
  endif()
  if(name STREQUAL "contact_schedule")
    set(deps wavefit::residuals)
  endif()
  if(name STREQUAL "trajectory_json")
    set(deps wavefit::fit)
  endif()
  wavefit_add_test(fuzz_${name}_regressions
    SOURCES ${CMAKE_CURRENT_SOURCE_DIR}/fuzz_regressions_test.cc ${WAVEFIT_FUZZ_DIR}/${name}_fuzzer.cc
    DEPS ${deps})
  target_compile_definitions(fuzz_${name}_regressions PRIVATE
    WAVEFIT_FUZZ_INPUT_DIRS="${WAVEFIT_FUZZ_DIR}/regressions/${name}:${WAVEFIT_FUZZ_DIR}/seeds/${name}")
endforeach()
