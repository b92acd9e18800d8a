#include "data/prepare/tokenize_files.hpp"

#include <algorithm>
#include <chrono>
#include <filesystem>
#include <fstream>
#include <memory>
#include <optional>

#include "core/atomic_file.hpp"
#include "core/error.hpp"
#include "core/parallel_for.hpp"
#include "data/io/load_quantized.hpp"
#include "data/io/token_jsonl.hpp"
#include "data/mesh/triangle_set.hpp"

namespace meshlm {

namespace {

using Clock = std::chrono::steady_clock;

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

FileResult tokenize_file(const std::string& file, int bins, const std::vector<std::unique_ptr<Tokenizer>>& tokenizers) {
  FileResult r;
  try {
    r.mesh = load_quantized(file, bins);
  } catch (const Error& e) {
    r.load_error = e.what();
    return r;
  }
  r.methods.resize(tokenizers.size());
  for (std::size_t m = 0; m < tokenizers.size(); ++m) {
    const auto t0 = Clock::now();
    MethodResult& mr = r.methods[m];
    try {
      const Encoded enc = tokenizers[m]->encode(r.mesh);
      bool roundtrip = false;
      try {
        roundtrip = same_triangles(tokenizers[m]->decode(enc.tokens), r.mesh);
      } catch (const DecodeError&) {
      }
      mr.record.tokens = enc.tokens;
      mr.record.roundtrip = roundtrip;
    } catch (const Error& e) {
      mr.error = e.what();
    }
    mr.seconds = std::chrono::duration<double>(Clock::now() - t0).count();
  }
  return r;
}

}  // namespace

int TokenizeFilesReport::roundtrip_failures() const {
  int n = 0;
  for (const auto& m : methods) n += m.roundtrip_failures;
  return n;
}

TokenizeFilesReport tokenize_files(const TokenizeFilesOptions& o) {
  std::vector<std::unique_ptr<Tokenizer>> tokenizers;
  for (const auto& m : o.methods) tokenizers.push_back(make_tokenizer(m, o.tokenizer));
  TokenizeFilesReport report;
  for (const auto& m : o.methods) report.methods.push_back({m, {}, 0, 0});

  std::ofstream out;
  const std::string tmp_output = temporary_path_for(o.output).string();
  if (!o.output.empty()) {
    out.open(tmp_output);
    MESHLM_CHECK(out.good(), o.output << ": cannot open for writing");
  }
  const std::vector<std::string> files = collect_mesh_files(o.paths, &report.failures);
  report.files = files.size();
  const auto start = Clock::now();
  constexpr std::size_t kChunk = 256;
  for (std::size_t first = 0; first < files.size(); first += kChunk) {
    const std::size_t count = std::min(kChunk, files.size() - first);
    std::vector<FileResult> results(count);
    parallel_for(count, 0, [&](std::size_t i) { results[i] = tokenize_file(files[first + i], o.tokenizer.bins, tokenizers); });
    for (std::size_t i = 0; i < count; ++i) {
      const std::string& file = files[first + i];
      FileResult& r = results[i];
      if (!r.load_error.empty()) {
        report.failures.push_back({file, r.load_error});
        o.warn("skipped " + r.load_error);
        continue;
      }
      bool ok = true;
      for (std::size_t m = 0; m < tokenizers.size(); ++m) {
        MethodResult& mr = r.methods[m];
        MethodSummary& summary = report.methods[m];
        if (!mr.error.empty()) {
          report.failures.push_back({file, o.methods[m] + ": " + mr.error});
          o.warn(file + ": " + o.methods[m] + ": " + mr.error);
          ok = false;
          continue;
        }
        TokenRecord& record = mr.record;
        summary.seconds += mr.seconds;
        record.name = std::filesystem::path(file).filename().string();
        if (o.methods.size() > 1) record.method = o.methods[m];
        record.vertices = r.mesh.vertices.rows();
        record.faces = r.mesh.faces.rows();
        record.s_ratio = static_cast<double>(record.tokens.size()) / (9.0 * static_cast<double>(r.mesh.faces.rows()));
        summary.s_ratios.push_back(record.s_ratio);
        if (!record.roundtrip) {
          ++summary.roundtrip_failures;
          o.warn(file + ": " + o.methods[m] + " round trip FAILED");
        }
        if (out.is_open()) out << to_jsonl_line(record) << '\n';
      }
      if (ok) ++report.tokenized;
    }
  }
  report.seconds = std::chrono::duration<double>(Clock::now() - start).count();
  if (out.is_open()) {
    out.close();
    MESHLM_CHECK(!out.fail(), o.output << ": write failed");
    move_into_place(tmp_output, o.output);
  }
  return report;
}

}  // namespace meshlm
