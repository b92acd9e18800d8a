// One linear layer's product y = x W^T + b, ATen's float32 (BLAS, which
// packs W at every call) against weights packed once (model/packed_linear.hpp),
// at the shapes the models run: decode rows (1, 16), a packed training
// micro-batch's rows (2048), the tiny model's and opt-125m's layers; at
// 2048 rows also the backward's two products as training runs them
// (model/step_packed_linear.hpp): the input's gradient dy W on W^T packed
// once ("dx"), and the weights' gradient dy^T x on brgemm_mm against
// torch::mm ("dw"). Each shape alternates the two paths round by round;
// rates are printed as a share of the float32 FMA peak measured in the same
// run.
//
//   build/bench/bench_packed_linear [--threads N] [--rounds R]
#include <torch/torch.h>

#include <chrono>
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <thread>
#include <vector>

#include "bench/machine_peak.hpp"
#include "core/statistics.hpp"
#include "model/packed_linear.hpp"

using namespace meshlm;
using Clock = std::chrono::steady_clock;

namespace {

// GFLOP/s of `f` at m x k x n, repeated for at least 0.2 s.
template <typename F>
double gflops(F&& f, int64_t m, int64_t k, int64_t n) {
  f();
  int reps = 0;
  const auto t0 = Clock::now();
  double s = 0;
  while ((s = std::chrono::duration<double>(Clock::now() - t0).count()) < 0.2 || reps < 3) {
    f();
    ++reps;
  }
  return 2.0 * m * k * n * reps / s / 1e9;
}

}  // namespace

int main(int argc, char** argv) {
  int threads = static_cast<int>(std::thread::hardware_concurrency()), rounds = 5;
  for (int i = 1; i + 1 < argc; i += 2) {
    if (std::strcmp(argv[i], "--threads") == 0) threads = std::atoi(argv[i + 1]);
    else if (std::strcmp(argv[i], "--rounds") == 0) rounds = std::atoi(argv[i + 1]);
  }
  torch::set_num_threads(threads);
  torch::NoGradGuard no_grad;
  std::printf("bench_packed_linear: %d threads, OPENBLAS_CORETYPE=%s\n", torch::get_num_threads(),
              std::getenv("OPENBLAS_CORETYPE") ? std::getenv("OPENBLAS_CORETYPE") : "(unset)");
  const bench::MachinePeak peak = bench::measure_machine_peak(torch::get_num_threads());
  std::printf("%s", bench::describe(peak).c_str());
  std::printf("%-12s %6s %6s %6s %12s %12s %8s %9s %9s  %s\n", "layer", "m", "k", "n", "aten GF/s", "packed GF/s", "ratio",
              "aten %pk", "packed %pk", "kernel");
  const double p = peak.float32_all_cores;
  // rows x in -> out: m, k, n of the product.
  const auto print_row = [p](const char* name, int64_t m, int64_t k, int64_t n, const std::vector<double>& aten,
                             const std::vector<double>& mine, const std::vector<double>& ratio, const std::string& kernel) {
    std::printf("%-12s %6lld %6lld %6lld %12.1f %12.1f %7.2fx %8.1f%% %8.1f%%  %s\n", name, static_cast<long long>(m),
                static_cast<long long>(k), static_cast<long long>(n), median(aten), median(mine), median(ratio),
                100 * median(aten) / p, 100 * median(mine) / p, kernel.c_str());
  };
  struct Shape {
    const char* name;
    int64_t in, out;
  };
  const std::vector<Shape> shapes = {{"tiny qkv", 256, 256}, {"tiny fc1", 256, 1024}, {"tiny fc2", 1024, 256},
                                     {"125m qkv", 768, 768}, {"125m fc1", 768, 3072}, {"125m fc2", 3072, 768}};
  for (const Shape& sh : shapes) {
    torch::manual_seed(0);
    const torch::Tensor w = torch::randn({sh.out, sh.in}), b = torch::randn({sh.out});
    const PackedLinear packed(w, b);
    for (const int64_t rows : {1, 16, 2048}) {
      const torch::Tensor x = torch::randn({rows, sh.in});
      std::vector<double> aten, mine, ratio;
      for (int r = 0; r < rounds; ++r) {
        aten.push_back(gflops([&] { torch::linear(x, w, b); }, rows, sh.in, sh.out));
        mine.push_back(gflops([&] { packed.forward(x); }, rows, sh.in, sh.out));
        ratio.push_back(mine.back() / aten.back());
      }
      print_row(sh.name, rows, sh.in, sh.out, aten, mine, ratio, packed.kernel(rows).empty() ? "torch::linear" : packed.kernel(rows));
    }
    // The backward at a training micro-batch's rows: dy (rows, out).
    const int64_t rows = 2048;
    const torch::Tensor x = torch::randn({rows, sh.in}), dy = torch::randn({rows, sh.out});
    const PackedLinear transposed(w.t(), torch::Tensor());
    std::vector<double> aten, mine, ratio;
    for (int r = 0; r < rounds; ++r) {
      aten.push_back(gflops([&] { torch::mm(dy, w); }, rows, sh.out, sh.in));
      mine.push_back(gflops([&] { transposed.forward(dy); }, rows, sh.out, sh.in));
      ratio.push_back(mine.back() / aten.back());
    }
    print_row((std::string(sh.name) + " dx").c_str(), rows, sh.out, sh.in, aten, mine, ratio,
              transposed.kernel(rows).empty() ? "torch::mm" : transposed.kernel(rows));
    aten.clear(), mine.clear(), ratio.clear();
    for (int r = 0; r < rounds; ++r) {
      aten.push_back(gflops([&] { torch::mm(dy.t(), x); }, sh.out, rows, sh.in));
      mine.push_back(gflops([&] { brgemm_mm(dy.t(), x); }, sh.out, rows, sh.in));
      ratio.push_back(mine.back() / aten.back());
    }
    print_row((std::string(sh.name) + " dw").c_str(), sh.out, rows, sh.in, aten, mine, ratio, "brgemm_mm");
  }
  std::printf("(m x k times k x n: forward rows x in x out, dx rows x out x in, dw out x rows x in; medians of %d alternating\n"
              " rounds; ratio: packed / aten per round; %%pk: of the float32 FMA peak on %d threads)\n",
              rounds, torch::get_num_threads());
  return 0;
}
