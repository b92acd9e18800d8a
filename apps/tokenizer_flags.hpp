// The tokenizer flags that `tokenize` and `detokenize` share, named as the
// model config's keys (model.bins, model.bpt_block, model.bpt_refs,
// model.edgebreaker_reach).
#pragma once

#include <CLI/CLI.hpp>

#include "data/tokenizers/tokenizer.hpp"

namespace meshlm::cli {

inline void add_tokenizer_flags(CLI::App* sub, TokenizerOptions* o) {
  sub->add_option("--bins", o->bins, "quantization bins per axis")->capture_default_str()->check(CLI::Range(2, 1 << 20));
  sub->add_option("--bpt-block", o->bpt_block, "bpt and edgebreaker: cells per axis of a block")
      ->capture_default_str()
      ->check(CLI::Range(1, 1 << 20));
  sub->add_option("--bpt-refs", o->bpt_refs, "bpt: recent vertices a reference token can name (0: none)")
      ->capture_default_str()
      ->check(CLI::Range(0, 1 << 20));
  sub->add_option("--edgebreaker-reach", o->edgebreaker_reach, "edgebreaker: border places an S label reaches")
      ->capture_default_str()
      ->check(CLI::Range(1, 1 << 20));
}

}  // namespace meshlm::cli
