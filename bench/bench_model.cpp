// Model throughput on this machine, printed as a table:
//   - the CPU's own peak (bench/machine_peak.hpp: an FMA loop on one core and
//     on all), which every rate below is also printed as a share of;
//   - the GEMM rate (float32 matrix products);
//   - decoding 2k tokens with the KV cache against recomputing everything;
//   - a training step (decoder forward + backward + AdamW) at T = 1024 and
//     4096, float32 (ATen's BLAS, and with weights packed once per step where
//     oneDNN's brgemm runs: model/step_packed_linear.hpp) and bfloat16, next
//     to the same step in PyTorch eager (bench/eager_step.py, run by this
//     benchmark with Debian's python3-torch).
//
//   build/bench/bench_model [--quick] [--rounds N] [--peak] [--steps MODEL:T,...] [--path fp32|fp32p|bf16]
//   (--quick: tiny only, shorter decode; N alternating rounds, default 5;
//   --peak: the machine's peak alone; --steps: only these training steps,
//   no decode rows; --path: that step path alone and no eager step, for a profiler;
//   --glibc-heap: glibc's own settings instead of core/heap_policy.hpp's,
//   for a comparison in one build)
#include <sys/resource.h>
#include <torch/torch.h>

#include <algorithm>
#include <chrono>
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <memory>
#include <string>
#include <thread>
#include <vector>

#include "bench/machine_peak.hpp"
#include "core/heap_policy.hpp"
#include "core/statistics.hpp"
#include "model/autocast.hpp"
#include "model/mesh_lm.hpp"
#include "model/packed_linear.hpp"
#include "model/step_packed_linear.hpp"

using namespace meshlm;
using Clock = std::chrono::steady_clock;

namespace {

double seconds_since(Clock::time_point t0) { return std::chrono::duration<double>(Clock::now() - t0).count(); }

double gemm_gflops(int m, int k, int n, torch::ScalarType type = torch::kFloat32) {
  torch::Tensor a = torch::randn({m, k}).to(type), b = torch::randn({k, n}).to(type);
  torch::mm(a, b);
  int reps = 0;
  const auto t0 = Clock::now();
  while (seconds_since(t0) < 1.0 || reps < 3) {
    torch::mm(a, b);
    ++reps;
  }
  return 2.0 * m * k * n * reps / seconds_since(t0) / 1e9;
}

// Matmul FLOPs of one forward of the decoder over `length` positions, with
// causal attention counted as half the T x T products (the work a causal
// kernel must do; the plain reference computes twice that), plus the LM head.
double decoder_forward_flops(const ModelConfig& c, double length, double vocab) {
  const double d = c.decoder.hidden, f = c.decoder.ffn, layers = c.decoder.layers;
  const double per_layer = 2 * length * (4 * d * d + 2 * d * f) + 2 * length * length * d;
  return layers * per_layer + 2 * length * d * vocab;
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
  model->prefill(prefix, &cache);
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
  double seconds = 0, tokens_per_s = 0, gflops = 0;
};

StepResult step_result(const ModelConfig& c, int length, int vocab, double seconds) {
  // Forward + backward = 3 forwards' matmul FLOPs (recomputation not counted).
  const double flops = 3 * decoder_forward_flops(c, length, vocab);
  return {seconds, length / seconds, flops / seconds / 1e9};
}

// One training step of the decoder alone (no point-encoder prefix) on one
// sequence of `length` positions: forward, cross entropy, backward, AdamW.
// The same shape as bench/eager_step.py. The model stays alive so that the
// caller can time one step at a time, alternating with eager.
class TrainStep {
 public:
  TrainStep(ModelConfig c, int length, bool bf16, bool packed) : length_(length), bf16_(bf16), packed_(packed) {
    c.max_faces = std::max(c.max_faces, static_cast<int>(length / (9 * c.max_seq_ratio)) + 1);
    config_ = c;
    torch::manual_seed(0);
    model_ = MeshLM(c);
    model_->train();
    optimizer_ = std::make_unique<torch::optim::AdamW>(model_->transformer->parameters(),
                                                       torch::optim::AdamWOptions(1e-4).weight_decay(0.1));
    ids_ = torch::randint(kTokenShift, model_->vocab_size(), {1, length}, torch::kLong);
    run();  // warm-up
  }
  double seconds() {
    rusage before{}, after{};
    getrusage(RUSAGE_SELF, &before);
    const auto t0 = Clock::now();
    run();
    const double s = seconds_since(t0);
    getrusage(RUSAGE_SELF, &after);
    auto cpu = [](const timeval& a, const timeval& b) { return (b.tv_sec - a.tv_sec) + 1e-6 * (b.tv_usec - a.tv_usec); };
    const double system = cpu(before.ru_stime, after.ru_stime), user = cpu(before.ru_utime, after.ru_utime);
    kernel_share_ = system + user > 0 ? system / (system + user) : 0;
    return s;
  }
  // The share of the last step's CPU time spent in the kernel (page faults, mostly).
  double kernel_share() const { return kernel_share_; }
  const ModelConfig& config() const { return config_; }
  int vocab() const { return model_->vocab_size(); }

