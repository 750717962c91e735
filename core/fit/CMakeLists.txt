# wavefit::fit: the fit engine: the BasisProblem (markers, prior and terms as Ceres cost functions
# over the wavelet coefficients), the adaptive loop, per-frame IK, windows, trajectories and their
# files, and the model and capture files a fit reads. An application with a residual term of its
# own needs this library alone.
wavefit_add_folder_library(fit DEPS wavefit::io wavefit::basis wavefit::kinematics wavefit::residuals Ceres::ceres)
target_link_libraries(wavefit_fit PRIVATE nlohmann_json::nlohmann_json)
