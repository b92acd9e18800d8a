// The decode step's attention for one query, on AVX-512 intrinsics: what
// attend_one_query (attention_rows.hpp) does, for head widths a multiple of
// 16 up to 128. GCC vectorized that loop in 256-bit halves without FMA and
// reduced each key's sum across lanes on its own; opt-125m's batch-16 step
// read its bfloat16 cache at 14 GB/s of the machine's 40-45. Here each key
// is one 512-bit FMA per 16 channels, four keys share one lane reduction,
// and the rows 32 keys ahead are prefetched (the hardware prefetcher alone
// left half the bandwidth unused). bench/results-attention.txt has figures.
#pragma once

#include <cstdint>

namespace meshlm::rows {

// Whether this CPU has AVX-512 and the kernel takes head width `d`.
bool avx512_attention_applies(int64_t d);

// out = softmax(K q) V over t keys and values (rows `ks` and `vs`
// elements apart), `scores` (t floats) as scratch; float32 or bfloat16
// (bits) cache, widened to float as read. Only where avx512_attention_applies(d).
void attend_one_query_avx512(const float* q, const float* k, int64_t ks, const float* v, int64_t vs, int64_t t,
                             int64_t d, float* scores, float* out);
void attend_one_query_avx512(const float* q, const uint16_t* k, int64_t ks, const uint16_t* v, int64_t vs, int64_t t,
                             int64_t d, float* scores, float* out);

}  // namespace meshlm::rows
