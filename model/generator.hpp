// Autoregressive generation: KV cache, greedy / temperature / top-k / top-p
// sampling, batched, with the tokenizer's grammar masking invalid tokens.
#pragma once

#include <torch/torch.h>

#include <string>
#include <vector>

#include "data/tokenizers/tokenizer.hpp"
#include "model/mesh_lm.hpp"
#include "model/sampling.hpp"

namespace meshlm {

// `prefix`: (B, prefix_length, hidden) from MeshLM::encode_prefix.
std::vector<Generated> generate(MeshLM& model, const Tokenizer& tokenizer, const torch::Tensor& prefix,
                                const SamplingOptions& options);

}  // namespace meshlm
