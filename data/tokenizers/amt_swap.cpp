// AMT(Swap): AMT with a second way to continue a strip.
//
// With current face (a, b, c), the normal step adds d with face (b, c, d);
// when no such unvisited face exists the swap step adds d with face
// (a, c, d), written '$' d; when neither exists the strip ends with '&'.
// Grammar: strip ('&' strip)*, strip = vertex{3} ('$'? vertex)*, '&' = bins,
// '$' = bins + 1. Roles as amt, plus 10 for '$'.
#include "data/tokenizers/factories.hpp"
#include "data/tokenizers/strip_codec.hpp"

namespace meshlm {
namespace {

class AmtSwapTokenizer : public Tokenizer {
 public:
  using Tokenizer::Tokenizer;
  std::string name() const override { return "amt_swap"; }
  int alphabet_size() const override { return bins() + 2; }
  int num_roles() const override { return 11; }

  Encoded encode(const QuantizedMesh& mesh) const override {
    const QuantizedMesh sorted = sort_mesh(mesh, options().axes);
    return encode_coordinate_strips(sorted, adjacent_strips(sorted, true), bins(), bins() + 1);
  }
  std::unique_ptr<GrammarState> grammar() const override {
    return coordinate_strip_grammar(options(), bins(), bins() + 1);
  }
  QuantizedMesh decode(const std::vector<int>& tokens) const override {
    return decode_coordinate_strips(tokens, bins(), bins(), bins() + 1);
  }
};

}  // namespace

std::unique_ptr<Tokenizer> make_amt_swap_tokenizer(const TokenizerOptions& options) {
  return std::make_unique<AmtSwapTokenizer>(options);
}

}  // namespace meshlm
