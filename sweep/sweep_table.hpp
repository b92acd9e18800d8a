// The sweep's results table: a row per variant, the sampling floor of the
// eval sets they used, and reference rows (a paper's numbers) under them.
#pragma once

#include <string>
#include <vector>

#include "sweep/sweep.hpp"

namespace meshlm {

// Markdown: variants, then one floor row per distinct eval set floor, then
// the reference rows and a line naming their source.
std::string sweep_table_markdown(const std::vector<SweepRow>& rows, const SweepReference& reference);

// CSV of the variants alone, plain units (CD and ECD not scaled).
std::string sweep_table_csv(const std::vector<SweepRow>& rows);

}  // namespace meshlm
