// Adjacent Mesh Tokenization, exactly as the MeshAnything V2 reference.
//
// Grammar: strip ('&' strip)*, strip = vertex{3} vertex*, vertex = x y z with
// each coordinate in [0, bins), '&' = bins. The first three vertices of a strip
// are a face; each later vertex d adds the face (b, c, d) of the current face
// (a, b, c). Roles: 3 '&', 4/5/6 the coordinates of a strip's first three
// vertices, 7/8/9 those of an added vertex.
#include "data/tokenizers/factories.hpp"
#include "data/tokenizers/strip_codec.hpp"

namespace meshlm {
namespace {

class AmtTokenizer : public Tokenizer {
 public:
  using Tokenizer::Tokenizer;
  std::string name() const override { return "amt"; }
  int alphabet_size() const override { return bins() + 1; }
  int num_roles() const override { return 10; }

  Encoded encode(const QuantizedMesh& mesh) const override {
    const QuantizedMesh sorted = sort_mesh(mesh, options().axes);
    return encode_coordinate_strips(sorted, adjacent_strips(sorted, false), bins(), -1);
  }
  std::unique_ptr<GrammarState> grammar() const override {
    return coordinate_strip_grammar(options(), bins(), -1);
  }
  QuantizedMesh decode(const std::vector<int>& tokens) const override {
    return decode_coordinate_strips(tokens, bins(), bins(), -1);
  }
};

}  // namespace

std::unique_ptr<Tokenizer> make_amt_tokenizer(const TokenizerOptions& options) {
  return std::make_unique<AmtTokenizer>(options);
}

}  // namespace meshlm
