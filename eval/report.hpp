// Writes an evaluation's folder: samples.csv (one row per sample),
// summary.json, summary.md (the paper's Table 1 columns with intervals and
// condition accuracy) and report.html (see report_html.hpp).
#pragma once

#include <cstddef>
#include <string>

#include "eval/evaluator.hpp"

namespace meshlm {

// meshes/<stem>.gt.obj and .gen.obj of sample `index`: the uid made safe as
// a file name, plus the index (uids need not be unique across sources).
std::string sample_file_stem(const std::string& uid, std::size_t index);

void write_eval_report(const EvalSummary& summary, const EvalOptions& options);

// A summary's mean `name` (times `scale`) with its interval, "mean [lo, hi]".
std::string summary_cell(const EvalSummary& s, const std::string& name, double mean, double scale, int precision);

// The Markdown table row of a summary: | name | CD | ECD | NC | #V | #F |
// V_Ratio | F_Ratio | S_Ratio | Perplexity | Condition accuracy |, CD and
// ECD x 10^-2.
std::string table1_header();
// summary.md's table of CD's two directions and the connectivity shares
// (generation, retrieval, ground truth), and its line of the paired
// comparison with retrieval.
std::string split_table(const EvalSummary& s);
std::string paired_line(const PairedDifference& p);
std::string table1_row(const std::string& name, const EvalSummary& s);

}  // namespace meshlm
