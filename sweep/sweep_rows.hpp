// A sweep's rows, read back from the folders its children left (runs/<run>/
// done.json and metrics.jsonl, variants/<name>/summary.json), and its
// results.md / results.csv.
#pragma once

#include <filesystem>
#include <string>
#include <utility>
#include <vector>

#include "sweep/sweep.hpp"

namespace meshlm {

// One row per variant; a variant without its files gets a row (ok = false)
// whose error names what is missing.
std::vector<SweepRow> collect_rows(const SweepConfig& c, const std::filesystem::path& out,
                                   const std::vector<std::string>& run_of_variant);

// out/probes.svg: the probe curves (runs/<run>/probe.jsonl) of the rows'
// runs, one curve a run, so a reader compares them against training hours.
// False, and no file, when no run has probed yet.
bool write_probe_comparison(const std::filesystem::path& out, const std::vector<SweepRow>& rows);

// results.md (the table, then `footer`) and results.csv in `out`, each
// evaluated variant's TensorBoard scalars (write_eval_events) and
// probes.svg (write_probe_comparison).
void write_tables(const SweepConfig& c, const std::filesystem::path& out, const std::vector<SweepRow>& rows,
                  const std::string& footer);

// A row's evaluation as TensorBoard scalars (eval/cd, eval/condition_accuracy,
// ...), the finite ones.
std::vector<std::pair<std::string, double>> eval_scalars(const SweepRow& row);

// variants/<name>/events.out.tfevents.*: the row's eval_scalars at the run's
// last step, so `tensorboard --logdir OUT` shows each variant's training
// curves (runs/<run>) beside its evaluation (variants/<name>).
void write_eval_events(const std::string& eval_dir, const SweepRow& row);

}  // namespace meshlm
