// Attention forward + backward, fused kernel against the plain reference, at
// OPT-125M's heads (12 x 64), batch 1, causal: time and peak tensor memory.
// Fused rows are medians of 5 alternating float32 / bfloat16 runs, and float32
// with every tile product through ATen (OpenBLAS) rather than oneDNN's brgemm
// (set_fused_attention_brgemm) alternating with them; the
// reference is a median of 5 up to T = 2048, 3 at 4096, one run at 8192.
//
//   build/bench/bench_attention [--quick] [--fused-only]
//   (--quick: T = 1024 and 2048 only; --fused-only: skip the reference, for
//    profiling and the bfloat16 / float32 ratio)
#include <torch/torch.h>

#include <algorithm>
#include <chrono>
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <thread>
#include <vector>

#include "bench/counting_allocator.hpp"
#include "core/statistics.hpp"
#include "model/attention.hpp"
#include "model/fused_attention.hpp"

using namespace meshlm;
using Clock = std::chrono::steady_clock;

namespace {

struct Measure {
  double seconds;
  double peak_mb;  // tensor bytes above what was live before the call
};

// One timed forward + backward (fresh gradients).
Measure fwd_bwd(bool fused, int64_t t, torch::ScalarType type) {
  const int64_t heads = 12, d = 64;
  const auto options = torch::TensorOptions().dtype(type);
  torch::Tensor q = (torch::randn({1, heads, t, d}) * 0.125).to(options).requires_grad_();
  torch::Tensor k = torch::randn({1, heads, t, d}).to(options).requires_grad_();
  torch::Tensor v = torch::randn({1, heads, t, d}).to(options).requires_grad_();
  const torch::Tensor grad = torch::randn({1, heads, t, d}).to(options);
  bench::CountingAllocator::reset_peak();
  const int64_t before = bench::CountingAllocator::live_bytes();
  const auto t0 = Clock::now();
  torch::Tensor out = fused ? fused_attention(q, k, v, true, {}) : reference_attention(q, k, v, {true, {}, {}});
  out.backward(grad);
  const double seconds = std::chrono::duration<double>(Clock::now() - t0).count();
  return {seconds, static_cast<double>(bench::CountingAllocator::peak_bytes() - before) / (1 << 20)};
}

Measure median(const std::vector<Measure>& m) {
  std::vector<double> seconds, peaks;
  for (const Measure& x : m) seconds.push_back(x.seconds), peaks.push_back(x.peak_mb);
  return {meshlm::median(seconds), meshlm::median(peaks)};
}

}  // namespace

int main(int argc, char** argv) {
  bench::CountingAllocator::install();
  bool quick = false, fused_only = false;
  for (int i = 1; i < argc; ++i) {
    quick = quick || std::strcmp(argv[i], "--quick") == 0;
    fused_only = fused_only || std::strcmp(argv[i], "--fused-only") == 0;
  }
  const char* threads = std::getenv("MESHLM_THREADS");
  torch::set_num_threads(threads ? std::atoi(threads) : static_cast<int>(std::thread::hardware_concurrency()));
  const char* coretype = std::getenv("OPENBLAS_CORETYPE");
  std::printf("threads: %d   OPENBLAS_CORETYPE: %s   heads 12 x 64, batch 1, causal, forward + backward\n\n",
              torch::get_num_threads(), coretype ? coretype : "(unset)");
  std::vector<int64_t> lengths = quick ? std::vector<int64_t>{1024, 2048} : std::vector<int64_t>{1024, 2048, 4096, 8192};
  struct Row {
    int64_t t;
    Measure fused, reference, fused_bf16, fused_aten;
  };
  std::vector<Row> rows;
  for (int64_t t : lengths) {
    // The fused float32 / bfloat16 pair alternates (medians of 5) so that a
    // noisy moment on a shared machine cannot make or break the bf16 gain;
    // the slow reference runs once at large T.
    const int reference_runs = fused_only ? 0 : t <= 2048 ? 5 : t <= 4096 ? 3 : 1;
    std::vector<Measure> fp32, bf16, reference, aten;
    for (int r = 0; r < 5; ++r) {
      fp32.push_back(fwd_bwd(true, t, torch::kFloat32));
      set_fused_attention_brgemm(false);
      aten.push_back(fwd_bwd(true, t, torch::kFloat32));
      set_fused_attention_brgemm(true);
      bf16.push_back(fwd_bwd(true, t, torch::kBFloat16));
      if (r < reference_runs) reference.push_back(fwd_bwd(false, t, torch::kFloat32));
    }
    Row row{t, median(fp32), fused_only ? Measure{0, 0} : median(reference), median(bf16), median(aten)};
    std::printf("T=%lld done\n", static_cast<long long>(t));
    std::fflush(stdout);
    rows.push_back(row);
  }
  std::printf("\n%6s %12s %12s %8s %14s %14s %14s %10s %14s %12s\n", "T", "fused s", "reference s", "speedup", "fused MB",
              "reference MB", "fused bf16 s", "bf16 gain", "ATen tiles s", "brgemm gain");
  for (const Row& r : rows) {
    std::printf("%6lld %12.3f %12.3f %7.1fx %14.1f %14.1f %14.3f %9.2fx %14.3f %11.2fx\n", static_cast<long long>(r.t),
                r.fused.seconds, r.reference.seconds, r.reference.seconds / r.fused.seconds, r.fused.peak_mb,
                r.reference.peak_mb, r.fused_bf16.seconds, r.fused.seconds / r.fused_bf16.seconds, r.fused_aten.seconds,
                r.fused_aten.seconds / r.fused.seconds);
  }
  return 0;
}
