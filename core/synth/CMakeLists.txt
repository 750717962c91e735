# wavefit::synth: synthetic captures with a known ground truth (the benches' and tests' clips).
wavefit_add_folder_library(synth DEPS wavefit::fit nlohmann_json::nlohmann_json)
