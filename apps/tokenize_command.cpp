// meshlm tokenize: meshes -> tokens.jsonl and an S_Ratio summary per method.
#include <algorithm>
#include <chrono>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <iostream>
#include <numeric>

#include "apps/commands.hpp"
#include "core/atomic_file.hpp"
#include "core/error.hpp"
#include "core/parallel_for.hpp"
#include "core/statistics.hpp"
#include "data/io/load_quantized.hpp"
#include "data/io/mesh_files.hpp"
#include "data/io/token_jsonl.hpp"
#include "data/mesh/triangle_set.hpp"
#include "data/tokenizers/tokenizer.hpp"

namespace meshlm::cli {
namespace {

struct Options {
  std::string method = "amt";
  int bins = 128;
  std::string axes = "zyx";
  std::string output;
  bool strict = false;
  std::vector<std::string> paths;
};

struct MethodStats {
  std::vector<double> ratios;
  int roundtrip_failures = 0;
  double seconds = 0;
};

double mean(const std::vector<double>& v) {
  return v.empty() ? 0 : std::accumulate(v.begin(), v.end(), 0.0) / static_cast<double>(v.size());
}

int run(const Options& opt) {
  TokenizerOptions topt;
  topt.bins = opt.bins;
  topt.axes = parse_axis_order(opt.axes);
  std::vector<std::string> methods = opt.method == "all" ? tokenizer_names() : std::vector<std::string>{opt.method};
  std::vector<std::unique_ptr<Tokenizer>> tokenizers;
  for (const auto& m : methods) tokenizers.push_back(make_tokenizer(m, topt));

  std::ofstream out;
  const std::string tmp_output = temporary_path_for(opt.output).string();
  if (!opt.output.empty()) {
    out.open(tmp_output);
    MESHLM_CHECK(out.good(), opt.output << ": cannot open for writing");
  }

  std::vector<PathProblem> failures;
  const std::vector<std::string> files = collect_mesh_files(opt.paths, &failures);
  std::vector<MethodStats> stats(methods.size());
  int tokenized = 0;
  const auto start = std::chrono::steady_clock::now();
  // Files are tokenized by every core in chunks, then reported and written
  // in their order: the output is the same as one thread's.
  struct MethodResult {
    TokenRecord record;
    std::string error;
    double seconds = 0;
  };
  struct FileResult {
    QuantizedMesh mesh;
    std::string load_error;
    std::vector<MethodResult> methods;
  };
  auto tokenize_file = [&](const std::string& file, FileResult* r) {
    try {
      r->mesh = load_quantized(file, opt.bins);
    } catch (const Error& e) {
      r->load_error = e.what();
      return;
    }
    r->methods.resize(tokenizers.size());
    for (std::size_t m = 0; m < tokenizers.size(); ++m) {
      const auto t0 = std::chrono::steady_clock::now();
      MethodResult& mr = r->methods[m];
      try {
        const Encoded enc = tokenizers[m]->encode(r->mesh);
        bool roundtrip = false;
        try {
          roundtrip = same_triangles(tokenizers[m]->decode(enc.tokens), r->mesh);
        } catch (const DecodeError&) {
        }
        mr.record.tokens = enc.tokens;
        mr.record.roundtrip = roundtrip;
      } catch (const Error& e) {
        mr.error = e.what();
      }
      mr.seconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
    }
  };
  constexpr std::size_t kChunk = 256;
  for (std::size_t first = 0; first < files.size(); first += kChunk) {
    const std::size_t count = std::min(kChunk, files.size() - first);
    std::vector<FileResult> results(count);
    parallel_for(count, 0, [&](std::size_t i) { tokenize_file(files[first + i], &results[i]); });
    for (std::size_t i = 0; i < count; ++i) {
      const std::string& file = files[first + i];
      FileResult& r = results[i];
      if (!r.load_error.empty()) {
        failures.push_back({file, r.load_error});
        std::cerr << "meshlm tokenize: skipped " << r.load_error << "\n";
        continue;
      }
      bool ok = true;
      for (std::size_t m = 0; m < tokenizers.size(); ++m) {
        MethodResult& mr = r.methods[m];
        if (!mr.error.empty()) {
          failures.push_back({file, methods[m] + ": " + mr.error});
          std::cerr << "meshlm tokenize: " << file << ": " << methods[m] << ": " << mr.error << "\n";
          ok = false;
          continue;
        }
        TokenRecord& record = mr.record;
        stats[m].seconds += mr.seconds;
        record.name = std::filesystem::path(file).filename().string();
        if (methods.size() > 1) record.method = methods[m];
        record.vertices = r.mesh.vertices.rows();
        record.faces = r.mesh.faces.rows();
        record.s_ratio = static_cast<double>(record.tokens.size()) / (9.0 * static_cast<double>(r.mesh.faces.rows()));
        stats[m].ratios.push_back(record.s_ratio);
        if (!record.roundtrip) {
          ++stats[m].roundtrip_failures;
          std::cerr << "meshlm tokenize: " << file << ": " << methods[m] << " round trip FAILED\n";
        }
        if (out.is_open()) out << to_jsonl_line(record) << '\n';
      }
      if (ok) ++tokenized;
    }
  }
  const double elapsed = std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
  if (out.is_open()) {
    out.close();
    MESHLM_CHECK(!out.fail(), opt.output << ": write failed");
    move_into_place(tmp_output, opt.output);
  }

  std::printf("\nmeshes read: %zu   tokenized: %d   failed: %zu   time: %.2f s   (%.1f meshes/s)\n", files.size(),
              tokenized, failures.size(), elapsed, elapsed > 0 ? tokenized / elapsed : 0.0);
  for (const auto& f : failures) std::printf("  failed: %s: %s\n", f.path.c_str(), f.reason.c_str());
  std::printf("\n%-12s %8s %10s %10s %12s %14s\n", "method", "meshes", "mean S_R", "median S_R", "rt failures",
              "ms/mesh (enc+dec)");
  for (std::size_t m = 0; m < methods.size(); ++m) {
    const auto& s = stats[m];
    std::printf("%-12s %8zu %10.4f %10.4f %12d %14.4f\n", methods[m].c_str(), s.ratios.size(), mean(s.ratios),
                median(s.ratios), s.roundtrip_failures,
                s.ratios.empty() ? 0.0 : 1000.0 * s.seconds / static_cast<double>(s.ratios.size()));
  }
  if (!opt.output.empty()) std::printf("\ntokens written to %s\n", opt.output.c_str());
  int round_failures = 0;
  for (const auto& s : stats) round_failures += s.roundtrip_failures;
  if (tokenized == 0) return 1;
  if (opt.strict && (!failures.empty() || round_failures > 0)) return 1;
  return 0;
}

}  // namespace

std::function<int()> add_tokenize_command(CLI::App& app) {
  auto opt = std::make_shared<Options>();
  CLI::App* sub = app.add_subcommand("tokenize", "Tokenize meshes (files or folders, recursive) and report S_Ratio");
  sub->add_option("--method", opt->method, "naive | unsort | polygen_amt | amt | amt_swap | all")->capture_default_str();
  sub->add_option("--bins", opt->bins, "quantization bins per axis")->capture_default_str()->check(CLI::Range(2, 1 << 20));
  sub->add_option("--axes", opt->axes, "vertex sort keys, primary first (reference: zyx)")->capture_default_str();
  sub->add_option("--output", opt->output, "write one JSON object per mesh per line to this file");
  sub->add_flag("--strict", opt->strict, "exit 1 on any failed mesh or round trip");
  sub->add_option("paths", opt->paths, "mesh files or folders")->required();
  return [opt] { return run(*opt); };
}

}  // namespace meshlm::cli
