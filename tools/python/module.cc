// The wavefit Python extension (_wavefit): the library's models, captures, fits and writers with
// numpy arrays in and out. The Python package tools/python/wavefit/ wraps it; users import that.
// Each subject binds itself (tools/python/bindings.h).

#include "tools/python/bindings.h"

PYBIND11_MODULE(_wavefit, m) {
  using namespace wavefit::python;
  m.doc() = "wavefit: smooth joint trajectories for humanoid robots from marker data (C++ core).";
  BindModel(m);
  BindMarkers(m);
  BindTrajectory(m);
  BindFitResult(m);
  BindFit(m);
}
