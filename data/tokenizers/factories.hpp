// Constructors of the tokenizers, for the registry in tokenizer.cpp.
#pragma once

#include <memory>

#include "data/tokenizers/tokenizer.hpp"

namespace meshlm {

std::unique_ptr<Tokenizer> make_naive_tokenizer(const TokenizerOptions& options);
std::unique_ptr<Tokenizer> make_unsort_tokenizer(const TokenizerOptions& options);
std::unique_ptr<Tokenizer> make_amt_tokenizer(const TokenizerOptions& options);
std::unique_ptr<Tokenizer> make_amt_swap_tokenizer(const TokenizerOptions& options);
std::unique_ptr<Tokenizer> make_polygen_amt_tokenizer(const TokenizerOptions& options);
std::unique_ptr<Tokenizer> make_bpt_tokenizer(const TokenizerOptions& options);
std::unique_ptr<Tokenizer> make_edgebreaker_tokenizer(const TokenizerOptions& options);

}  // namespace meshlm
