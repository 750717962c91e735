# wavefit::export: the files other tools read: robot motions (unitree_csv, mjlab_npz,
# opensim_mot), the viewer's data, limit mapping of the written trajectory.
wavefit_add_folder_library(export DEPS wavefit::fit)
target_link_libraries(wavefit_export PRIVATE nlohmann_json::nlohmann_json)
