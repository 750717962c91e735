# Google Benchmark programs (not run by ctest; tools/bench/bench.sh runs them and prints one table).
find_package(benchmark REQUIRED)
foreach(name bench_basis bench_kinematics bench_fit)
  add_executable(${name} ${name}.cc)
  target_compile_options(${name} PRIVATE ${WAVEFIT_WARNINGS})
  target_include_directories(${name} PRIVATE ${PROJECT_SOURCE_DIR})
  target_link_libraries(${name} PRIVATE wavefit::core benchmark::benchmark)
  target_compile_definitions(${name} PRIVATE WAVEFIT_SOURCE_DIR="${PROJECT_SOURCE_DIR}")
endforeach()

# The trust numbers (auto lambda against a truth grid, uncertainty coverage): a plain program
# printing tables, run by hand (minutes of fits).
add_executable(bench_trust bench_trust.cc)
target_compile_options(bench_trust PRIVATE ${WAVEFIT_WARNINGS})
target_include_directories(bench_trust PRIVATE ${PROJECT_SOURCE_DIR})
target_link_libraries(bench_trust PRIVATE wavefit::core gflags nlohmann_json::nlohmann_json)
target_compile_definitions(bench_trust PRIVATE WAVEFIT_SOURCE_DIR="${PROJECT_SOURCE_DIR}")
