#include "model/decode_attention.hpp"

#include <ATen/Parallel.h>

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

torch::Tensor decode_attention(const torch::Tensor& q_in, const torch::Tensor& k_in, const torch::Tensor& v_in) {
  MESHLM_CHECK(decode_attention_applies(q_in, k_in, v_in), "decode_attention: needs (B, H, 1, D) float32 queries, got "
                                                               << q_in.sizes() << " " << q_in.scalar_type());
  auto inner = [](const torch::Tensor& t) { return t.stride(-1) == 1 ? t : t.contiguous(); };
  const torch::Tensor q = q_in.contiguous(), k = inner(k_in), v = inner(v_in);
  const int64_t b = q.size(0), h = q.size(1), d = q.size(3), t = k.size(2);
  torch::Tensor out = torch::empty({b, h, 1, d}, q.options());
  const float* qd = q.data_ptr<float>();
  float* od = out.data_ptr<float>();
  const bool wide = k.scalar_type() == torch::kFloat32;
  // Element offsets: the same for float and bfloat16 data.
  const char* kd = static_cast<const char*>(k.data_ptr());
  const char* vd = static_cast<const char*>(v.data_ptr());
  const int64_t size = static_cast<int64_t>(k.element_size());
  const bool avx512 = rows::avx512_attention_applies(d);
  // One (batch, head) on a cache of element type T (float or bfloat16 bits).
  auto attend = [&](int64_t idx, const auto* kr, const auto* vr, float* scores) {
    if (avx512)
      rows::attend_one_query_avx512(qd + idx * d, kr, k.stride(2), vr, v.stride(2), t, d, scores, od + idx * d);
    else
      rows::attend_one_query(qd + idx * d, kr, k.stride(2), vr, v.stride(2), t, d, scores, od + idx * d);
  };
  at::parallel_for(0, b * h, 1, [&](int64_t begin, int64_t end) {
    std::vector<float> scores(t);
    for (int64_t idx = begin; idx < end; ++idx) {
      const int64_t bi = idx / h, hi = idx % h;
      const char* kr = kd + (bi * k.stride(0) + hi * k.stride(1)) * size;
      const char* vr = vd + (bi * v.stride(0) + hi * v.stride(1)) * size;
      if (wide)
        attend(idx, reinterpret_cast<const float*>(kr), reinterpret_cast<const float*>(vr), scores.data());
      else
        attend(idx, reinterpret_cast<const uint16_t*>(kr), reinterpret_cast<const uint16_t*>(vr), scores.data());
    }
  });
  return out;
}

}  // namespace meshlm
