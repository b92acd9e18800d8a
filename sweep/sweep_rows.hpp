// A sweep's rows, read back from the folders its children left (runs/<run>/
// done.json and metrics.jsonl, variants/<name>/summary.json), and its
// results.md / results.csv.
#pragma once

#include <filesystem>
#include <string>
#include <vector>

#include "sweep/sweep.hpp"

namespace meshlm {

// One row per variant; a variant without its files gets a row (ok = false)
// naming what is missing, and a line in `failures`.
std::vector<SweepRow> collect_rows(const SweepConfig& c, const std::filesystem::path& out,
                                   const std::vector<std::string>& run_of_variant, std::vector<std::string>* failures);

// results.md (the table, then `footer`) and results.csv in `out`.
void write_tables(const SweepConfig& c, const std::filesystem::path& out, const std::vector<SweepRow>& rows,
                  const std::string& footer);

}  // namespace meshlm
