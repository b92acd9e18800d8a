// bpt's design choices measured on a folder of meshes: S_Ratio (mean and
// median), round-trip failures and time for each reference count, block
// size, centre rule and orientation setting, beside amt on the same files.
//   build/bench/bpt_choices corpus/meshes [bins]
#include <cstdio>
#include <numeric>
#include <string>

#include "core/error.hpp"
#include "core/statistics.hpp"
#include "data/prepare/tokenize_files.hpp"

using namespace meshlm;

namespace {

void row(const std::string& label, const TokenizeFilesOptions& options) {
  const TokenizeFilesReport r = tokenize_files(options);
  const MethodSummary& m = r.methods.at(0);
  const double mean = m.s_ratios.empty() ? 0 : std::accumulate(m.s_ratios.begin(), m.s_ratios.end(), 0.0) / m.s_ratios.size();
  std::printf("%-64s %6zu %9.4f %9.4f %6d %8.4f\n", label.c_str(), m.s_ratios.size(), mean, median(m.s_ratios),
              m.roundtrip_failures, 1e3 * m.seconds / std::max<std::size_t>(1, m.s_ratios.size()));
  std::fflush(stdout);
}

}  // namespace

int main(int argc, char** argv) {
  if (argc < 2) {
    std::fprintf(stderr, "usage: %s MESH_FOLDER [bins]\n", argv[0]);
    return 2;
  }
  try {
    const int bins = argc > 2 ? std::stoi(argv[2]) : 128;
    TokenizeFilesOptions o;
    o.paths = {argv[1]};
    o.tokenizer.bins = bins;
    std::printf("%-64s %6s %9s %9s %6s %8s\n", "variant", "meshes", "mean S_R", "med S_R", "rt err", "ms/mesh");
    o.methods = {"amt"};
    row("amt", o);
    o.methods = {"bpt"};
    using Rule = TokenizerOptions::BptCentre;
    const std::pair<Rule, const char*> rules[] = {
        {Rule::kMostFaces, "vertex with most faces left"}, {Rule::kRingMostFaces, "previous ring's vertex with most faces left"}, {Rule::kLowest, "lowest vertex"}};
    for (bool oriented : {true, false}) {
      for (const auto& [rule, name] : rules) {
        o.tokenizer.bpt_centre = rule;
        o.tokenizer.bpt_oriented = oriented;
        o.tokenizer.bpt_block = 16;
        row(std::string("bpt block 16, ") + name + (oriented ? ", oriented" : ""), o);
      }
    }
    o.tokenizer = TokenizerOptions{};
    o.tokenizer.bins = bins;
    for (int refs : {0, 8, 16, 64}) {
      o.tokenizer.bpt_refs = refs;
      row("bpt " + std::to_string(refs) + " references, defaults otherwise", o);
    }
    o.tokenizer = TokenizerOptions{};
    o.tokenizer.bins = bins;
    for (int block : {4, 8, 32}) {
      o.tokenizer.bpt_block = block;
      row("bpt block " + std::to_string(block) + ", defaults otherwise", o);
    }
  } catch (const Error& e) {
    std::fprintf(stderr, "error: %s\n", e.what());
    return 1;
  }
  return 0;
}
