#include "model/fused_attention.hpp"

#include <ATen/Parallel.h>

#include <algorithm>
#include <atomic>
#include <cmath>
#include <limits>
#include <type_traits>

#include "core/error.hpp"
#include "model/attention_rows.hpp"
#include "model/tile_product.hpp"

namespace meshlm {
namespace {

using torch::Tensor;

// Tiles of 256 (512 in bfloat16) queries x 512 keys: few enough BLAS /
// oneDNN calls that their fixed cost stays small next to the products
// (measured at heads of 64: 128 x 128 tiles made bfloat16 slower than
// float32, 512 x 512 made it 2x faster), with a tile's scores still in L2.
template <typename T>
constexpr int64_t query_tile = std::is_same_v<T, c10::BFloat16> ? 512 : 256;
constexpr int64_t kKeyTile = 512;

// Softmax statistics and accumulators: float for float and bfloat16 inputs.
template <typename T>
using acc_t = std::conditional_t<std::is_same_v<T, double>, double, float>;

// One (batch, head) slice as raw pointers and strides, plus what is visible.
struct Slice {
  int64_t tq, tk, d;
  int64_t offset;      // tk - tq: query i sees keys j <= i + offset when causal
  bool causal;
  const bool* keys;       // (tk) visibility of each key, or nullptr
  const int64_t* starts;  // (tq) first key of query i's packed sample, or nullptr
  // Number of keys before the first one hidden by causality for query i.
  int64_t causal_end(int64_t i) const { return causal ? std::clamp<int64_t>(i + offset + 1, 0, tk) : tk; }
  int64_t key_begin(int64_t i) const { return starts ? starts[i] : 0; }
  // The first key tile that a query tile starting at i0 needs: tiles wholly
  // before its packed sample are skipped (starts ascend with i).
  int64_t first_tile(int64_t i0) const { return key_begin(i0) / kKeyTile * kKeyTile; }
  bool visible(int64_t i, int64_t j) const { return j < causal_end(i) && j >= key_begin(i) && (!keys || keys[j]); }
};

// Whether ATen's bfloat16 product is oneDNN's on bfloat16 dot-product units
// (avx512_bf16, which every AMX CPU has). Without them (an AMD EPYC without
// AVX-512, 2026-12-16) its products lose more than bfloat16 rounding: dv
// 3.5% off the float64 reference at 300 keys, against under 3% with them.
bool native_bf16_products() {
  static const bool yes = __builtin_cpu_supports("avx512bf16");
  return yes;
}

// Float tiles on oneDNN's brgemm where it has a kernel (AVX-512, AMX; see
// model/tile_product.hpp), unless switched off for comparison.
std::atomic<bool> use_brgemm_tiles{true};

bool brgemm_product(Tensor& c, const Tensor& a, const Tensor& b, bool accumulate) {
  if (!use_brgemm_tiles.load(std::memory_order_relaxed) || c.scalar_type() != torch::kFloat32 ||
      a.scalar_type() != torch::kFloat32 || b.scalar_type() != torch::kFloat32 || c.stride(1) != 1)
    return false;
  return brgemm_tile_product({a.data_ptr<float>(), a.stride(0), a.stride(1)}, {b.data_ptr<float>(), b.stride(0), b.stride(1)},
                             c.data_ptr<float>(), c.stride(0), a.size(0), a.size(1), b.size(1), accumulate);
}

// out = a b for a tile's scores.
void tile_product(Tensor out, const Tensor& a, const Tensor& b) {
  if (!brgemm_product(out, a, b, false)) at::mm_out(out, a, b);
}

// The products that do not run on brgemm go through ATen, which calls BLAS
// (float, double) or oneDNN (bfloat16); bfloat16 tiles are multiplied in
// float where the CPU has no bfloat16 units.
template <typename T>
void accumulate_product(Tensor acc, const Tensor& a, const Tensor& b) {
  if (acc.scalar_type() == a.scalar_type()) {
    if (!brgemm_product(acc, a, b, true)) acc.addmm_(a, b);
  } else if (native_bf16_products()) {
    acc.add_(at::mm(a, b));  // bfloat16 product into a float accumulator
  } else {
    acc.addmm_(a.to(acc.scalar_type()), b.to(acc.scalar_type()));
  }
}

// The first rows x cols elements of a tile buffer as a dense matrix: oneDNN's
// brgemm (oneDNN 2.6) takes only matrices whose rows (or columns) are adjacent.
Tensor dense_tile(const Tensor& buffer, int64_t rows, int64_t cols) {
  return buffer.view(-1).narrow(0, 0, rows * cols).view({rows, cols});
}

// Row work in float: float tiles in place, bfloat16 rows through a float copy.
template <typename T>
float* float_row(T* row, float* scratch, int64_t n) {
  if constexpr (std::is_same_v<T, float>) {
    return row;
  } else {
    rows::bf16_to_float(reinterpret_cast<const uint16_t*>(row), scratch, n);
    return scratch;
  }
}

template <typename T>
void store_row(T* row, const float* f, int64_t n) {
  if constexpr (!std::is_same_v<T, float>) rows::float_to_bf16(f, reinterpret_cast<uint16_t*>(row), n);
}

// The visible keys of query i within the tile [j0, j0 + nk): [lo, hi).
inline std::pair<int64_t, int64_t> visible_range(const Slice& s, int64_t i, int64_t j0, int64_t nk) {
  return {std::clamp<int64_t>(s.key_begin(i) - j0, 0, nk), std::clamp<int64_t>(s.causal_end(i) - j0, 0, nk)};
}

// Forward over the query tiles of one slice. Q, K, V: (T, D) views; O is
// written through `out_row(i)`; lse gets log(sum(exp(s))) per row (+inf for a
// row that sees no key, so that the backward pass gives it zero weight).
template <typename T>
void forward_slice(const Slice& s, const Tensor& q, const Tensor& k, const Tensor& v, T* out, int64_t out_row_stride,
                   acc_t<T>* lse, Tensor& scores, Tensor& acc) {
  using A = acc_t<T>;
  const A inf = std::numeric_limits<A>::infinity();
  std::vector<A> row_max(query_tile<T>), row_sum(query_tile<T>);
  std::vector<float> scratch(kKeyTile);
  for (int64_t i0 = 0; i0 < s.tq; i0 += query_tile<T>) {
    const int64_t nq = std::min(query_tile<T>, s.tq - i0);
    const int64_t key_end = s.causal_end(i0 + nq - 1);
    const Tensor qi = q.narrow(0, i0, nq);
    Tensor acc_i = acc.narrow(0, 0, nq);
    acc_i.zero_();
    std::fill(row_max.begin(), row_max.end(), -inf);
    std::fill(row_sum.begin(), row_sum.end(), A(0));
    A* acc_data = acc.data_ptr<A>();
    for (int64_t j0 = s.first_tile(i0); j0 < key_end; j0 += kKeyTile) {
      const int64_t nk = std::min(kKeyTile, key_end - j0);
      Tensor sij = dense_tile(scores, nq, nk);
      tile_product(sij, qi, k.narrow(0, j0, nk).t());
      T* sdata = scores.data_ptr<T>();
      for (int64_t r = 0; r < nq; ++r) {
        T* row = sdata + r * nk;
        const int64_t i = i0 + r;
        A tile_max = -inf, sum = 0;
        if constexpr (std::is_same_v<T, double>) {  // the reference path: std::exp, element by element
          for (int64_t c = 0; c < nk; ++c)
            if (s.visible(i, j0 + c)) tile_max = std::max(tile_max, static_cast<A>(row[c]));
        } else {
          const auto [lo, hi] = visible_range(s, i, j0, nk);
          if (lo < hi) tile_max = rows::visible_max(float_row(row, scratch.data(), nk), lo, hi, s.keys ? s.keys + j0 : nullptr);
        }
        const A new_max = std::max(row_max[r], tile_max);
        if (new_max == -inf) {  // nothing visible yet in this row
          std::fill(row, row + nk, T(0));
          continue;
        }
        if constexpr (std::is_same_v<T, double>) {
          for (int64_t c = 0; c < nk; ++c) {
            const A p = s.visible(i, j0 + c) ? std::exp(static_cast<A>(row[c]) - new_max) : A(0);
            row[c] = static_cast<T>(p);
            sum += p;
          }
        } else {
          const auto [lo, hi] = visible_range(s, i, j0, nk);
          float* f = std::is_same_v<T, float> ? reinterpret_cast<float*>(row) : scratch.data();  // converted above
          sum = rows::exp_shifted(f, nk, lo, hi, new_max, s.keys ? s.keys + j0 : nullptr);
          store_row(row, f, nk);
        }
        const A rescale = std::exp(row_max[r] - new_max);  // 0 when row_max was -inf
        if (rescale != A(1)) {
          A* acc_row = acc_data + r * s.d;
          for (int64_t c = 0; c < s.d; ++c) acc_row[c] *= rescale;
        }
        row_sum[r] = row_sum[r] * rescale + sum;
        row_max[r] = new_max;
      }
      accumulate_product<T>(acc_i, sij, v.narrow(0, j0, nk));
    }
    for (int64_t r = 0; r < nq; ++r) {
      T* o = out + (i0 + r) * out_row_stride;
      const A* acc_row = acc_data + r * s.d;
      const A l = row_sum[r];
      const A scale = l > 0 ? A(1) / l : A(0);
      for (int64_t c = 0; c < s.d; ++c) o[c] = static_cast<T>(acc_row[c] * scale);
      lse[i0 + r] = l > 0 ? row_max[r] + std::log(l) : inf;
    }
  }
}

// Backward of one slice, recomputing each tile's probabilities from lse.
// delta[i] = sum_d dO[i, d] * O[i, d]; dq, dk, dv accumulate in acc_t.
template <typename T>
void backward_slice(const Slice& s, const Tensor& q, const Tensor& k, const Tensor& v, const Tensor& grad_out,
                    const acc_t<T>* lse, const acc_t<T>* delta, Tensor dq, Tensor dk, Tensor dv, Tensor& probs,
                    Tensor& dscores) {
  using A = acc_t<T>;
  std::vector<float> scratch_p(kKeyTile), scratch_d(kKeyTile);
  for (int64_t i0 = 0; i0 < s.tq; i0 += query_tile<T>) {
    const int64_t nq = std::min(query_tile<T>, s.tq - i0);
    const int64_t key_end = s.causal_end(i0 + nq - 1);
    const Tensor qi = q.narrow(0, i0, nq), gi = grad_out.narrow(0, i0, nq);
    for (int64_t j0 = s.first_tile(i0); j0 < key_end; j0 += kKeyTile) {
      const int64_t nk = std::min(kKeyTile, key_end - j0);
      const Tensor kj = k.narrow(0, j0, nk), vj = v.narrow(0, j0, nk);
      Tensor pij = dense_tile(probs, nq, nk);
      Tensor dsij = dense_tile(dscores, nq, nk);
      tile_product(pij, qi, kj.t());
      tile_product(dsij, gi, vj.t());
      T* pdata = probs.data_ptr<T>();
      T* ddata = dscores.data_ptr<T>();
      for (int64_t r = 0; r < nq; ++r) {
        const int64_t i = i0 + r;
        T* prow = pdata + r * nk;
        T* drow = ddata + r * nk;
        if constexpr (std::is_same_v<T, double>) {
          for (int64_t c = 0; c < nk; ++c) {
            const A p = s.visible(i, j0 + c) ? std::exp(static_cast<A>(prow[c]) - lse[i]) : A(0);
            prow[c] = static_cast<T>(p);
            drow[c] = static_cast<T>(p * (static_cast<A>(drow[c]) - delta[i]));
          }
        } else {
          const auto [lo, hi] = visible_range(s, i, j0, nk);
          float* fp = float_row(prow, scratch_p.data(), nk);
          float* fd = float_row(drow, scratch_d.data(), nk);
          rows::softmax_grad(fp, fd, nk, lo, hi, lse[i], delta[i], s.keys ? s.keys + j0 : nullptr);
          store_row(prow, fp, nk);
          store_row(drow, fd, nk);
        }
      }
      accumulate_product<T>(dv.narrow(0, j0, nk), pij.t(), gi);
      accumulate_product<T>(dq.narrow(0, i0, nq), dsij, kj);
      accumulate_product<T>(dk.narrow(0, j0, nk), dsij.t(), qi);
    }
  }
}

// Guards for work inside the kernel: no autograd graph, no autocast casts.
struct KernelScope {
  torch::NoGradGuard no_grad;
  c10::impl::ExcludeDispatchKeyGuard no_autocast{c10::DispatchKey::AutocastCPU};
};

// Runs body(batch, head, slice index, buffers) over batch x heads on
// LibTorch's thread pool; each worker makes its tile buffers once.
template <typename MakeBuffers, typename Body>
void for_each_slice(int64_t b, int64_t h, const MakeBuffers& make_buffers, const Body& body) {
  at::parallel_for(0, b * h, 1, [&](int64_t begin, int64_t end) {
    KernelScope scope;
    auto buffers = make_buffers();
    for (int64_t idx = begin; idx < end; ++idx) body(idx / h, idx % h, idx, buffers);
  });
}

Tensor inner_contiguous(const Tensor& t) { return t.stride(-1) == 1 ? t : t.contiguous(); }

// An empty tensor stands for "no mask": autograd's apply needs defined tensors.
Tensor visible_keys(const Tensor& key_mask, int64_t b, int64_t tk) {
  if (!key_mask.defined()) return torch::empty({0}, torch::kBool);
  MESHLM_CHECK(key_mask.dim() == 2 && key_mask.size(0) == b && key_mask.size(1) == tk,
               "fused_attention: key_mask must be (" << b << ", " << tk << "), got " << key_mask.sizes());
  return key_mask.to(torch::kBool).contiguous();
}

// Per position, where its run of equal sample ids begins: the first key it
// may see. An empty tensor stands for "one sample per row".
Tensor sample_starts(const Tensor& sample_ids, int64_t b, int64_t tq, int64_t tk) {
  if (!sample_ids.defined()) return torch::empty({0}, torch::kLong);
  MESHLM_CHECK(sample_ids.dim() == 2 && sample_ids.size(0) == b && sample_ids.size(1) == tq && tq == tk,
               "fused_attention: sample_ids must be (" << b << ", " << tq << ") with as many keys as queries, got "
                                                       << sample_ids.sizes() << " for " << tk << " keys");
  const Tensor ids = sample_ids.to(torch::kLong).contiguous();
  Tensor starts = torch::empty({b, tq}, torch::kLong);
  const int64_t* id = ids.data_ptr<int64_t>();
  int64_t* out = starts.data_ptr<int64_t>();
  for (int64_t r = 0; r < b; ++r)
    for (int64_t i = 0; i < tq; ++i) {
      const int64_t at = r * tq + i;
      out[at] = i > 0 && id[at] == id[at - 1] ? out[at - 1] : i;
    }
  return starts;
}

Slice make_slice(const Tensor& q, const Tensor& k, bool causal, const Tensor& keys, const Tensor& starts, int64_t batch) {
  Slice s{q.size(2), k.size(2), q.size(3), k.size(2) - q.size(2), causal, nullptr, nullptr};
  if (keys.numel() > 0) s.keys = keys.data_ptr<bool>() + batch * s.tk;
  if (starts.numel() > 0) s.starts = starts.data_ptr<int64_t>() + batch * s.tq;
  return s;
}

// Returns the output in (B, Tq, H, D) layout and lse (B, H, Tq).
template <typename T>
std::pair<Tensor, Tensor> forward_kernel(const Tensor& q, const Tensor& k, const Tensor& v, bool causal,
                                         const Tensor& keys, const Tensor& starts) {
  using A = acc_t<T>;
  const int64_t b = q.size(0), h = q.size(1), tq = q.size(2), d = q.size(3);
  // Output in (B, T, H, D) layout: the caller's merge of heads is then a view.
  Tensor out = torch::empty({b, tq, h, d}, q.options());
  Tensor lse = torch::empty({b, h, tq}, q.options().dtype(c10::CppTypeToScalarType<A>::value));
  T* out_data = out.data_ptr<T>();
  A* lse_data = lse.data_ptr<A>();
  auto buffers = [&] {
    return std::make_pair(torch::empty({query_tile<T>, kKeyTile}, q.options()), torch::empty({query_tile<T>, d}, lse.options()));
  };
  for_each_slice(b, h, buffers, [&](int64_t bi, int64_t hi, int64_t idx, std::pair<Tensor, Tensor>& tiles) {
    const Slice s = make_slice(q, k, causal, keys, starts, bi);
    // Dense copies of the slice (the decoder's heads are interleaved), so
    // that every tile is a dense matrix; a copy is O(T D) against O(T^2 D).
    forward_slice<T>(s, q[bi][hi].contiguous(), k[bi][hi].contiguous(), v[bi][hi].contiguous(),
                     out_data + (bi * tq * h + hi) * d, h * d, lse_data + idx * tq, tiles.first, tiles.second);
  });
  return {out, lse};
}

template <typename T>
std::vector<Tensor> backward_kernel(const Tensor& q, const Tensor& k, const Tensor& v, const Tensor& out,
                                    const Tensor& lse, const Tensor& grad_out, bool causal, const Tensor& keys,
                                    const Tensor& starts) {
  using A = acc_t<T>;
  const int64_t b = q.size(0), h = q.size(1);
  const auto acc_options = q.options().dtype(c10::CppTypeToScalarType<A>::value);
  // delta_i = dO_i . O_i, the softmax backward's row term, in float or double.
  const Tensor delta = (grad_out.to(acc_options.dtype()) * out.to(acc_options.dtype())).sum(-1).contiguous();
  // (B, H, T, D): each slice's gradients dense, as its tiles' products need.
  Tensor dq = torch::zeros({b, h, q.size(2), q.size(3)}, acc_options);
  Tensor dk = torch::zeros({b, h, k.size(2), k.size(3)}, acc_options);
  Tensor dv = torch::zeros({b, h, v.size(2), v.size(3)}, acc_options);
  const A* lse_data = lse.data_ptr<A>();
  const A* delta_data = delta.data_ptr<A>();
  auto buffers = [&] {
    return std::make_pair(torch::empty({query_tile<T>, kKeyTile}, q.options()), torch::empty({query_tile<T>, kKeyTile}, q.options()));
  };
  for_each_slice(b, h, buffers, [&](int64_t bi, int64_t hi, int64_t idx, std::pair<Tensor, Tensor>& tiles) {
    const Slice s = make_slice(q, k, causal, keys, starts, bi);
    backward_slice<T>(s, q[bi][hi].contiguous(), k[bi][hi].contiguous(), v[bi][hi].contiguous(),
                      grad_out[bi][hi].contiguous(), lse_data + idx * s.tq, delta_data + idx * s.tq, dq[bi][hi],
                      dk[bi][hi], dv[bi][hi], tiles.first, tiles.second);
  });
  const auto type = q.scalar_type();
  return {dq.to(type), dk.to(type), dv.to(type)};
}

struct FusedAttentionFunction : public torch::autograd::Function<FusedAttentionFunction> {
  static Tensor forward(torch::autograd::AutogradContext* ctx, const Tensor& q_in, const Tensor& k_in,
                        const Tensor& v_in, const Tensor& keys, const Tensor& starts, bool causal) {
    KernelScope scope;
    const Tensor q = inner_contiguous(q_in.detach()), k = inner_contiguous(k_in.detach()),
                 v = inner_contiguous(v_in.detach());
    std::pair<Tensor, Tensor> result;
    AT_DISPATCH_FLOATING_TYPES_AND(at::ScalarType::BFloat16, q.scalar_type(), "fused_attention", [&] {
      result = forward_kernel<scalar_t>(q, k, v, causal, keys, starts);
    });
    ctx->save_for_backward({q, k, v, result.first.transpose(1, 2), result.second});
    ctx->saved_data["keys"] = keys;
    ctx->saved_data["starts"] = starts;
    ctx->saved_data["causal"] = causal;
    return result.first;
  }

