#include "model/attention_rows.hpp"

#include <cstring>
#include <limits>

namespace meshlm::rows {

namespace {

// One clone per instruction set, picked by the CPU's features when the
// program loads ("arch=" clones would test the exact CPU model instead).
#define MESHLM_VECTOR_CLONES __attribute__((target_clones("avx512f", "avx2", "default")))

// exp(x) for x <= 0 (a score minus its row's maximum): Cody-Waite range
// reduction by ln 2, then a degree-6 Taylor polynomial on |r| <= ln2 / 2
// (relative error below 2e-7), scaled by 2^k built in the exponent bits.
__attribute__((always_inline)) inline float exp_nonpositive(float x) {
  x = x < -87.0f ? -87.0f : x;  // exp(-87) ~ 1.6e-38 still a normal float
  // k = round(x / ln 2) as floor(t + 1/2), the floor by truncation and a
  // correction (no libm call, so every clone vectorizes).
  const float t = x * 1.44269504088896341f + 0.5f;
  int32_t ki = static_cast<int32_t>(t);
  ki -= static_cast<int32_t>(t < static_cast<float>(ki));
  const float k = static_cast<float>(ki);
  const float r = (x - k * 0.693145751953125f) - k * 1.42860682030941723e-6f;
  float p = 1.0f / 720;
  p = p * r + 1.0f / 120;
  p = p * r + 1.0f / 24;
  p = p * r + 1.0f / 6;
  p = p * r + 0.5f;
  p = p * r + 1.0f;
  p = p * r + 1.0f;
  return p * __builtin_bit_cast(float, (ki + 127) << 23);
}

// Elements of the cache as float: float itself, or bfloat16 bits widened
// (the high half of a float), which vectorizes as a shift.
__attribute__((always_inline)) inline float widen(float x) { return x; }
__attribute__((always_inline)) inline float widen(uint16_t bits) {
  return __builtin_bit_cast(float, static_cast<uint32_t>(bits) << 16);
}

template <typename T>
__attribute__((always_inline)) inline void attend_one_query_runs(const float* q, const CachedRun<T>* runs, int n,
                                                                 int64_t d, float* scores, float* out) {
  // Four keys per pass over q, and four values per pass over out: each load
  // of q or of out serves four rows of the cache, which is read once.
  float* s = scores;
  for (int i = 0; i < n; ++i) {
    const T* k = runs[i].k;
    const int64_t ks = runs[i].ks, t = runs[i].t;
    int64_t j = 0;
    for (; j + 4 <= t; j += 4) {
      const T *k0 = k + j * ks, *k1 = k0 + ks, *k2 = k1 + ks, *k3 = k2 + ks;
      float s0 = 0, s1 = 0, s2 = 0, s3 = 0;
#pragma omp simd reduction(+ : s0, s1, s2, s3)
      for (int64_t c = 0; c < d; ++c) {
        s0 += q[c] * widen(k0[c]);
        s1 += q[c] * widen(k1[c]);
        s2 += q[c] * widen(k2[c]);
        s3 += q[c] * widen(k3[c]);
      }
      s[j] = s0;
      s[j + 1] = s1;
      s[j + 2] = s2;
      s[j + 3] = s3;
    }
    for (; j < t; ++j) {
      const T* kj = k + j * ks;
      float sum = 0;
#pragma omp simd reduction(+ : sum)
      for (int64_t c = 0; c < d; ++c) sum += q[c] * widen(kj[c]);
      s[j] = sum;
    }
    s += t;
  }
  const int64_t total = run_length(runs, n);
  const float sum = exp_shifted(scores, total, 0, total, visible_max(scores, 0, total, nullptr), nullptr);
  for (int64_t c = 0; c < d; ++c) out[c] = 0;
  const float* p = scores;
  for (int i = 0; i < n; ++i) {
    const T* v = runs[i].v;
    const int64_t vs = runs[i].vs, t = runs[i].t;
    int64_t j = 0;
    for (; j + 4 <= t; j += 4) {
      const T *v0 = v + j * vs, *v1 = v0 + vs, *v2 = v1 + vs, *v3 = v2 + vs;
      const float p0 = p[j], p1 = p[j + 1], p2 = p[j + 2], p3 = p[j + 3];
#pragma omp simd
      for (int64_t c = 0; c < d; ++c)
        out[c] += p0 * widen(v0[c]) + p1 * widen(v1[c]) + p2 * widen(v2[c]) + p3 * widen(v3[c]);
    }
    for (; j < t; ++j) {
      const T* vj = v + j * vs;
      const float pj = p[j];
#pragma omp simd
      for (int64_t c = 0; c < d; ++c) out[c] += pj * widen(vj[c]);
    }
    p += t;
  }
  const float inv = 1.0f / sum;
#pragma omp simd
  for (int64_t c = 0; c < d; ++c) out[c] *= inv;
}

}  // namespace

MESHLM_VECTOR_CLONES
void attend_one_query(const float* q, const CachedRun<float>* runs, int n, int64_t d, float* scores, float* out) {
  attend_one_query_runs(q, runs, n, d, scores, out);
}

MESHLM_VECTOR_CLONES
void attend_one_query(const float* q, const CachedRun<uint16_t>* runs, int n, int64_t d, float* scores, float* out) {
  attend_one_query_runs(q, runs, n, d, scores, out);
}

MESHLM_VECTOR_CLONES
float visible_max(const float* s, int64_t lo, int64_t hi, const bool* keys) {
  float m = -std::numeric_limits<float>::infinity();
  if (keys) {
#pragma omp simd reduction(max : m)
    for (int64_t c = lo; c < hi; ++c) {
      const float v = s[c];
      m = keys[c] && v > m ? v : m;
    }
  } else {
#pragma omp simd reduction(max : m)
    for (int64_t c = lo; c < hi; ++c) m = s[c] > m ? s[c] : m;
  }
  return m;
}

MESHLM_VECTOR_CLONES
float exp_shifted(float* s, int64_t n, int64_t lo, int64_t hi, float m, const bool* keys) {
  for (int64_t c = 0; c < lo; ++c) s[c] = 0;
  for (int64_t c = hi; c < n; ++c) s[c] = 0;
  float sum = 0;
  if (keys) {
#pragma omp simd reduction(+ : sum)
    for (int64_t c = lo; c < hi; ++c) {
      const float e = exp_nonpositive(s[c] - m);
      const float p = keys[c] ? e : 0.0f;
      s[c] = p;
      sum += p;
    }
  } else {
#pragma omp simd reduction(+ : sum)
    for (int64_t c = lo; c < hi; ++c) {
      const float p = exp_nonpositive(s[c] - m);
      s[c] = p;
      sum += p;
    }
  }
  return sum;
}

MESHLM_VECTOR_CLONES
void softmax_grad(float* p, float* ds, int64_t n, int64_t lo, int64_t hi, float lse, float delta, const bool* keys) {
  if (!(lse < std::numeric_limits<float>::infinity())) lo = hi = 0;  // a row that sees no key: all weights 0
  for (int64_t c = 0; c < lo; ++c) p[c] = ds[c] = 0;
  for (int64_t c = hi; c < n; ++c) p[c] = ds[c] = 0;
  if (keys) {
#pragma omp simd
    for (int64_t c = lo; c < hi; ++c) {
      const float e = exp_nonpositive(p[c] - lse);
      const float w = keys[c] ? e : 0.0f;
      p[c] = w;
      ds[c] = w * (ds[c] - delta);
    }
  } else {
#pragma omp simd
    for (int64_t c = lo; c < hi; ++c) {
      const float w = exp_nonpositive(p[c] - lse);
      p[c] = w;
      ds[c] = w * (ds[c] - delta);
    }
  }
}

MESHLM_VECTOR_CLONES
void bf16_to_float(const uint16_t* in, float* out, int64_t n) {
#pragma omp simd
  for (int64_t c = 0; c < n; ++c) {
    const uint32_t bits = static_cast<uint32_t>(in[c]) << 16;
    std::memcpy(out + c, &bits, sizeof(float));
  }
}

MESHLM_VECTOR_CLONES
void float_to_bf16(const float* in, uint16_t* out, int64_t n) {
#pragma omp simd
  for (int64_t c = 0; c < n; ++c) {
    uint32_t bits;
    std::memcpy(&bits, in + c, sizeof(bits));
    bits += 0x7fffu + ((bits >> 16) & 1u);  // round to nearest even (scores are finite)
    out[c] = static_cast<uint16_t>(bits >> 16);
  }
}

}  // namespace meshlm::rows
