// The sampling flags that `generate` and `eval` share.
#pragma once

#include <CLI/CLI.hpp>

#include <cstdio>

#include "core/cpu_features.hpp"

#include "model/sampling.hpp"

namespace meshlm::cli {

inline void add_sampling_flags(CLI::App* sub, SamplingOptions* s, const char* seed_help) {
  sub->add_option("--seed", s->seed, seed_help)->capture_default_str();
  sub->add_flag("--greedy", s->greedy, "argmax instead of sampling");
  sub->add_option("--temperature", s->temperature, "divides the logits before sampling (below 1: surer)")->capture_default_str();
  sub->add_option("--top-k", s->top_k, "sample among the k likeliest tokens (0: all)")->capture_default_str();
  sub->add_option("--top-p", s->top_p, "sample within the smallest set of tokens whose probability reaches p")
      ->capture_default_str();
  sub->add_option("--max-tokens", s->max_tokens, "token limit per generation (0: the model's)")->capture_default_str();
  sub->add_flag("--bf16", s->bfloat16,
                "bfloat16 products and KV cache: on weights packed once as bfloat16 where the CPU has bfloat16 units "
                "(all else float32), else autocast");
  sub->add_flag("--kv-bf16", s->kv_bfloat16,
                "keep the KV cache in bfloat16 (keys and values rounded): half the bytes a step reads at large batches");
  sub->add_option("--candidates", s->candidates,
                  "samples drawn per input; the one whose surface lies nearest the input cloud is kept")
      ->capture_default_str();
}

// --bf16 on a CPU without bfloat16 units runs, saying what it costs.
inline void warn_if_emulated_bf16(const SamplingOptions& s) {
  if (!s.bfloat16) return;
  const std::string warning = bfloat16_warning("--bf16");
  if (!warning.empty()) std::fprintf(stderr, "%s\n", warning.c_str());
}

}  // namespace meshlm::cli
