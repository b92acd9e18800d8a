// Any byte string becomes a token sequence for one of the five tokenizers;
// decode must either return a valid mesh or throw DecodeError.
#include <cstddef>
#include <cstdint>
#include <cstdlib>

#include "core/error.hpp"
#include "data/tokenizers/tokenizer.hpp"

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  if (size < 1) return 0;
  static const auto tokenizers = [] {
    std::vector<std::unique_ptr<meshlm::Tokenizer>> t;
    for (const auto& n : meshlm::tokenizer_names()) t.push_back(meshlm::make_tokenizer(n));
    return t;
  }();
  const auto& tok = *tokenizers[data[0] % tokenizers.size()];
  std::vector<int> tokens;
  // Any value of the tokenizer's alphabet (bpt's and edgebreaker's block,
  // reference and label tokens lie above 4096), and a few outside it.
  const int span = tok.alphabet_size() + 6;
  for (std::size_t i = 1; i + 1 < size; i += 2)
    tokens.push_back(static_cast<int>((data[i] | (data[i + 1] << 8)) % span) - 3);
  try {
    const meshlm::QuantizedMesh m = tok.decode(tokens);
    for (Eigen::Index f = 0; f < m.faces.rows(); ++f)
      for (int c = 0; c < 3; ++c)
        if (m.faces(f, c) < 0 || m.faces(f, c) >= m.vertices.rows()) std::abort();
  } catch (const meshlm::DecodeError& e) {
    if (e.position() > tokens.size()) std::abort();
  }
  return 0;
}
