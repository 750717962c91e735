# The parts of `wavefit batch` that need no process or flag machinery (the manifest parser and
# the summaries), as a library of their own so they are tested (and can be fuzzed) alone.
add_library(wavefit_tools_batch STATIC manifest.cc summary.cc)
target_compile_features(wavefit_tools_batch PUBLIC cxx_std_17)
target_compile_options(wavefit_tools_batch PRIVATE ${WAVEFIT_WARNINGS})
target_include_directories(wavefit_tools_batch PUBLIC ${PROJECT_SOURCE_DIR})
target_link_libraries(wavefit_tools_batch PUBLIC wavefit::io PRIVATE nlohmann_json::nlohmann_json)
