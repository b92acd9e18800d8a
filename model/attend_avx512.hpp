// The decode step's attention for one query, on AVX-512 intrinsics: what
// attend_one_query (attention_rows.hpp) does, for head widths a multiple of
// 16 up to 128. GCC vectorized that loop in 256-bit halves without FMA and
// reduced each key's sum across lanes on its own; opt-125m's batch-16 step
// read its bfloat16 cache at 14 GB/s of the machine's 40-45. Here each key
// is one 512-bit FMA per 16 channels, four keys share one lane reduction,
// and the rows 32 keys ahead are prefetched (the hardware prefetcher alone
// left half the bandwidth unused). Figures: docs/evaluation.md, "The decode
// step's attention on AVX-512, and a shared prefix read once".
#pragma once

#include <cstdint>

#include "model/attention_rows.hpp"

namespace meshlm::rows {

// Whether this CPU has AVX-512 and the kernel takes head width `d`.
bool avx512_attention_applies(int64_t d);

// attend_one_query (attention_rows.hpp) on these instructions: the same
// runs, scratch and output. Only where avx512_attention_applies(d).
void attend_one_query_avx512(const float* q, const CachedRun<float>* runs, int n, int64_t d, float* scores,
                             float* out);
void attend_one_query_avx512(const float* q, const CachedRun<uint16_t>* runs, int n, int64_t d, float* scores,
                             float* out);

}  // namespace meshlm::rows
