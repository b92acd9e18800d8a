// `meshlm tokenize`'s work: mesh files -> token records per method, with
// round-trip checks and S_Ratio statistics.
#pragma once

#include <functional>
#include <string>
#include <vector>

#include "data/io/mesh_files.hpp"
#include "data/tokenizers/tokenizer.hpp"

namespace meshlm {

struct TokenizeFilesOptions {
  std::vector<std::string> paths;    // files and folders (searched recursively)
  std::vector<std::string> methods;  // tokenizer names
  TokenizerOptions tokenizer;
  std::string output;  // JSONL of every record, written atomically; "" for none
  // Called for each file or method that fails and each round trip that does
  // not hold, as it is found (the command prints them).
  std::function<void(const std::string&)> warn = [](const std::string&) {};
};

struct MethodSummary {
  std::string method;
  std::vector<double> s_ratios;  // one per tokenized mesh
  int roundtrip_failures = 0;
  double seconds = 0;  // encode + decode
};

struct TokenizeFilesReport {
  std::size_t files = 0;
  int tokenized = 0;  // files every method encoded
  std::vector<PathProblem> failures;
  std::vector<MethodSummary> methods;
  double seconds = 0;
  int roundtrip_failures() const;
};

// Every core tokenizes files in chunks; records are reported and written in
// file order, so the output equals one thread's.
TokenizeFilesReport tokenize_files(const TokenizeFilesOptions& options);

}  // namespace meshlm
