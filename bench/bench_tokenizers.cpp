// Encode and decode time per mesh for every tokenizer at about 1.6k, 16k and
// 160k faces, next to the literal transcription of the reference loop (the
// test oracle, quadratic in faces) on the smaller sizes as a baseline.
//
//   build/bench/bench_tokenizers [--benchmark_filter=amt]
//
// Meshes: bumpy grids with random diagonals, 4096 bins so that no vertex
// merges at any size (the walk's cost does not depend on the bin count).
#include <benchmark/benchmark.h>

#include <cstdlib>
#include <map>
#include <random>

#include "data/mesh/sort.hpp"
#include "data/tokenizers/tokenizer.hpp"
#include "tests/reference_amt.hpp"

using namespace meshlm;

namespace {

constexpr int kBins = 4096;

QuantizedMesh grid_mesh(int target_faces) {
  int n = 2;
  while (2 * (n - 1) * (n - 1) < target_faces) ++n;
  std::mt19937 rng(7);
  std::uniform_int_distribution<int> height(0, kBins - 1), coin(0, 1);
  QuantizedMesh m;
  m.bins = kBins;
  m.vertices.resize(n * n, 3);
  const int step = (kBins - 1) / (n - 1);
  for (int j = 0; j < n; ++j)
    for (int i = 0; i < n; ++i) m.vertices.row(j * n + i) << i * step, j * step, height(rng);
  m.faces.resize(2 * (n - 1) * (n - 1), 3);
  int f = 0;
  for (int j = 0; j + 1 < n; ++j)
    for (int i = 0; i + 1 < n; ++i) {
      const int a = j * n + i, b = a + 1, c = a + n, d = c + 1;
      if (coin(rng)) {
        m.faces.row(f++) << a, b, d;
        m.faces.row(f++) << a, d, c;
      } else {
        m.faces.row(f++) << a, b, c;
        m.faces.row(f++) << b, d, c;
      }
    }
  return m;
}

const QuantizedMesh& mesh_of(int faces) {
  static std::map<int, QuantizedMesh> cache;
  auto it = cache.find(faces);
  if (it == cache.end()) it = cache.emplace(faces, grid_mesh(faces)).first;
  return it->second;
}

TokenizerOptions options() {
  TokenizerOptions o;
  o.bins = kBins;
  o.max_vertices = 200000;
  return o;
}

void BM_Encode(benchmark::State& state, const std::string& method) {
  const auto tok = make_tokenizer(method, options());
  const QuantizedMesh& m = mesh_of(static_cast<int>(state.range(0)));
  for (auto _ : state) benchmark::DoNotOptimize(tok->encode(m));
  state.counters["faces"] = static_cast<double>(m.faces.rows());
  state.counters["us_per_kface"] = benchmark::Counter(
      static_cast<double>(m.faces.rows()) / 1000.0, benchmark::Counter::kIsIterationInvariantRate | benchmark::Counter::kInvert);
}

void BM_Decode(benchmark::State& state, const std::string& method) {
  const auto tok = make_tokenizer(method, options());
  const QuantizedMesh& m = mesh_of(static_cast<int>(state.range(0)));
  const std::vector<int> tokens = tok->encode(m).tokens;
  for (auto _ : state) benchmark::DoNotOptimize(tok->decode(tokens));
  state.counters["faces"] = static_cast<double>(m.faces.rows());
}

void BM_ReferenceLoopEncode(benchmark::State& state) {
  const QuantizedMesh sorted = sort_mesh(mesh_of(static_cast<int>(state.range(0))));
  for (auto _ : state) benchmark::DoNotOptimize(test::reference_amt_tokens(sorted));
  state.counters["faces"] = static_cast<double>(sorted.faces.rows());
}

}  // namespace

#define MESHLM_SIZES ->Arg(1600)->Arg(16000)->Arg(160000)->Unit(benchmark::kMillisecond)
BENCHMARK_CAPTURE(BM_Encode, naive, std::string("naive")) MESHLM_SIZES;
BENCHMARK_CAPTURE(BM_Encode, unsort, std::string("unsort")) MESHLM_SIZES;
BENCHMARK_CAPTURE(BM_Encode, polygen_amt, std::string("polygen_amt")) MESHLM_SIZES;
BENCHMARK_CAPTURE(BM_Encode, amt, std::string("amt")) MESHLM_SIZES;
BENCHMARK_CAPTURE(BM_Encode, amt_swap, std::string("amt_swap")) MESHLM_SIZES;
BENCHMARK_CAPTURE(BM_Decode, naive, std::string("naive")) MESHLM_SIZES;
BENCHMARK_CAPTURE(BM_Decode, unsort, std::string("unsort")) MESHLM_SIZES;
BENCHMARK_CAPTURE(BM_Decode, polygen_amt, std::string("polygen_amt")) MESHLM_SIZES;
BENCHMARK_CAPTURE(BM_Decode, amt, std::string("amt")) MESHLM_SIZES;
BENCHMARK_CAPTURE(BM_Decode, amt_swap, std::string("amt_swap")) MESHLM_SIZES;
BENCHMARK(BM_ReferenceLoopEncode)->Arg(1600)->Arg(16000)->Unit(benchmark::kMillisecond);

BENCHMARK_MAIN();
