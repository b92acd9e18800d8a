// Generation settings and results, without torch, for callers above model/.
#pragma once

#include <cstdint>
#include <string>
#include <vector>

namespace meshlm {

struct SamplingOptions {
  bool greedy = false;
  double temperature = 1.0;
  int top_k = 50;       // 0: off (the reference samples with 50)
  double top_p = 0.95;  // 1: off (the reference samples with 0.95)
  bool use_grammar = true;
  bool use_cache = true;
  int max_tokens = 0;   // mesh tokens after bos; 0: what the positions allow
  int min_tokens = 0;   // eos forbidden before this many (a benchmark's fixed length)
  std::uint64_t seed = 0;
  // Bfloat16 products and KV cache: on the decoder's weights packed once as
  // bfloat16 where the CPU has bfloat16 units (every other operation
  // float32), else by autocast (products_path in model/generator.hpp).
  bool bfloat16 = false;
  // The decoder's weights packed once for the kernel (oneDNN matmul,
  // model/packed_linear.hpp) instead of by BLAS at every product.
  bool packed_weights = true;
  // float32: the KV cache stored in bfloat16 (keys and values rounded to
  // 8 mantissa bits): half the bytes a decode step reads from it, which at
  // batch 16 are most of the step's bytes (docs/evaluation.md).
  bool kv_bfloat16 = false;
  // Samples drawn per input; the one whose surface lies nearest the input
  // cloud is kept (model/candidates.hpp). 1: today's single sample.
  int candidates = 1;
  // Batches decoded at once, each on its own thread with an equal share of
  // the intra-op threads (model/candidates.hpp); 0: one per intra-op thread.
  int parallel_batches = 0;
  // Row b of a batch samples with row_seeds[b] when given, else seed + b.
  std::vector<std::uint64_t> row_seeds;
};

// Whether `options` run the decoder's products on bfloat16 weights packed
// once: bfloat16 with packed weights on a CPU with bfloat16 units. Else
// bfloat16 is autocast, whose bfloat16 products ATen runs (model/generator.cpp).
bool packed_bfloat16(const SamplingOptions& options);
// "float32 packed", "float32 aten", "bfloat16 packed" or "bfloat16 autocast".
std::string products_path(const SamplingOptions& options);

enum class GenerationStatus {
  kEos,           // ended with eos where the grammar allows it
  kLengthLimit,   // no eos before the limit: cut back to the last point where one was allowed
  kInvalidToken,  // without masking, sampled a token the grammar forbids: cut there
};
std::string to_string(GenerationStatus status);

struct Generated {
  std::vector<int> tokens;  // raw tokenizer alphabet, without bos and eos
  GenerationStatus status = GenerationStatus::kEos;
  int steps = 0;            // decoder steps taken
};

}  // namespace meshlm
