#include "model/decode_attention.hpp"

#include <ATen/Parallel.h>

#include <algorithm>
#include <vector>

#include "core/error.hpp"
#include "model/attend_avx512.hpp"
#include "model/attention_rows.hpp"

namespace meshlm {

bool decode_attention_applies(const torch::Tensor& q, const torch::Tensor& k, const torch::Tensor& v) {
  const bool grad = torch::GradMode::is_enabled() && (q.requires_grad() || k.requires_grad() || v.requires_grad());
  const bool types = k.scalar_type() == v.scalar_type() &&
                     (k.scalar_type() == torch::kFloat32 || k.scalar_type() == torch::kBFloat16);
  return !grad && q.dim() == 4 && q.size(2) == 1 && q.scalar_type() == torch::kFloat32 && types && k.size(2) > 0;
}

namespace {

torch::Tensor inner_contiguous(const torch::Tensor& t) { return t.stride(-1) == 1 ? t : t.contiguous(); }

// Runs every (row, head) of q against its runs: `runs(b, h, out)` fills one
// or two rows::CachedRun of element type T and returns how many. Tasks go
// in `order` (B * H (row, head) indices), split among the threads in
// blocks, so that neighbours that read one prefix run after each other.
template <typename T, typename Runs>
torch::Tensor attend_rows(const torch::Tensor& q, int64_t max_keys, const std::vector<int64_t>& order, Runs runs) {
  const int64_t b = q.size(0), h = q.size(1), d = q.size(3);
  torch::Tensor out = torch::empty({b, h, 1, d}, q.options());
  const float* qd = q.data_ptr<float>();
  float* od = out.data_ptr<float>();
  const bool avx512 = rows::avx512_attention_applies(d);
  at::parallel_for(0, b * h, 1, [&](int64_t begin, int64_t end) {
    std::vector<float> scores(max_keys);
    rows::CachedRun<T> run[2];
    for (int64_t i = begin; i < end; ++i) {
      const int64_t idx = order.empty() ? i : order[i], bi = idx / h, hi = idx % h;
      const int n = runs(bi, hi, run);
      if (avx512)
        rows::attend_one_query_avx512(qd + idx * d, run, n, d, scores.data(), od + idx * d);
      else
        rows::attend_one_query(qd + idx * d, run, n, d, scores.data(), od + idx * d);
    }
  });
  return out;
}

// The run of (row, head) of a (B, H, T, D) cache whose last dimension is contiguous.
template <typename T>
rows::CachedRun<T> run_of(const torch::Tensor& k, const torch::Tensor& v, int64_t bi, int64_t hi) {
  const T* kd = reinterpret_cast<const T*>(k.data_ptr()) + bi * k.stride(0) + hi * k.stride(1);
  const T* vd = reinterpret_cast<const T*>(v.data_ptr()) + bi * v.stride(0) + hi * v.stride(1);
  return {kd, k.stride(2), vd, v.stride(2), k.size(2)};
}

}  // namespace

torch::Tensor decode_attention(const torch::Tensor& q_in, const torch::Tensor& k_in, const torch::Tensor& v_in) {
  MESHLM_CHECK(decode_attention_applies(q_in, k_in, v_in), "decode_attention: needs (B, H, 1, D) float32 queries, got "
                                                               << q_in.sizes() << " " << q_in.scalar_type());
  const torch::Tensor q = q_in.contiguous(), k = inner_contiguous(k_in), v = inner_contiguous(v_in);
  auto attend = [&](auto element) {
    using T = decltype(element);
    return attend_rows<T>(q, k.size(2), {}, [&](int64_t bi, int64_t hi, rows::CachedRun<T>* run) {
      run[0] = run_of<T>(k, v, bi, hi);
      return 1;
    });
  };
  return k.scalar_type() == torch::kFloat32 ? attend(float{}) : attend(uint16_t{});
}

torch::Tensor decode_attention_shared(const torch::Tensor& q_in, const torch::Tensor& prefix_k_in,
                                      const torch::Tensor& prefix_v_in, const torch::Tensor& prefix_of_in,
                                      const torch::Tensor& k_in, const torch::Tensor& v_in) {
  MESHLM_CHECK(decode_attention_applies(q_in, k_in, v_in) && prefix_k_in.scalar_type() == k_in.scalar_type() &&
                   prefix_v_in.scalar_type() == k_in.scalar_type(),
               "decode_attention_shared: needs (B, H, 1, D) float32 queries and one cache type, got "
                   << q_in.sizes() << " " << q_in.scalar_type() << ", prefix " << prefix_k_in.scalar_type() << ", own "
                   << k_in.scalar_type());
  const int64_t b = q_in.size(0), h = q_in.size(1);
  MESHLM_CHECK(prefix_of_in.numel() == b && k_in.size(0) == b && prefix_k_in.size(1) == h && k_in.size(1) == h,
               "decode_attention_shared: " << prefix_of_in.numel() << " prefix indices, queries " << q_in.sizes()
                                           << ", prefixes " << prefix_k_in.sizes() << ", own keys " << k_in.sizes());
  const torch::Tensor q = q_in.contiguous(), k = inner_contiguous(k_in), v = inner_contiguous(v_in);
  const torch::Tensor pk = inner_contiguous(prefix_k_in), pv = inner_contiguous(prefix_v_in);
  const torch::Tensor prefix_of = prefix_of_in.to(torch::kLong).contiguous();
  const int64_t* of = prefix_of.data_ptr<int64_t>();
  for (int64_t r = 0; r < b; ++r)
    MESHLM_CHECK(of[r] >= 0 && of[r] < pk.size(0), "decode_attention_shared: row " << r << " takes prefix " << of[r]
                                                                                   << " of " << pk.size(0));
  // Head by head, and within a head the rows of one prefix together: its
  // keys and values come from memory once, then from the core's cache.
  std::vector<int64_t> rows_by_prefix(b);
  for (int64_t r = 0; r < b; ++r) rows_by_prefix[r] = r;
  std::stable_sort(rows_by_prefix.begin(), rows_by_prefix.end(), [&](int64_t x, int64_t y) { return of[x] < of[y]; });
  std::vector<int64_t> order;
  order.reserve(b * h);
  for (int64_t hi = 0; hi < h; ++hi)
    for (int64_t r : rows_by_prefix) order.push_back(r * h + hi);
  auto attend = [&](auto element) {
    using T = decltype(element);
    return attend_rows<T>(q, pk.size(2) + k.size(2), order, [&](int64_t bi, int64_t hi, rows::CachedRun<T>* run) {
      run[0] = run_of<T>(pk, pv, of[bi], hi);
      run[1] = run_of<T>(k, v, bi, hi);
      return 2;
    });
  };
  return k.scalar_type() == torch::kFloat32 ? attend(float{}) : attend(uint16_t{});
}

}  // namespace meshlm
