# wavefit::common: the ground floor, below every other library (standard library only): reading
# whole files, so that kinematics and residuals read theirs with the same code as core's readers.
wavefit_add_library(common SOURCES read_file.cc read_file.h)
