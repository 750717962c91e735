# wavefit::robot: a fit on a model scaled to the performer, re-solved on the unscaled robot in a
# world with the floor at z = 0 (the motion the robot executes), and its fidelity to the first fit.
wavefit_add_folder_library(robot DEPS wavefit::fit wavefit::analysis)
