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

// Each row's sampling distribution (A, vocab) from its logits (A, vocab),
// -infinity where masked: logits / temperature, the top_k largest kept
// (ties with the k-th too; 0: all), of those the smallest set in descending
// order whose probability reaches top_p (the first always; 1: all), and the
// softmax over what is kept, 0 elsewhere (a row that allows nothing is all
// 0). One sort per row in plain loops:
// ATen's topk, sort, softmax, cumsum and scatter were 15 dispatches a step.
torch::Tensor sampling_probabilities(const torch::Tensor& logits, double temperature, int top_k, double top_p);

// One token per row of `probs` (A, vocab), row a drawn with *generators[a]:
// the token torch::multinomial(probs[a], 1, false, *generators[a]) draws
// (one exponential per entry, argmax of p / e), with one call per row
// instead of five, so that a batch of 16 does not pay 80 dispatches a step.
torch::Tensor sample_rows(const torch::Tensor& probs, const std::vector<torch::Generator*>& generators);

}  // namespace meshlm
