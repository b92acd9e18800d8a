// Where decode rejects a token sequence, for the decode-error tests.
#pragma once

#include <cstddef>
#include <vector>

#include "core/error.hpp"
#include "data/tokenizers/tokenizer.hpp"

namespace meshlm::test {

// The DecodeError's position, or size_t(-1) when the sequence decodes.
inline std::size_t error_position(const Tokenizer& t, const std::vector<int>& tokens) {
  try {
    t.decode(tokens);
  } catch (const DecodeError& e) {
    return e.position();
  }
  return static_cast<std::size_t>(-1);
}

}  // namespace meshlm::test
