// wavefit.fit: the whole fit of `wavefit fit` (core/pipeline/fit_pipeline.h) on a Markers and a
// Model, with the keywords of fit_keywords.h. The GIL is released while the pipeline runs; the
// progress callback takes it back.

#include <pybind11/stl.h>

#include <thread>

#include "tools/cli/term_registry.h"
#include "tools/python/fit_keywords.h"

namespace wavefit::python {
namespace {

// Thrown through the library from a callback when Python raised (or Ctrl-C came): the fit
// unwinds between rounds (its state is all RAII) and the Python error is raised afterwards.
struct ProgressRaised {};

std::string NoteKindName(core::NoteKind kind) {
  switch (kind) {
    case core::NoteKind::kProgress:
      return "progress";
    case core::NoteKind::kRemark:
      return "remark";
    case core::NoteKind::kWarning:
      return "warning";
  }
  return "remark";
}

// What the pipeline tells a Python fit. Rounds go to `progress` as they end, each after a look
// for a pending signal, so Ctrl-C stops the fit between rounds. Windows solved in parallel
// (num_threads > 1) run their rounds on worker threads, where nothing may be thrown: their rounds
// are given when the window is taken in, on the fit's thread, and an error there waits for the
// fit to end.
class FitEvents {
 public:
  FitEvents(const py::object& progress, int num_threads, PyFitResult* out)
      : progress_(progress), num_threads_(num_threads), out_(out) {}

  core::FitPipelineEvents Events() {
    core::FitPipelineEvents events;
    events.on_round = [this](const core::RoundSummary& round) { Round(round); };
    events.on_window = [this](const core::WindowSummary& window, int num_windows, double) {
      Window(window, num_windows);
    };
    events.on_note = [this](const std::string& line, core::NoteKind kind) {
      out_->notes.emplace_back(NoteKindName(kind), line);
    };
    events.on_summary = [this](const std::string& line) {
      out_->notes.emplace_back("summary", line);
    };
    return events;
  }

  /// With the GIL: the error a callback raised, if any.
  void Raise() {
    if (raised_) throw std::move(*raised_);
  }

 private:
  void Round(const core::RoundSummary& round) {
    if (std::this_thread::get_id() != fit_thread_) return;
    if (!Deliver(round, window_)) throw ProgressRaised();
    ++delivered_;
  }

  // The pipeline fits into out_->fit.fit: a window's rounds are there when it is taken in.
  void Window(const core::WindowSummary& window, int num_windows) {
    const std::vector<core::RoundSummary>& rounds = out_->fit.fit.rounds;
    bool ok = true;
    for (; ok && delivered_ < rounds.size(); ++delivered_)
      ok = Deliver(rounds[delivered_], window.index);
    if (ok) ok = Deliver(nullptr, window.index);
    window_ = window.index + 1;
    if (!ok && std::min(num_threads_, num_windows) <= 1) throw ProgressRaised();
  }

  // progress(round) (none for a null round) after a look for signals. @returns false when
  // Python raised (the error kept).
  bool Deliver(const core::RoundSummary* round, int window) {
    if (raised_) return false;
    py::gil_scoped_acquire gil;
    try {
      if (PyErr_CheckSignals() != 0) throw py::error_already_set();
      if (round != nullptr && !progress_.is_none()) progress_(RoundDict(*round, window));
      return true;
    } catch (py::error_already_set& e) {
      raised_ = std::make_unique<py::error_already_set>(std::move(e));
      return false;
    }
  }
  bool Deliver(const core::RoundSummary& round, int window) { return Deliver(&round, window); }

  const py::object& progress_;
  const int num_threads_;
  PyFitResult* const out_;
  const std::thread::id fit_thread_ = std::this_thread::get_id();
  int window_ = 0;
  size_t delivered_ = 0;
  std::unique_ptr<py::error_already_set> raised_;
};

std::shared_ptr<PyFitResult> Fit(const PyMarkers& markers,
                                 const PyModel& model,
                                 const py::object& method,
                                 const py::object& progress,
                                 const py::dict& keywords) {
  if (!markers.data || !model.model) ThrowValue("markers and model must be wavefit objects");
  if (!progress.is_none() && !PyCallable_Check(progress.ptr())) {
    ThrowValue("progress must be callable or None, got " + Repr(progress));
  }
  auto out = std::make_shared<PyFitResult>();
  out->request = FitRequestFromKeywords(markers, model, method, keywords);
  FitEvents events(progress, out->request.fit.solver.num_threads, out.get());
  const core::FitPipelineEvents pipeline_events = events.Events();
  // The pipeline gives a windowed fit's windows, not its rounds; the fit's own callback gives
  // them all. Only this copy holds it: the result outlives the events.
  core::FitRequest request = out->request;
  request.fit.on_round = pipeline_events.on_round;
  const core::FitPipelineInputs inputs{model.model.get(), markers.data.get()};
  bool ok = false;
  std::string error;
  {
    py::gil_scoped_release release;
    try {
      ok = core::RunFitPipeline(request, inputs, pipeline_events, "", &out->fit, &error);
    } catch (const ProgressRaised&) {
    }
  }
  out->fit.options.on_round = nullptr;
  events.Raise();
  if (!ok) ThrowValue(error);
  return out;
}

py::list RegisteredTerms() {
  py::list terms;
  for (const auto& term : tools::RegisteredTerms()) {
    py::list flags;
    for (const auto& flag : term.flags) {
      flags.append(py::dict(py::arg("name") = flag.name,
                            py::arg("default") = flag.default_value,
                            py::arg("help") = flag.help));
    }
    terms.append(py::dict(py::arg("name") = term.name,
                          py::arg("summary") = term.summary,
                          py::arg("options") = flags));
  }
  return terms;
}

}  // namespace

void BindFit(py::module_& m) {
  m.def("fit",
        &Fit,
        py::arg("markers"),
        py::arg("model"),
        py::arg("method") = "wavelet",
        py::arg("progress") = py::none(),
        py::arg("options") = py::dict());
  m.def("option_names", &KeywordNames);
  m.def("registered_terms", &RegisteredTerms);
}

}  // namespace wavefit::python
