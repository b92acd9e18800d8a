#include "model/attend_avx512.hpp"

// GCC 12's AVX-512 headers trip its own -Wmaybe-uninitialized (GCC bug
// 105593, fixed in 13): their "undefined" operands are self-initialized.
#pragma GCC diagnostic push
#pragma GCC diagnostic ignored "-Wmaybe-uninitialized"
#include <immintrin.h>
#pragma GCC diagnostic pop

#include "core/cpu_features.hpp"
#include "core/error.hpp"
#include "model/attention_rows.hpp"

namespace meshlm::rows {

namespace {

#define MESHLM_AVX512 __attribute__((target("avx512f")))

// Rows ahead that are prefetched: 32 measured 1.60x over none on a bfloat16
// cache at batch 16, 385 keys (16: 1.37x, 64: 1.51x), AMD EPYC, 2 threads.
constexpr int64_t kPrefetchRows = 32;

MESHLM_AVX512 inline __m512 load16(const float* p) { return _mm512_loadu_ps(p); }
// bfloat16 bits are a float's high half: widen by a 16-bit shift.
MESHLM_AVX512 inline __m512 load16(const uint16_t* p) {
  const __m256i bits = _mm256_loadu_si256(reinterpret_cast<const __m256i*>(p));
  return _mm512_castsi512_ps(_mm512_slli_epi32(_mm512_cvtepu16_epi32(bits), 16));
}

template <typename T>
MESHLM_AVX512 inline void prefetch_row(const T* row, int n) {
  for (int64_t o = 0; o < static_cast<int64_t>(16 * n * sizeof(T)); o += 64)
    _mm_prefetch(reinterpret_cast<const char*>(row) + o, _MM_HINT_T0);
}

// The four lane sums of a0..a3, in that order.
MESHLM_AVX512 inline __m128 sum_lanes4(__m512 a0, __m512 a1, __m512 a2, __m512 a3) {
  const __m512 x = _mm512_add_ps(_mm512_unpacklo_ps(a0, a1), _mm512_unpackhi_ps(a0, a1));
  const __m512 y = _mm512_add_ps(_mm512_unpacklo_ps(a2, a3), _mm512_unpackhi_ps(a2, a3));
  // Each 128-bit lane of z: partial sums of a0, a1, a2, a3.
  __m512 z = _mm512_add_ps(_mm512_shuffle_ps(x, y, _MM_SHUFFLE(1, 0, 1, 0)), _mm512_shuffle_ps(x, y, _MM_SHUFFLE(3, 2, 3, 2)));
  z = _mm512_add_ps(z, _mm512_shuffle_f32x4(z, z, _MM_SHUFFLE(1, 0, 3, 2)));
  z = _mm512_add_ps(z, _mm512_shuffle_f32x4(z, z, _MM_SHUFFLE(2, 3, 0, 1)));
  return _mm512_castps512_ps128(z);
}

// N vectors of 16 channels per row.
template <int N, typename T>
MESHLM_AVX512 void attend(const float* q, const CachedRun<T>* runs, int n, float* scores, float* out) {
  __m512 qv[N];
  for (int c = 0; c < N; ++c) qv[c] = _mm512_loadu_ps(q + 16 * c);
  float* s = scores;
  for (int i = 0; i < n; ++i) {
    const T *k = runs[i].k, *v = runs[i].v;
    const int64_t ks = runs[i].ks, vs = runs[i].vs, t = runs[i].t;
    // Past the last key the prefetch moves on to the first values.
    auto ahead = [&](int64_t row) { return row < t ? k + row * ks : v + (row - t) * vs; };
    int64_t j = 0;
    for (; j + 4 <= t; j += 4) {
      const T* k0 = k + j * ks;
      for (int64_t r = 0; r < 4; ++r) prefetch_row(ahead(j + kPrefetchRows + r), N);
      __m512 a[4];
      for (int r = 0; r < 4; ++r) a[r] = _mm512_setzero_ps();
      for (int c = 0; c < N; ++c)
        for (int r = 0; r < 4; ++r) a[r] = _mm512_fmadd_ps(qv[c], load16(k0 + r * ks + 16 * c), a[r]);
      _mm_storeu_ps(s + j, sum_lanes4(a[0], a[1], a[2], a[3]));
    }
    for (; j < t; ++j) {
      __m512 a = _mm512_setzero_ps();
      for (int c = 0; c < N; ++c) a = _mm512_fmadd_ps(qv[c], load16(k + j * ks + 16 * c), a);
      s[j] = _mm512_reduce_add_ps(a);
    }
    s += t;
  }
  const int64_t total = run_length(runs, n);
  const float sum = exp_shifted(scores, total, 0, total, visible_max(scores, 0, total, nullptr), nullptr);
  // Two keys per pass into two sets of sums: twice the FMA chains in flight.
  __m512 o0[N], o1[N];
  for (int c = 0; c < N; ++c) o0[c] = o1[c] = _mm512_setzero_ps();
  const float* p = scores;
  for (int i = 0; i < n; ++i) {
    const T* v = runs[i].v;
    const int64_t vs = runs[i].vs, t = runs[i].t;
    int64_t j = 0;
    for (; j + 2 <= t; j += 2) {
      for (int64_t r = 0; r < 2; ++r)
        if (j + kPrefetchRows + r < t) prefetch_row(v + (j + kPrefetchRows + r) * vs, N);
      const __m512 p0 = _mm512_set1_ps(p[j]), p1 = _mm512_set1_ps(p[j + 1]);
      const T* v0 = v + j * vs;
      for (int c = 0; c < N; ++c) {
        o0[c] = _mm512_fmadd_ps(p0, load16(v0 + 16 * c), o0[c]);
        o1[c] = _mm512_fmadd_ps(p1, load16(v0 + vs + 16 * c), o1[c]);
      }
    }
    if (j < t) {
      const __m512 pj = _mm512_set1_ps(p[j]);
      for (int c = 0; c < N; ++c) o0[c] = _mm512_fmadd_ps(pj, load16(v + j * vs + 16 * c), o0[c]);
    }
    p += t;
  }
  const __m512 inv = _mm512_set1_ps(1.0f / sum);
  for (int c = 0; c < N; ++c) _mm512_storeu_ps(out + 16 * c, _mm512_mul_ps(_mm512_add_ps(o0[c], o1[c]), inv));
}

template <typename T>
void attend_width(const float* q, const CachedRun<T>* runs, int n, int64_t d, float* scores, float* out) {
  MESHLM_CHECK(avx512_attention_applies(d), "attend_one_query_avx512: head width " << d << " not taken on this CPU");
  switch (d / 16) {
    case 1: return attend<1>(q, runs, n, scores, out);
    case 2: return attend<2>(q, runs, n, scores, out);
    case 3: return attend<3>(q, runs, n, scores, out);
    case 4: return attend<4>(q, runs, n, scores, out);
    case 5: return attend<5>(q, runs, n, scores, out);
    case 6: return attend<6>(q, runs, n, scores, out);
    case 7: return attend<7>(q, runs, n, scores, out);
    default: return attend<8>(q, runs, n, scores, out);
  }
}

}  // namespace

bool avx512_attention_applies(int64_t d) {
  return cpu_features().avx512f && d % 16 == 0 && d >= 16 && d <= 128;
}

void attend_one_query_avx512(const float* q, const CachedRun<float>* runs, int n, int64_t d, float* scores,
                             float* out) {
  attend_width(q, runs, n, d, scores, out);
}

void attend_one_query_avx512(const float* q, const CachedRun<uint16_t>* runs, int n, int64_t d, float* scores,
                             float* out) {
  attend_width(q, runs, n, d, scores, out);
}

}  // namespace meshlm::rows
