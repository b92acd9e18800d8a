// report.html: the evaluation's table with intervals, its failures, and
// ground truth / generation pairs in a 3-D viewer that works offline (plain
// canvas, no downloads). Both meshes of a pair share one camera.
#pragma once

#include <string>

#include "eval/evaluator.hpp"

namespace meshlm {

std::string report_html(const EvalSummary& summary, const EvalOptions& options);

}  // namespace meshlm
