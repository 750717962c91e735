# wavefit::pipeline: one whole fit request, from the files to the outputs: the command line, the
# Python module, the batch and the benches all run it.
wavefit_add_folder_library(pipeline DEPS wavefit::fit wavefit::analysis wavefit::setup wavefit::export wavefit::synth wavefit::robot)
target_link_libraries(wavefit_pipeline PRIVATE nlohmann_json::nlohmann_json)
