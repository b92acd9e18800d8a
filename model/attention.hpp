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
  double dropout = 0.0;
  bool training = false;
};

// q: (B, H, Tq, D), k and v: (B, H, Tk, D), already scaled as the caller's
// model requires. Returns (B, H, Tq, D). Plain matmul + softmax.
torch::Tensor attention(const torch::Tensor& q, const torch::Tensor& k, const torch::Tensor& v,
                        const AttentionOptions& options = {});

}  // namespace meshlm
