# core/: the libraries above the model and residual layers, each in its own folder, depending one
# way: fit <- analysis, setup, export, synth <- robot (on fit and analysis) <- pipeline (io, the ground floor, is added first from
# the top level). wavefit::core is all of them, for applications that want everything.
add_subdirectory(fit)
add_subdirectory(analysis)
add_subdirectory(setup)
add_subdirectory(export)
add_subdirectory(synth)
add_subdirectory(robot)
add_subdirectory(pipeline)

add_library(wavefit_core INTERFACE)
add_library(wavefit::core ALIAS wavefit_core)
set_target_properties(wavefit_core PROPERTIES EXPORT_NAME core)
target_link_libraries(wavefit_core INTERFACE wavefit::pipeline)
install(TARGETS wavefit_core EXPORT wavefitTargets)
