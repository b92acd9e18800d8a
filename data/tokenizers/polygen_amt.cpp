// PolyGen(AMT): the vertex list first, then AMT strips over vertex indices.
//
// Grammar: (x y z)+ '#' strip ('&' strip)*, strip = index{3} index*, with
// coordinates in [0, bins), '&' = bins, '#' = bins + 1 and vertex index i as
// token bins + 2 + i (i < number of vertices given before '#'). Vertices are
// in sorted order, so a model reads them like a point list and the faces as
// references into it. Roles: 3 '&', 4/5/6 coordinates x/y/z, 7 '#',
// 8 a strip-start index, 9 an added index.
#include "data/error.hpp"
#include "data/tokenizers/factories.hpp"
#include "data/tokenizers/strip_codec.hpp"

namespace meshlm {
namespace {

constexpr int kRoleSeparator = 7;
constexpr int kRoleStartIndex = 8;
constexpr int kRoleAddedIndex = 9;

class PolygenAmtTokenizer : public Tokenizer {
 public:
  using Tokenizer::Tokenizer;
  std::string name() const override { return "polygen_amt"; }
  int alphabet_size() const override { return first_index() + options().max_vertices; }
  int num_roles() const override { return 10; }

  Encoded encode(const QuantizedMesh& mesh) const override {
    const QuantizedMesh sorted = sort_mesh(mesh, options().axes);
    MESHLM_CHECK(sorted.vertices.rows() <= options().max_vertices,
                 "polygen_amt: mesh has " << sorted.vertices.rows() << " vertices, more than max_vertices = "
                                          << options().max_vertices);
    Encoded out;
    for (Eigen::Index v = 0; v < sorted.vertices.rows(); ++v) {
      for (int c = 0; c < 3; ++c) {
        out.tokens.push_back(sorted.vertices(v, c));
        out.roles.push_back(role::kStartX + c);
      }
    }
    out.tokens.push_back(separator());
    out.roles.push_back(kRoleSeparator);
    const std::vector<Strip> strips = adjacent_strips(sorted, false);
    for (std::size_t s = 0; s < strips.size(); ++s) {
      if (s > 0) {
        out.tokens.push_back(bins());
        out.roles.push_back(role::kRestart);
      }
      for (std::size_t k = 0; k < strips[s].size(); ++k) {
        out.tokens.push_back(first_index() + strips[s][k].vertex);
        out.roles.push_back(k < 3 ? kRoleStartIndex : kRoleAddedIndex);
      }
    }
    return out;
  }

  QuantizedMesh decode(const std::vector<int>& tokens) const override {
    if (tokens.empty()) throw DecodeError(0, "empty sequence");
    MeshBuilder builder(bins());
    std::vector<int> vertex_ids;
    std::size_t i = 0;
    for (; i < tokens.size() && tokens[i] != separator(); i += 3) {
      int xyz[3];
      for (int c = 0; c < 3; ++c) {
        if (i + c >= tokens.size()) throw DecodeError(tokens.size(), "sequence ends inside a vertex");
        const int t = tokens[i + c];
        if (t < 0 || t >= bins())
          throw DecodeError(i + c, "expected a coordinate in [0, " + std::to_string(bins()) + ") before '#', got " +
                                       std::to_string(t));
        xyz[c] = t;
      }
      vertex_ids.push_back(builder.add_vertex(xyz[0], xyz[1], xyz[2]));
    }
    if (i >= tokens.size()) throw DecodeError(tokens.size(), "no '#' separator after the vertex list");
    if (vertex_ids.empty()) throw DecodeError(i, "'#' with no vertex before it");
    ++i;
    const int num_vertices = static_cast<int>(vertex_ids.size());
    StripFaces strip;
    for (; i < tokens.size(); ++i) {
      const int t = tokens[i];
      if (t == bins()) {
        if (strip.count() == 0) throw DecodeError(i, "'&' with no strip before it");
        if (strip.count() < 3) throw DecodeError(i, "'&' ends a strip of " + std::to_string(strip.count()) + " vertices (needs 3)");
        strip.restart();
        continue;
      }
      const long index = static_cast<long>(t) - first_index();
      if (index < 0 || index >= num_vertices)
        throw DecodeError(i, "token " + std::to_string(t) + " is not a vertex index (expected '&' or " +
                                 std::to_string(first_index()) + ".." + std::to_string(first_index() + num_vertices - 1) + ")");
      strip.add(vertex_ids[index], false, builder);
    }
    if (strip.count() == 0) throw DecodeError(tokens.size(), "no face after '#', or the sequence ends with '&'");
    if (strip.count() < 3)
      throw DecodeError(tokens.size(), "sequence ends in a strip of " + std::to_string(strip.count()) + " vertices (needs 3)");
    return builder.finish();
  }

 private:
  int separator() const { return bins() + 1; }
  int first_index() const { return bins() + 2; }
};

}  // namespace

std::unique_ptr<Tokenizer> make_polygen_amt_tokenizer(const TokenizerOptions& options) {
  return std::make_unique<PolygenAmtTokenizer>(options);
}

}  // namespace meshlm
