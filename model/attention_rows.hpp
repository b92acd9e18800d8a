// The element-wise work of the fused attention on one row of a score tile,
// in float, vectorized: a branch-free exp (about 2 ulp) that the compiler
// turns into AVX-512 or AVX2 code, chosen at run time for the CPU at hand
// (function clones), and bfloat16 <-> float conversion of whole rows. The
// row's visible keys are [lo, hi), narrowed by `keys` (padding) when given;
// everything else in [0, n) becomes 0. float64 keeps std::exp (the kernel's
// reference path) and does not come here.
#pragma once

#include <cstdint>

namespace meshlm::rows {

// The largest visible s[c], or -infinity when none is.
float visible_max(const float* s, int64_t lo, int64_t hi, const bool* keys);

// s[c] <- exp(s[c] - m) where visible, 0 elsewhere; returns their sum.
float exp_shifted(float* s, int64_t n, int64_t lo, int64_t hi, float m, const bool* keys);

// Backward: p[c] <- exp(p[c] - lse) where visible (else 0), and
// ds[c] <- p[c] * (ds[c] - delta).
void softmax_grad(float* p, float* ds, int64_t n, int64_t lo, int64_t hi, float lse, float delta, const bool* keys);

// A run of cached positions for one (batch, head): t keys and values, rows
// `ks` and `vs` elements apart. A decode step reads one run, or two where
// rows share a prefix (the prefix's, stored once, then the row's own).
template <typename T>
struct CachedRun {
  const T* k;
  int64_t ks;
  const T* v;
  int64_t vs;
  int64_t t;
};

// Total positions of `n` runs.
template <typename T>
int64_t run_length(const CachedRun<T>* runs, int n) {
  int64_t t = 0;
  for (int i = 0; i < n; ++i) t += runs[i].t;
  return t;
}

// One query's attention over the keys and values of `n` runs taken as one
// sequence: out = softmax(K q) V, with `scores` (their total length) as
// scratch. One call per (batch, head) of a decode step
// (decode_attention.hpp), not one per key as before (1.05x at batch 16).
// The cache is float32, or bfloat16 bits widened to float as they are read.
void attend_one_query(const float* q, const CachedRun<float>* runs, int n, int64_t d, float* scores, float* out);
void attend_one_query(const float* q, const CachedRun<uint16_t>* runs, int n, int64_t d, float* scores, float* out);

// bfloat16 bits <-> float, rounding to nearest even on the way back.
void bf16_to_float(const uint16_t* in, float* out, int64_t n);
void float_to_bf16(const float* in, uint16_t* out, int64_t n);

}  // namespace meshlm::rows
