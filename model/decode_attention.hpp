// Attention for one query per (batch, head) against a KV cache: the decode
// step of generation. The fused kernel's tiles are two BLAS calls per 128
// keys, each paying ATen's dispatch and BLAS's packing for a single row; at
// batch 16 that cost the tiny model's step 10x its memory traffic. Here the
// loops over keys and values run directly on the (strided) cache, on
// AVX-512 intrinsics where the CPU has them (attend_avx512.hpp).
#pragma once

#include <torch/torch.h>

namespace meshlm {

// Whether decode_attention takes these inputs: one float32 query per slice,
// keys and values both float32 or both bfloat16 (a bfloat16 cache, read
// and widened row by row), no gradient wanted, every key visible (causal
// with one query sees all).
bool decode_attention_applies(const torch::Tensor& q, const torch::Tensor& k, const torch::Tensor& v);

// q: (B, H, 1, D), k and v: (B, H, T, D) whose last dimension is
// contiguous (views of a larger cache are fine). Returns (B, H, 1, D).
torch::Tensor decode_attention(const torch::Tensor& q, const torch::Tensor& k, const torch::Tensor& v);

// The same where rows share a prefix (KV cache share_rows): row b attends
// to prefix_of[b]'s keys and values (P, H, S, D), then to its own (B, H, T,
// D), as one sequence. Rows of one prefix run together, head by head, so
// that it is read from memory once for all of them.
torch::Tensor decode_attention_shared(const torch::Tensor& q, const torch::Tensor& prefix_k, const torch::Tensor& prefix_v,
                                      const torch::Tensor& prefix_of, const torch::Tensor& k, const torch::Tensor& v);

}  // namespace meshlm
