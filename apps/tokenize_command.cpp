// meshlm tokenize: meshes -> tokens.jsonl and an S_Ratio summary per method.
#include <cstdio>
#include <iostream>
#include <numeric>

#include "apps/commands.hpp"
#include "apps/renamed_flags.hpp"
#include "apps/tokenizer_flags.hpp"
#include "core/statistics.hpp"
#include "data/prepare/tokenize_files.hpp"

namespace meshlm::cli {
namespace {

struct Options {
  std::string method = "amt";
  TokenizerOptions tokenizer;
  std::string axes = "zyx";
  std::string output;
  bool strict = false;
  std::vector<std::string> paths;
};

double mean(const std::vector<double>& v) {
  return v.empty() ? 0 : std::accumulate(v.begin(), v.end(), 0.0) / static_cast<double>(v.size());
}

int run(const Options& opt) {
  TokenizeFilesOptions o;
  o.paths = opt.paths;
  o.methods = opt.method == "all" ? tokenizer_names() : std::vector<std::string>{opt.method};
  o.tokenizer = opt.tokenizer;
  o.tokenizer.axes = parse_axis_order(opt.axes);
  o.output = opt.output;
  o.warn = [](const std::string& message) { std::cerr << "meshlm tokenize: " << message << "\n"; };
  const TokenizeFilesReport r = tokenize_files(o);

  std::printf("\nmeshes read: %zu   tokenized: %d   failed: %zu   time: %.2f s   (%.1f meshes/s)\n", r.files, r.tokenized,
              r.failures.size(), r.seconds, r.seconds > 0 ? r.tokenized / r.seconds : 0.0);
  for (const auto& f : r.failures) std::printf("  failed: %s: %s\n", f.path.c_str(), f.reason.c_str());
  std::printf("\n%-12s %8s %10s %10s %12s %14s\n", "method", "meshes", "mean S_R", "median S_R", "rt failures",
              "ms/mesh (enc+dec)");
  for (const auto& m : r.methods) {
    std::printf("%-12s %8zu %10.4f %10.4f %12d %14.4f\n", m.method.c_str(), m.s_ratios.size(), mean(m.s_ratios),
                median(m.s_ratios), m.roundtrip_failures,
                m.s_ratios.empty() ? 0.0 : 1000.0 * m.seconds / static_cast<double>(m.s_ratios.size()));
  }
  if (!opt.output.empty()) std::printf("\ntokens written to %s\n", opt.output.c_str());
  if (r.tokenized == 0) return 1;
  if (opt.strict && (!r.failures.empty() || r.roundtrip_failures() > 0)) return 1;
  return 0;
}

}  // namespace

std::function<int()> add_tokenize_command(CLI::App& app) {
  auto opt = std::make_shared<Options>();
  CLI::App* sub = app.add_subcommand("tokenize", "Tokenize meshes (files or folders, recursive) and report S_Ratio");
  sub->add_option("--method", opt->method, joined_tokenizer_names(" | ") + " | all")->capture_default_str();
  add_tokenizer_flags(sub, &opt->tokenizer);
  sub->add_option("--axes", opt->axes, "vertex sort keys, primary first (reference: zyx)")->capture_default_str();
  sub->add_option(flag_names("tokenize", "--out"), opt->output, "write one JSON object per mesh per line to this file");
  sub->add_flag("--strict", opt->strict, "exit 1 on any failed mesh or round trip");
  sub->add_option("paths", opt->paths, "mesh files or folders")->required();
  return [opt] { return run(*opt); };
}

}  // namespace meshlm::cli