  static torch::autograd::variable_list backward(torch::autograd::AutogradContext* ctx,
                                                 torch::autograd::variable_list grads) {
    KernelScope scope;
    const auto saved = ctx->get_saved_variables();
    const Tensor keys = ctx->saved_data["keys"].toTensor();
    const Tensor starts = ctx->saved_data["starts"].toTensor();
    const bool causal = ctx->saved_data["causal"].toBool();
    // Under autocast the incoming gradient can be float32 for a bfloat16 output.
    const Tensor grad_out = inner_contiguous(grads[0].transpose(1, 2).to(saved[0].scalar_type()));
    std::vector<Tensor> g;
    AT_DISPATCH_FLOATING_TYPES_AND(at::ScalarType::BFloat16, saved[0].scalar_type(), "fused_attention_backward", [&] {
      g = backward_kernel<scalar_t>(saved[0], saved[1], saved[2], saved[3], saved[4], grad_out, causal, keys, starts);
    });
    return {g[0], g[1], g[2], Tensor(), Tensor(), Tensor()};
  }
};

}  // namespace

void set_fused_attention_brgemm(bool on) { use_brgemm_tiles.store(on); }

Tensor fused_attention(const Tensor& q, const Tensor& k, const Tensor& v, bool causal, const Tensor& key_mask,
                       const Tensor& sample_ids) {
  MESHLM_CHECK(q.dim() == 4 && k.dim() == 4 && v.dim() == 4, "fused_attention: q, k, v must be (B, H, T, D)");
  MESHLM_CHECK(k.sizes() == v.sizes() && q.size(0) == k.size(0) && q.size(1) == k.size(1) && q.size(3) == k.size(3),
               "fused_attention: shapes q " << q.sizes() << ", k " << k.sizes() << ", v " << v.sizes() << " do not match");
  MESHLM_CHECK(q.scalar_type() == k.scalar_type() && q.scalar_type() == v.scalar_type(),
               "fused_attention: q, k, v must share one type");
  const Tensor keys = visible_keys(key_mask, q.size(0), k.size(2));
  const Tensor starts = sample_starts(sample_ids, q.size(0), q.size(2), k.size(2));
  // The function's output is (B, Tq, H, D); the transpose back is a view, so
  // the caller's merge of heads costs no copy.
  return FusedAttentionFunction::apply(q, k, v, keys, starts, causal).transpose(1, 2);
}

}  // namespace meshlm
