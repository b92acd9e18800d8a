// The paper's Unsort: the naive grammar, but faces, and the vertices within
// each face, in the order the file stored them (after cleaning).
#include "data/tokenizers/factories.hpp"
#include "data/tokenizers/naive.hpp"

namespace meshlm {
namespace {

class UnsortTokenizer : public NaiveTokenizer {
 public:
  using NaiveTokenizer::NaiveTokenizer;
  std::string name() const override { return "unsort"; }
  Encoded encode(const QuantizedMesh& mesh) const override { return encode_in_stored_order(mesh); }
  // No order to keep: any 9 coordinates are a face.
  std::unique_ptr<GrammarState> grammar() const override { return face_list_grammar(false); }
};

}  // namespace

std::unique_ptr<Tokenizer> make_unsort_tokenizer(const TokenizerOptions& options) {
  return std::make_unique<UnsortTokenizer>(options);
}

}  // namespace meshlm
