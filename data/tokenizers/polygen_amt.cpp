// PolyGen(AMT): the vertex list first, then AMT strips over vertex indices.
//
// Grammar: (x y z)+ '#' strip ('&' strip)*, strip = index{3} index*, with
// coordinates in [0, bins), '&' = bins, '#' = bins + 1 and vertex index i as
// token bins + 2 + i (i < number of vertices given before '#'). Vertices are
// in sorted order, so a model reads them like a point list and the faces as
// references into it. Roles: 3 '&', 4/5/6 coordinates x/y/z, 7 '#',
// 8 a strip-start index, 9 an added index.
#include "core/error.hpp"
#include "data/tokenizers/factories.hpp"
#include "data/tokenizers/strip_codec.hpp"
#include "data/tokenizers/vertex_order.hpp"

namespace meshlm {
namespace {

constexpr int kRoleSeparator = 7;
constexpr int kRoleStartIndex = 8;
constexpr int kRoleAddedIndex = 9;

// Vertices strictly ascending in sort order, at least 3 and at most
// max_vertices; '#'; strips whose first three indices ascend, each strip's
// first index not below the previous strip's; indices only of listed vertices.
class PolygenGrammar : public GrammarState {
 public:
  explicit PolygenGrammar(const TokenizerOptions& o) : bins_(o.bins), axes_(o.axes), max_vertices_(o.max_vertices) {}

  void allowed(std::vector<char>* allowed) const override {
    allowed->assign(static_cast<std::size_t>(bins_ + 2 + max_vertices_), 0);
    if (!faces_) {
      if (num_vertices_ < max_vertices_) {
        const std::int64_t hi = num_ranks(bins_) - 1 - std::max(0, 2 - num_vertices_);
        const std::int64_t lo = num_vertices_ > 0 ? sort_rank(last_vertex_, axes_, bins_) + 1 : 0;
        for (int t = 0; t < bins_; ++t) (*allowed)[t] = vertex_.can_complete_with(t, lo, hi, axes_, bins_);
      }
      if (vertex_.written == 0 && num_vertices_ >= 3) (*allowed)[bins_ + 1] = 1;
      return;
    }
    int lo = 0, hi = num_vertices_ - 1;
    if (strip_count_ == 0) {
      lo = prev_start_;
      hi = num_vertices_ - 3;
    } else if (strip_count_ < 3) {
      lo = last_index_ + 1;
      hi = num_vertices_ - 3 + strip_count_;
    }
    for (int i = std::max(lo, 0); i <= hi; ++i) (*allowed)[bins_ + 2 + i] = 1;
    if (strip_count_ >= 3) (*allowed)[bins_] = 1;
  }

  bool can_end() const override { return faces_ && strip_count_ >= 3; }

  int role_of(int token) const override {
    if (!faces_) return token == bins_ + 1 ? kRoleSeparator : role::kStartX + vertex_.written;
    if (token == bins_) return role::kRestart;
    return strip_count_ < 3 ? kRoleStartIndex : kRoleAddedIndex;
  }

  void advance(int token) override {
    std::vector<char> ok;
    allowed(&ok);
    MESHLM_CHECK(token >= 0 && token < static_cast<int>(ok.size()) && ok[token],
                 "token " << token << " is not allowed here by the grammar");
    if (!faces_) {
      if (token == bins_ + 1) {
        faces_ = true;
        return;
      }
      vertex_.xyz[vertex_.written++] = token;
      if (vertex_.written == 3) {
        last_vertex_ = vertex_.xyz;
        vertex_ = PartialVertex{};
        ++num_vertices_;
      }
      return;
    }
    if (token == bins_) {
      prev_start_ = strip_first_;
      strip_count_ = 0;
      return;
    }
    last_index_ = token - bins_ - 2;
    if (strip_count_ == 0) strip_first_ = last_index_;
    ++strip_count_;
  }

  std::unique_ptr<GrammarState> clone() const override { return std::make_unique<PolygenGrammar>(*this); }

 private:
  int bins_;
  AxisOrder axes_;
  int max_vertices_;
  bool faces_ = false;
  PartialVertex vertex_;
  int num_vertices_ = 0;
  std::array<int, 3> last_vertex_{};
  int strip_count_ = 0, last_index_ = -1, strip_first_ = 0, prev_start_ = 0;
};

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

  std::unique_ptr<GrammarState> grammar() const override { return std::make_unique<PolygenGrammar>(options()); }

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
