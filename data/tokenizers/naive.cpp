#include "data/tokenizers/naive.hpp"

#include "data/error.hpp"
#include "data/tokenizers/factories.hpp"
#include "data/tokenizers/mesh_builder.hpp"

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

std::unique_ptr<Tokenizer> make_naive_tokenizer(const TokenizerOptions& options) {
  return std::make_unique<NaiveTokenizer>(options);
}

}  // namespace meshlm