 private:
  void run() {
    OptDecoder& decoder = model_->transformer->model->decoder;
    const torch::Tensor roles = torch::full({1, length_}, 4, torch::kLong);
    const torch::Tensor segment = torch::ones({1, length_}, torch::kLong);
    const torch::Tensor positions = torch::arange(length_, torch::kLong).unsqueeze(0);
    optimizer_->zero_grad();
    const StepPackedWeights step_packed(packed_);
    torch::Tensor loss;
    {
      AutocastScope autocast(bf16_);
      const torch::Tensor h = decoder->forward(decoder->embed(ids_, roles), segment, positions, {}, nullptr);
      const torch::Tensor logits = model_->transformer->lm_head(h).to(torch::kFloat32);
      loss = torch::nn::functional::cross_entropy(logits[0].slice(0, 0, length_ - 1), ids_[0].slice(0, 1));
    }
    loss.backward();
    optimizer_->step();
  }
  int length_;
  bool bf16_, packed_;
  ModelConfig config_;
  MeshLM model_{nullptr};
  std::unique_ptr<torch::optim::AdamW> optimizer_;
  torch::Tensor ids_;
  double kernel_share_ = 0;
};

// The same step in PyTorch eager (bench/eager_step.py, Debian's python3-torch),
// or seconds = 0 when it could not run (no python3-torch, out of memory).
double eager_step_seconds(const ModelConfig& c, int length, int vocab, bool bf16, int reps, int threads) {
  const std::string cmd = "ulimit -v 22000000; /usr/bin/python3 " + std::string(MESHLM_SOURCE_DIR) +
                          "/bench/eager_step.py --layers " + std::to_string(c.decoder.layers) + " --hidden " +
                          std::to_string(c.decoder.hidden) + " --heads " + std::to_string(c.decoder.heads) + " --ffn " +
                          std::to_string(c.decoder.ffn) + " --vocab " + std::to_string(vocab) + " --length " +
                          std::to_string(length) + " --reps " + std::to_string(reps) + " --threads " +
                          std::to_string(threads) + (bf16 ? " --bf16" : "") + " 2>/dev/null";
  FILE* pipe = popen(cmd.c_str(), "r");
  if (!pipe) return 0;
  char buffer[512] = {0};
  std::string out;
  while (std::fgets(buffer, sizeof buffer, pipe)) out += buffer;
  if (pclose(pipe) != 0) return 0;
  const auto at = out.find("\"seconds\": ");
  return at == std::string::npos ? 0 : std::atof(out.c_str() + at + 11);
}

}  // namespace

