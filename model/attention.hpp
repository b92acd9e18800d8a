// Scaled dot-product attention behind one function, so that a fused kernel
// can replace the plain one (performance issue) without touching the models.
#pragma once

#include <torch/torch.h>

namespace meshlm {

struct AttentionOptions {
  // Causal: query i (0-based among the Tq queries) sees keys 0..(Tk - Tq + i),
  // which also covers decoding with a KV cache (Tq = 1 sees every key).
  bool causal = false;
  // Optional (B, Tk) boolean, true for keys that may be attended to.
  torch::Tensor key_mask;
  // Optional (B, T) sample of each position in a packed row (Tq = Tk):
  // attention stays inside each sample.
  torch::Tensor sample_ids;
  double dropout = 0.0;
  bool training = false;
  // The fused kernel (fused_attention.hpp) unless the reference is asked
  // for; attention dropout in training always takes the reference path.
  bool fused = true;
};

// q: (B, H, Tq, D), k and v: (B, H, Tk, D), already scaled as the caller's
// model requires. Returns (B, H, Tq, D).
torch::Tensor attention(const torch::Tensor& q, const torch::Tensor& k, const torch::Tensor& v,
                        const AttentionOptions& options = {});

// Plain matmul + softmax: stores the T x T scores; the reference the fused
// kernel is tested against.
torch::Tensor reference_attention(const torch::Tensor& q, const torch::Tensor& k, const torch::Tensor& v,
                        const AttentionOptions& options = {});

}  // namespace meshlm
