// The running CPU's own arithmetic limit, measured in the benchmark's run so
// that every rate can be printed as a share of it: an FMA loop on the widest
// float32 vector registers the CPU has (AVX-512 or AVX2), on one core and on
// all of them, and, where AVX512_BF16 is present, its bfloat16 dot products.
// Without AMX no tile loop runs (the line says so). Torch-free.
#pragma once

#include <string>

namespace meshlm::bench {

struct MachinePeak {
  std::string cpu;            // model name and the flags that decide the paths
  std::string float32_units;  // "avx512f" or "avx2 fma"
  double float32_one_core = 0, float32_all_cores = 0;  // GFLOP/s, the widest registers
  // The AVX2 loop where AVX-512 is the widest: the limit of code built for
  // AVX2 (OpenBLAS under OPENBLAS_CORETYPE=Haswell); 0 otherwise.
  double avx2_one_core = 0, avx2_all_cores = 0;
  double bfloat16_one_core = 0, bfloat16_all_cores = 0;  // 0 without AVX512_BF16
  int cores = 1;
};

// Takes about 3 x (1 + threads) x 0.3 s per precision (the best of three runs).
MachinePeak measure_machine_peak(int threads);

// The lines a benchmark prints at its head.
std::string describe(const MachinePeak& p);

}  // namespace meshlm::bench
