#pragma once

// The analyses of a fit as Python dicts, in report.json's names (core/pipeline/fit_report.cc):
// the automatic lambda, the self-check, the uncertainty (its sigma as a numpy array) and the
// data-quality counts.

#include "tools/python/bindings.h"

namespace wavefit::python {

/// None unless the fit chose lambda (lambda_="auto").
py::object LambdaSelectionDict(const PyFitResult& r);
/// None unless self_check > 0.
py::object SelfCheckDict(const PyFitResult& r);
/// None unless uncertainty=True.
py::object UncertaintyDict(const PyFitResult& r);
py::dict DataQualityDict(const PyFitResult& r);

}  // namespace wavefit::python
