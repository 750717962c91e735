#pragma once

// wavefit.fit's keywords: the option table's names (core/pipeline/option_table.h; `lambda` is
// spelled `lambda_`, and "lambda" is taken too) and the registered terms' options
// (tools/cli/term_registry.h), each value type-checked and set as the text `wavefit fit` would
// be given.

#include <string>
#include <vector>

#include "tools/python/bindings.h"

namespace wavefit::python {

/// The request of a fit of `markers` with `model` by `method`, set from `keywords`. The input
/// files are the objects' own (their paths and windows go into the report, as the command
/// line's). @throws ValueError naming the keyword for an unknown name or a bad value.
core::FitRequest FitRequestFromKeywords(const PyMarkers& markers,
                                        const PyModel& model,
                                        const py::object& method,
                                        const py::dict& keywords);

/// Every keyword fit() takes, in the table's order, then the terms' options.
std::vector<std::string> KeywordNames();

}  // namespace wavefit::python