int main(int argc, char** argv) {
  bool quick = false, peak_only = false, glibc_heap = false;
  int rounds = 5;
  std::string only_steps, only_path;
  for (int i = 1; i < argc; ++i) {
    if (std::strcmp(argv[i], "--path") == 0 && i + 1 < argc) only_path = argv[++i];
    if (std::strcmp(argv[i], "--steps") == 0 && i + 1 < argc) only_steps = argv[++i];
    if (std::strcmp(argv[i], "--quick") == 0) quick = true;
    if (std::strcmp(argv[i], "--peak") == 0) peak_only = true;
    if (std::strcmp(argv[i], "--glibc-heap") == 0) glibc_heap = true;
    if (std::strcmp(argv[i], "--rounds") == 0 && i + 1 < argc) rounds = std::max(1, std::atoi(argv[++i]));
  }
  if (!only_path.empty() && only_path != "fp32" && only_path != "fp32p" && only_path != "bf16") {
    std::fprintf(stderr, "bench_model: --path fp32, fp32p or bf16, got '%s'\n", only_path.c_str());
    return 2;
  }
  const bool heap_kept = !glibc_heap && keep_freed_memory_in_heap();
  // LibTorch's default can be 1 here; use every core unless MESHLM_THREADS says otherwise.
  const char* threads = std::getenv("MESHLM_THREADS");
  torch::set_num_threads(threads ? std::atoi(threads) : static_cast<int>(std::thread::hardware_concurrency()));
  const char* coretype = std::getenv("OPENBLAS_CORETYPE");
  std::printf("threads: %d   OPENBLAS_CORETYPE: %s   heap: %s\n", torch::get_num_threads(), coretype ? coretype : "(unset)",
              heap_kept ? "freed memory kept (core/heap_policy.hpp)" : "glibc's settings");
  const bench::MachinePeak peak = bench::measure_machine_peak(torch::get_num_threads());
  std::printf("%s", bench::describe(peak).c_str());
  if (peak_only) return 0;
  // A bfloat16 rate is read against the bfloat16 units where the CPU has
  // them, else against float32's (emulated bfloat16 runs on those).
  auto share = [&](double gflops, bool bf16) {
    const double limit = bf16 && peak.bfloat16_all_cores > 0 ? peak.bfloat16_all_cores : peak.float32_all_cores;
    return limit > 0 ? 100 * gflops / limit : 0.0;
  };
  const double gemm = gemm_gflops(1024, 1024, 1024);
  const double gemm_ffn = gemm_gflops(1281, 768, 3072);
  const double gemm_bf16 = gemm_gflops(1281, 768, 3072, torch::kBFloat16);
  std::printf("GEMM float32 1024^3: %.1f GFLOP/s (%.0f%% of peak)   1281x768x3072: %.1f (%.0f%%)   "
              "bfloat16 1281x768x3072: %.1f (%.0f%%)\n\n",
              gemm, share(gemm, false), gemm_ffn, share(gemm_ffn, false), gemm_bf16, share(gemm_bf16, true));

  std::vector<std::string> models = quick ? std::vector<std::string>{"tiny"} : std::vector<std::string>{"tiny", "opt-125m"};
  const int decode_tokens = quick ? 512 : 2048;
  if (!only_steps.empty()) models.clear();
  if (!models.empty()) std::printf("%-10s %14s %16s %8s\n", "model", "cached tok/s", "recompute tok/s", "speedup");
  for (const auto& name : models) {
    const DecodeResult d = bench_decode(named_config(name), decode_tokens);
    std::printf("%-10s %14.1f %16.2f %7.1fx   (decode %d tokens after the prefix, batch 1)\n", name.c_str(),
                d.cached_tps, d.uncached_tps, d.cached_tps / d.uncached_tps, decode_tokens);
  }
  struct StepCase {
    std::string model;
    int length;
  };
  std::vector<StepCase> steps = quick ? std::vector<StepCase>{{"tiny", 1024}, {"tiny", 4096}}
                                      : std::vector<StepCase>{{"tiny", 1024}, {"tiny", 4096}, {"opt-125m", 1024}, {"opt-125m", 4096}};
  if (!only_steps.empty()) {
    steps.clear();
    std::size_t from = 0;
    while (from < only_steps.size()) {
      const std::size_t comma = std::min(only_steps.find(',', from), only_steps.size());
      const std::string item = only_steps.substr(from, comma - from);
      const std::size_t colon = item.find(':');
      if (colon == std::string::npos) {
        std::fprintf(stderr, "bench_model: --steps wants MODEL:T[,MODEL:T...], got '%s'\n", item.c_str());
        return 2;
      }
      steps.push_back({item.substr(0, colon), std::atoi(item.c_str() + colon + 1)});
      from = comma + 1;
    }
  }
  std::printf("\nTraining step (decoder forward + backward + AdamW, batch 1; GFLOP/s of the causal model's matmuls; "
              "fp32p: float32 with weights packed once per step, %s):\n",
              packed_linear_available() ? "oneDNN's brgemm on this CPU" : "no brgemm on this CPU, so ATen's path again");
  std::printf("%-9s %5s %5s | %9s %9s %8s %7s %7s %7s | %9s %9s %8s | %8s\n", "model", "T", "prec", "meshlm s", "tok/s",
              "GFLOP/s", "of GEMM", "of peak", "kernel", "eager s", "tok/s", "GFLOP/s", "speedup");
  std::fflush(stdout);
  for (const auto& sc : steps) {
    // The three paths side by side, each round running all of them and
    // their eager steps in turn (fp32 packed shares float32's eager step),
    // so that a noisy spell falls on every path; medians over rounds.
    const char* names[3] = {"fp32", "fp32p", "bf16"};
    std::vector<std::unique_ptr<TrainStep>> paths;
    int first = -1;
    for (const int mode : {0, 1, 2}) {
      const bool runs = only_path.empty() || only_path == names[mode];
      paths.push_back(runs ? std::make_unique<TrainStep>(named_config(sc.model), sc.length, mode == 2, mode == 1) : nullptr);
      if (runs && first < 0) first = mode;
    }
    const ModelConfig& c = paths[static_cast<std::size_t>(first)]->config();
    const int vocab = paths[static_cast<std::size_t>(first)]->vocab();
    // One untimed round first: a path's first step after the others' holds
    // blocks the heap has not had yet, so it faults them in (opt-125m at
    // T = 1024: 3.4-3.7 s with 19-20% in the kernel, against 2.1 s after).
    for (const auto& path : paths)
      if (path) path->seconds();
    std::vector<double> mine_s[3], kernel[3], eager_s[2];
    for (int r = 0; r < rounds; ++r) {
      for (int mode = 0; mode < 3; ++mode) {
        if (!paths[static_cast<std::size_t>(mode)]) continue;
        mine_s[mode].push_back(paths[mode]->seconds());
        kernel[mode].push_back(paths[mode]->kernel_share());
        if (mode == 1 || !only_path.empty()) continue;
        const double e = eager_step_seconds(c, sc.length, vocab, mode == 2, 1, torch::get_num_threads());
        if (e > 0) eager_s[mode == 2].push_back(e);
      }
    }
    for (int mode = 0; mode < 3; ++mode) {
      if (mine_s[mode].empty()) continue;  // left out by --path
      const bool bf16 = mode == 2;
      const StepResult mine = step_result(c, sc.length, vocab, median(mine_s[mode]));
      std::printf("%-9s %5d %5s | %9.3f %9.1f %8.1f %6.0f%% %6.0f%% %6.0f%% | ", sc.model.c_str(), sc.length, names[mode],
                  mine.seconds, mine.tokens_per_s, mine.gflops, 100 * mine.gflops / (bf16 ? gemm_bf16 : gemm_ffn),
                  share(mine.gflops, bf16), 100 * median(kernel[mode]));
      const std::vector<double>& e = eager_s[bf16];
      if (!e.empty()) {
        const StepResult eager = step_result(c, sc.length, vocab, median(e));
        std::printf("%9.3f %9.1f %8.1f | %7.2fx", eager.seconds, eager.tokens_per_s, eager.gflops, eager.seconds / mine.seconds);
      } else {
        std::printf("%9s %9s %8s | %8s", "n/a", "", "", "");
      }
      if (mode == 1 && !mine_s[0].empty()) {
        std::vector<double> ratio;  // per round: ATen's step over the packed one
        for (int r = 0; r < rounds; ++r) ratio.push_back(mine_s[0][r] / mine_s[1][r]);
        std::printf("   packed %.2fx ATen's (rounds %.2f..%.2f)", median(ratio), *std::min_element(ratio.begin(), ratio.end()),
                    *std::max_element(ratio.begin(), ratio.end()));
      }
      std::printf("\n");
    }
    std::fflush(stdout);
  }
  std::printf("medians of %d alternating rounds (meshlm step, eager step in its own process); \"of GEMM\" against the "
              "GEMM rate of the step's precision, \"of peak\" against the FMA peak on all cores (bfloat16: its dot-product "
              "peak where the CPU has one), \"kernel\" the share of the step's CPU time in the kernel\n", rounds);
  return 0;
}
