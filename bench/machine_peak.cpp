#include "bench/machine_peak.hpp"

#include <immintrin.h>

#include <chrono>
#include <cstdio>
#include <algorithm>
#include <thread>
#include <vector>

#include "core/cpu_features.hpp"

namespace meshlm::bench {

namespace {

using Clock = std::chrono::steady_clock;
constexpr long kRounds = 1L << 22;  // of 12 independent FMAs: enough to hide each one's latency on two ports

// Each kernel returns a value that depends on every accumulator, so that the
// compiler cannot drop the loop; the FLOPs are 2 x lanes x 12 per round.
__attribute__((target("avx2,fma"))) float fma_avx2(long rounds) {
  __m256 acc[12];
  for (int i = 0; i < 12; ++i) acc[i] = _mm256_set1_ps(0.001f * i);
  const __m256 a = _mm256_set1_ps(0.999f), b = _mm256_set1_ps(0.0001f);
  for (long r = 0; r < rounds; ++r)
    for (int i = 0; i < 12; ++i) acc[i] = _mm256_fmadd_ps(acc[i], a, b);
  __m256 s = acc[0];
  for (int i = 1; i < 12; ++i) s = _mm256_add_ps(s, acc[i]);
  float out[8];
  _mm256_storeu_ps(out, s);
  return out[0] + out[7];
}

__attribute__((target("avx512f"))) float fma_avx512(long rounds) {
  __m512 acc[12];
  for (int i = 0; i < 12; ++i) acc[i] = _mm512_set1_ps(0.001f * i);
  const __m512 a = _mm512_set1_ps(0.999f), b = _mm512_set1_ps(0.0001f);
  for (long r = 0; r < rounds; ++r)
    for (int i = 0; i < 12; ++i) acc[i] = _mm512_fmadd_ps(acc[i], a, b);
  __m512 s = acc[0];
  for (int i = 1; i < 12; ++i) s = _mm512_add_ps(s, acc[i]);
  // Stored and read back: GCC 12's _mm512_reduce_add_ps warns (-Wuninitialized) inside its own header.
  float out[16];
  _mm512_storeu_ps(out, s);
  return out[0] + out[15];
}

// vdpbf16ps: 16 lanes, each two bfloat16 products added into a float32.
__attribute__((target("avx512f,avx512bf16"))) float dot_bf16(long rounds) {
  __m512 acc[12];
  for (int i = 0; i < 12; ++i) acc[i] = _mm512_set1_ps(0.001f * i);
  const __m512bh a = _mm512_cvtne2ps_pbh(_mm512_set1_ps(0.5f), _mm512_set1_ps(0.25f));
  const __m512bh b = _mm512_cvtne2ps_pbh(_mm512_set1_ps(0.001f), _mm512_set1_ps(0.002f));
  for (long r = 0; r < rounds; ++r)
    for (int i = 0; i < 12; ++i) acc[i] = _mm512_dpbf16_ps(acc[i], a, b);
  __m512 s = acc[0];
  for (int i = 1; i < 12; ++i) s = _mm512_add_ps(s, acc[i]);
  // Stored and read back: GCC 12's _mm512_reduce_add_ps warns (-Wuninitialized) inside its own header.
  float out[16];
  _mm512_storeu_ps(out, s);
  return out[0] + out[15];
}

// GFLOP/s of `kernel` run by `threads` threads at once, each kRounds rounds.
double one_rate(float (*kernel)(long), double flops_per_round, int threads) {
  kernel(kRounds / 16);  // clocks up, code in cache
  std::vector<std::thread> pool;
  std::vector<float> sink(threads);
  const auto t0 = Clock::now();
  for (int t = 0; t < threads; ++t) pool.emplace_back([&, t] { sink[t] = kernel(kRounds); });
  for (auto& th : pool) th.join();
  const double s = std::chrono::duration<double>(Clock::now() - t0).count();
  volatile float keep = 0;
  for (float v : sink) keep = keep + v;
  return flops_per_round * kRounds * threads / s / 1e9;
}

// The best of three: on these VMs one run in several came out at 2/3 of the
// others, below what oneDNN's matmul then reached (bench_packed_linear).
double rate(float (*kernel)(long), double flops_per_round, int threads) {
  double best = 0;
  for (int i = 0; i < 3; ++i) best = std::max(best, one_rate(kernel, flops_per_round, threads));
  return best;
}

}  // namespace

MachinePeak measure_machine_peak(int threads) {
  const CpuFeatures& f = cpu_features();
  MachinePeak p;
  p.cores = threads;
  p.cpu = (f.model_name.empty() ? std::string("unknown CPU") : f.model_name) + " (" + f.flags() + ")";
  float (*kernel)(long) = nullptr;
  double lanes = 0;
  if (f.avx512f) {
    kernel = fma_avx512, lanes = 16, p.float32_units = "avx512f";
  } else if (f.avx2 && f.fma) {
    kernel = fma_avx2, lanes = 8, p.float32_units = "avx2 fma";
  }
  if (kernel) {
    p.float32_one_core = rate(kernel, 2 * lanes * 12, 1);
    p.float32_all_cores = rate(kernel, 2 * lanes * 12, threads);
  }
  if (f.avx512f && f.avx2 && f.fma) {
    p.avx2_one_core = rate(fma_avx2, 2 * 8 * 12, 1);
    p.avx2_all_cores = rate(fma_avx2, 2 * 8 * 12, threads);
  }
  if (f.avx512_bf16) {
    p.bfloat16_one_core = rate(dot_bf16, 2 * 32 * 12, 1);
    p.bfloat16_all_cores = rate(dot_bf16, 2 * 32 * 12, threads);
  }
  return p;
}

std::string describe(const MachinePeak& p) {
  char line[512];
  std::string out = "cpu: " + p.cpu + "\n";
  if (p.float32_one_core > 0) {
    std::snprintf(line, sizeof line, "peak float32 (%s FMA loop): %.1f GFLOP/s on one core, %.1f on %d\n",
                  p.float32_units.c_str(), p.float32_one_core, p.float32_all_cores, p.cores);
    out += line;
    if (p.avx2_one_core > 0) {
      std::snprintf(line, sizeof line, "  (its avx2 fma loop, the limit of AVX2 code such as OPENBLAS_CORETYPE=Haswell's: "
                    "%.1f on one core, %.1f on %d)\n", p.avx2_one_core, p.avx2_all_cores, p.cores);
      out += line;
    }
  } else {
    out += "peak float32: no FMA units to measure\n";
  }
  if (p.bfloat16_one_core > 0) {
    std::snprintf(line, sizeof line, "peak bfloat16 (avx512_bf16 dot-product loop): %.1f GFLOP/s on one core, %.1f on %d\n",
                  p.bfloat16_one_core, p.bfloat16_all_cores, p.cores);
    out += line;
  } else {
    out += "peak bfloat16: no avx512_bf16 on this CPU\n";
  }
  if (cpu_features().amx_bf16) out += "amx_bf16 present: its tile loop is not measured yet (the AMX rows of issue 22)\n";
  return out;
}

}  // namespace meshlm::bench
