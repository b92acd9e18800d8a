#include "data/tokenizers/naive.hpp"

#include "core/error.hpp"
#include "data/tokenizers/factories.hpp"
#include "data/tokenizers/mesh_builder.hpp"
#include "data/tokenizers/vertex_order.hpp"

namespace meshlm {

Encoded NaiveTokenizer::encode(const QuantizedMesh& mesh) const {
  return encode_in_stored_order(sort_mesh(mesh, options().axes));
}

Encoded NaiveTokenizer::encode_in_stored_order(const QuantizedMesh& mesh) const {
  Encoded out;
  out.tokens.reserve(static_cast<std::size_t>(mesh.faces.rows()) * 9);
  out.roles.reserve(out.tokens.capacity());
  for (Eigen::Index f = 0; f < mesh.faces.rows(); ++f) {
    for (int k = 0; k < 3; ++k) {
      for (int c = 0; c < 3; ++c) {
        out.tokens.push_back(mesh.vertices(mesh.faces(f, k), c));
        out.roles.push_back(4 + 3 * k + c);
      }
    }
  }
  return out;
}

QuantizedMesh NaiveTokenizer::decode(const std::vector<int>& tokens) const {
  if (tokens.empty()) throw DecodeError(0, "empty sequence");
  for (std::size_t i = 0; i < tokens.size(); ++i)
    if (tokens[i] < 0 || tokens[i] >= bins())
      throw DecodeError(i, "token " + std::to_string(tokens[i]) + " is not a coordinate in [0, " +
                               std::to_string(bins()) + ")");
  if (tokens.size() % 9 != 0)
    throw DecodeError(tokens.size(), "sequence ends inside a face (" + std::to_string(tokens.size()) +
                                         " tokens is not a multiple of 9)");
  MeshBuilder builder(bins());
  for (std::size_t i = 0; i < tokens.size(); i += 9) {
    int v[3];
    for (int k = 0; k < 3; ++k) v[k] = builder.add_vertex(tokens[i + 3 * k], tokens[i + 3 * k + 1], tokens[i + 3 * k + 2]);
    builder.add_face(v[0], v[1], v[2]);
  }
  return builder.finish();
}

namespace {

class FaceListGrammar : public GrammarState {
 public:
  FaceListGrammar(const TokenizerOptions& options, bool sorted)
      : bins_(options.bins), axes_(options.axes), sorted_(sorted) {}

  void allowed(std::vector<char>* allowed) const override {
    allowed->assign(static_cast<std::size_t>(bins_), 0);
    for (int t = 0; t < bins_; ++t) (*allowed)[t] = coordinate_ok(t);
  }
  bool can_end() const override { return vertex_.written == 0 && corner_ == 0 && faces_ > 0; }
  int role_of(int) const override { return 4 + 3 * corner_ + vertex_.written; }
  void advance(int token) override {
    MESHLM_CHECK(token >= 0 && token < bins_ && coordinate_ok(token), "token " << token << " is not allowed here by the grammar");
    vertex_.xyz[vertex_.written++] = token;
    if (vertex_.written < 3) return;
    if (corner_ == 0) face_first_ = vertex_.xyz;
    last_ = vertex_.xyz;
    vertex_ = PartialVertex{};
    if (++corner_ == 3) {
      corner_ = 0;
      ++faces_;
    }
  }
  std::unique_ptr<GrammarState> clone() const override { return std::make_unique<FaceListGrammar>(*this); }

 private:
  bool coordinate_ok(int t) const {
    if (!sorted_) return true;
    const std::int64_t hi = num_ranks(bins_) - 1 - (2 - corner_);
    std::int64_t lo = 0;
    if (corner_ == 0 && faces_ > 0) lo = sort_rank(face_first_, axes_, bins_);
    if (corner_ > 0) lo = sort_rank(last_, axes_, bins_) + 1;
    return vertex_.can_complete_with(t, lo, hi, axes_, bins_);
  }

  int bins_;
  AxisOrder axes_;
  bool sorted_;
  PartialVertex vertex_;
  int corner_ = 0;
  int faces_ = 0;
  std::array<int, 3> face_first_{}, last_{};  // face_first_: of the face being written or the last one
};

}  // namespace

std::unique_ptr<GrammarState> NaiveTokenizer::face_list_grammar(bool sorted) const {
  return std::make_unique<FaceListGrammar>(options(), sorted);
}

std::unique_ptr<Tokenizer> make_naive_tokenizer(const TokenizerOptions& options) {
  return std::make_unique<NaiveTokenizer>(options);
}

}  // namespace meshlm
