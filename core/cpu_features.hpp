// What the running CPU can do, read once at run time (cpuid and the OS's
// saved-state mask), so that a run takes the fast path of the machine it
// finds: bfloat16 only where the CPU has bfloat16 arithmetic (AMX tiles or
// AVX512_BF16 dot products), float32 elsewhere. Measured: on an AVX2-only
// AMD EPYC, bfloat16 training ran 22x slower than float32; on an AMD EPYC
// with AVX512_BF16, 1.95x faster (docs/benchmarks.md).
#pragma once

#include <string>

namespace meshlm {

struct CpuFeatures {
  std::string model_name;  // /proc/cpuinfo's "model name" ("" where unknown)
  bool avx2 = false, fma = false, avx512f = false, avx512_bf16 = false, amx_bf16 = false;
  // bfloat16 products run on the CPU's own units, not emulated in float32.
  bool native_bf16() const { return amx_bf16 || avx512_bf16; }
  // "avx2 fma avx512f avx512_bf16 amx_bf16", the ones present.
  std::string flags() const;
};

// Detected once per process.
const CpuFeatures& cpu_features();

// "auto" resolved on this CPU: "bfloat16" where native_bf16(), else
// "float32"; "float32" and "bfloat16" returned as they are; anything else
// is an error naming `key`.
std::string resolve_precision(const std::string& precision, const std::string& key);

// The warning for an explicit bfloat16 on a CPU without bfloat16 units ("" where it has them).
std::string bfloat16_warning(const std::string& key);

}  // namespace meshlm
