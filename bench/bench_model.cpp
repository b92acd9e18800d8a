// Model throughput on this machine, printed as a table:
//   - the GEMM rate (float32 matrix products), the yardstick for the rest;
//   - decoding 2k tokens with the KV cache against recomputing everything;
//   - a forward + backward step at 1024 mesh tokens: tokens/s and GFLOP/s.
//
//   build/bench/bench_model [--quick]    (--quick: tiny only, shorter runs)
#include <torch/torch.h>

#include <chrono>
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <string>
#include <thread>
#include <vector>

#include "model/mesh_lm.hpp"

using namespace meshlm;
using Clock = std::chrono::steady_clock;

namespace {

double seconds_since(Clock::time_point t0) { return std::chrono::duration<double>(Clock::now() - t0).count(); }

double gemm_gflops(int m, int k, int n) {
  torch::Tensor a = torch::randn({m, k}), b = torch::randn({k, n});
  torch::mm(a, b);
  int reps = 0;
  const auto t0 = Clock::now();
  while (seconds_since(t0) < 1.0 || reps < 3) {
    torch::mm(a, b);
    ++reps;
  }
  return 2.0 * m * k * n * reps / seconds_since(t0) / 1e9;
}

// Matmul FLOPs of one decoder forward over `length` positions (plain
// attention computes the full T x T products), plus the LM head on `predicted`.
double decoder_forward_flops(const ModelConfig& c, double length, double predicted, double vocab) {
  const double d = c.decoder.hidden, f = c.decoder.ffn, layers = c.decoder.layers;
  const double per_layer = 2 * length * (4 * d * d + 2 * d * f) + 4 * length * length * d;
  return layers * per_layer + 2 * predicted * d * vocab;
}

ModelConfig named_config(const std::string& name) { return ModelConfig::from_file(std::string(MESHLM_SOURCE_DIR) + "/configs/model/" + name + ".yaml"); }

struct DecodeResult {
  double cached_tps, uncached_tps;
};

DecodeResult bench_decode(const ModelConfig& c, int tokens) {
  torch::NoGradGuard no_grad;
  torch::manual_seed(0);
  MeshLM model(c);
  model->eval();
  const torch::Tensor prefix = model->encode_prefix(torch::rand({1, 2048, 6}) - 0.5);
  const torch::Tensor tok = torch::full({1}, 10, torch::kLong), role = torch::full({1}, 7, torch::kLong);
  KVCache cache;
  auto t0 = Clock::now();
  model->start(prefix, &cache);
  for (int i = 0; i < tokens; ++i) model->step(tok, role, &cache);
  const double cached = tokens / seconds_since(t0);
  // Without a cache step i recomputes prefix + i tokens. Time that at a few
  // lengths and integrate over all steps (trapezoid rule), rather than wait
  // for thousands of full passes.
  OptDecoder& decoder = model->transformer->model->decoder;
  const int64_t p = prefix.size(1);
  std::vector<int> lengths;
  for (int l = 0; l <= tokens; l += tokens / 8) lengths.push_back(std::max(l, 1));
  std::vector<double> times;
  for (int l : lengths) {
    const torch::Tensor ids = torch::full({1, l}, 10, torch::kLong), roles = torch::full({1, l}, 7, torch::kLong);
    const torch::Tensor x = torch::cat({prefix, decoder->embed(ids, roles)}, 1);
    const torch::Tensor segment = torch::cat({torch::zeros({1, p}, torch::kLong), torch::ones({1, l}, torch::kLong)}, 1);
    const torch::Tensor positions = torch::arange(p + l, torch::kLong).unsqueeze(0);
    t0 = Clock::now();
    model->transformer->lm_head(decoder->forward(x, segment, positions, {}, nullptr).index({torch::indexing::Slice(), -1}));
    times.push_back(seconds_since(t0));
  }
  double total = 0;
  for (std::size_t i = 1; i < lengths.size(); ++i) total += 0.5 * (times[i] + times[i - 1]) * (lengths[i] - lengths[i - 1]);
  return {cached, tokens / total};
}

struct StepResult {
  double seconds, tokens_per_s, gflops;
};

StepResult bench_step(const ModelConfig& c, int tokens, int reps) {
  torch::manual_seed(0);
  MeshLM model(c);
  model->train();
  const torch::Tensor points = torch::rand({1, 2048, 6}) - 0.5;
  Encoded seq;
  for (int i = 0; i < tokens - 2; ++i) {
    seq.tokens.push_back(i % c.bins);
    seq.roles.push_back(4 + i % 6);
  }
  const TokenBatch batch = make_token_batch({seq});
  auto run = [&] {
    model->zero_grad();
    model->forward(points, batch).loss.backward();
  };
  run();  // warm-up
  const auto t0 = Clock::now();
  for (int r = 0; r < reps; ++r) run();
  const double s = seconds_since(t0) / reps;
  const double length = c.prefix_length() + tokens;
  const double flops = 3 * decoder_forward_flops(c, length, tokens, model->vocab_size());
  return {s, tokens / s, flops / s / 1e9};
}

}  // namespace

int main(int argc, char** argv) {
  const bool quick = argc > 1 && std::strcmp(argv[1], "--quick") == 0;
  // LibTorch's default can be 1 here; use every core unless MESHLM_THREADS says otherwise.
  const char* threads = std::getenv("MESHLM_THREADS");
  torch::set_num_threads(threads ? std::atoi(threads) : static_cast<int>(std::thread::hardware_concurrency()));
  const char* coretype = std::getenv("OPENBLAS_CORETYPE");
  std::printf("threads: %d   OPENBLAS_CORETYPE: %s\n", torch::get_num_threads(), coretype ? coretype : "(unset)");
  const double gemm = gemm_gflops(1024, 1024, 1024);
  const double gemm_ffn = gemm_gflops(1281, 768, 3072);
  std::printf("GEMM float32 1024^3: %.1f GFLOP/s   1281x768x3072: %.1f GFLOP/s\n\n", gemm, gemm_ffn);

  std::vector<std::string> models = quick ? std::vector<std::string>{"tiny"} : std::vector<std::string>{"tiny", "opt-125m"};
  const int decode_tokens = quick ? 512 : 2048;
  std::printf("%-10s %14s %16s %8s\n", "model", "cached tok/s", "recompute tok/s", "speedup");
  for (const auto& name : models) {
    const DecodeResult d = bench_decode(named_config(name), decode_tokens);
    std::printf("%-10s %14.1f %16.2f %7.1fx   (decode %d tokens after the prefix, batch 1)\n", name.c_str(),
                d.cached_tps, d.uncached_tps, d.cached_tps / d.uncached_tps, decode_tokens);
  }
  std::printf("\n%-10s %10s %12s %12s %10s\n", "model", "s/step", "tokens/s", "GFLOP/s", "of GEMM");
  for (const auto& name : models) {
    const StepResult s = bench_step(named_config(name), 1024, quick ? 2 : 3);
    std::printf("%-10s %10.3f %12.1f %12.1f %9.0f%%   (forward + backward, 1024 mesh tokens, batch 1)\n", name.c_str(),
                s.seconds, s.tokens_per_s, s.gflops, 100 * s.gflops / gemm_ffn);
  }
  return 0;
}
