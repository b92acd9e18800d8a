// Causal attention for CPU that never stores a T x T matrix: tiles of queries
// against tiles of keys with an online softmax (flash-attention style), tiles
// above the diagonal skipped, and a backward pass that recomputes each tile's
// scores from the saved per-row log-sum-exp. Work is spread over batch x heads
// with LibTorch's thread pool; the tile products are BLAS / oneDNN calls.
#pragma once

#include <torch/torch.h>

namespace meshlm {

// q: (B, H, Tq, D), k and v: (B, H, Tk, D) of one floating type (float,
// double or bfloat16; bfloat16 keeps its softmax statistics and accumulators
// in float). key_mask: undefined or (B, Tk), true where a key may be seen.
// With causal, query i sees keys 0..(Tk - Tq + i). A query that sees no key
// gets zeros. sample_ids: undefined or (B, T) for a row of several samples
// packed end to end (Tq = Tk): a query sees only keys of its own sample, and
// key tiles before that sample are skipped (flash attention's varlen rows).
// Differentiable in q, k and v. Attention dropout is not supported: the
// caller uses the reference attention for that.
torch::Tensor fused_attention(const torch::Tensor& q, const torch::Tensor& k, const torch::Tensor& v, bool causal,
                              const torch::Tensor& key_mask, const torch::Tensor& sample_ids = {});


// Whether float32 tiles may run on oneDNN's brgemm (the default) or always
// go through ATen (OpenBLAS), for benchmarks that compare the two.
void set_fused_attention_brgemm(bool on);

}  // namespace meshlm
