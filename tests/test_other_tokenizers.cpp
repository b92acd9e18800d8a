// naive, unsort, amt_swap and polygen_amt on meshes worked out by hand, and
// the registry.
#include <catch2/catch.hpp>

#include "core/error.hpp"
#include "data/mesh/triangle_set.hpp"
#include "data/tokenizers/tokenizer.hpp"
#include "tests/test_meshes.hpp"

using namespace meshlm;
using test::make_mesh;

namespace {
// In sort order: (0,0,0)=s0 (1,0,0)=s1 (0,1,0)=s2 (1,1,0)=s3; faces {s0,s1,s2}, {s1,s2,s3}.
QuantizedMesh two_triangles() { return make_mesh({{1, 1, 0}, {0, 0, 0}, {0, 1, 0}, {1, 0, 0}}, {{1, 3, 2}, {3, 0, 2}}); }
}  // namespace

TEST_CASE("naive: sorted faces, 9 tokens each, roles by position in the face", "[naive]") {
  const Encoded e = make_tokenizer("naive")->encode(two_triangles());
  CHECK(e.tokens == std::vector<int>{0, 0, 0, 1, 0, 0, 0, 1, 0, 1, 0, 0, 0, 1, 0, 1, 1, 0});
  CHECK(e.roles == std::vector<int>{4, 5, 6, 7, 8, 9, 10, 11, 12, 4, 5, 6, 7, 8, 9, 10, 11, 12});
}

TEST_CASE("unsort: faces and their vertices in file order", "[unsort]") {
  const Encoded e = make_tokenizer("unsort")->encode(two_triangles());
  CHECK(e.tokens == std::vector<int>{0, 0, 0, 1, 0, 0, 0, 1, 0, 1, 0, 0, 1, 1, 0, 0, 1, 0});
}

TEST_CASE("amt_swap: the swap step continues a fan that amt must restart", "[amt_swap]") {
  // Faces {0,1,3} and {0,2,3} around centre (0,0,0): after (0,1,3) the normal
  // edge (1,3) is exhausted; the swap edge (0,3) reaches vertex 2.
  const auto fan = make_mesh({{0, 0, 0}, {1, 0, 0}, {0, 1, 0}, {1, 1, 0}}, {{0, 1, 3}, {0, 3, 2}});
  const Encoded e = make_tokenizer("amt_swap")->encode(fan);
  CHECK(e.tokens == std::vector<int>{0, 0, 0, 1, 0, 0, 1, 1, 0, 129, 0, 1, 0});
  CHECK(e.roles == std::vector<int>{4, 5, 6, 4, 5, 6, 4, 5, 6, 10, 7, 8, 9});
  CHECK(same_triangles(make_tokenizer("amt_swap")->decode(e.tokens), fan));
  // Without the swap it is two strips.
  CHECK(make_tokenizer("amt")->encode(fan).tokens.size() == 19);
}

TEST_CASE("amt_swap: a swap inside a strip, then normal steps from the swapped face", "[amt_swap]") {
  // A strip where each next face shares (b, c): identical to amt.
  const auto m = make_mesh({{0, 0, 0}, {0, 1, 0}, {1, 0, 0}, {1, 1, 0}, {2, 0, 0}, {2, 1, 0}},
                           {{0, 2, 1}, {2, 3, 1}, {2, 4, 3}, {4, 5, 3}});
  const auto swap = make_tokenizer("amt_swap")->encode(m).tokens;
  const auto plain = make_tokenizer("amt")->encode(m).tokens;
  // amt restarts after (1,3,4). amt_swap: current (a,b,c) = (1,3,4), edge
  // (3,4) is exhausted, the swap face (a,c,d) = (1,4,2) is next, then the
  // normal step from (1,4,2) over edge (4,2) reaches 5.
  CHECK(swap == std::vector<int>{0, 0, 0, 1, 0, 0, 0, 1, 0, 1, 1, 0, 129, 2, 0, 0, 2, 1, 0});
  CHECK(plain.size() == 25);
}

TEST_CASE("polygen_amt: vertex list, separator, strips of indices", "[polygen_amt]") {
  const auto tok = make_tokenizer("polygen_amt");
  const Encoded e = tok->encode(two_triangles());
  CHECK(e.tokens == std::vector<int>{0, 0, 0, 1, 0, 0, 0, 1, 0, 1, 1, 0, 129, 130, 131, 132, 133});
  CHECK(e.roles == std::vector<int>{4, 5, 6, 4, 5, 6, 4, 5, 6, 4, 5, 6, 7, 8, 8, 8, 9});
  CHECK(tok->alphabet_size() == 130 + 4096);
  TokenizerOptions small;
  small.max_vertices = 3;
  CHECK_THROWS_WITH(make_tokenizer("polygen_amt", small)->encode(two_triangles()), Catch::Contains("max_vertices"));
}

TEST_CASE("registry: every name, alphabet sizes, unknown names listed", "[tokenizer]") {
  CHECK(tokenizer_names() == std::vector<std::string>{"naive", "unsort", "polygen_amt", "amt", "amt_swap", "bpt", "edgebreaker"});
  for (const auto& n : tokenizer_names()) CHECK(make_tokenizer(n)->name() == n);
  CHECK(make_tokenizer("amt")->alphabet_size() == 129);  // model vocabulary 129 + 3 = 132
  CHECK(make_tokenizer("amt_swap")->alphabet_size() == 130);
  CHECK(make_tokenizer("naive")->alphabet_size() == 128);
  CHECK(make_tokenizer("bpt")->alphabet_size() == 2 * 4096 + 512 + 2 * 32);  // offsets, centre offsets, blocks, references
  CHECK_THROWS_WITH(make_tokenizer("amt-swap"), Catch::Contains("unknown tokenizer 'amt-swap'") && Catch::Contains("amt_swap"));
}

TEST_CASE("tokenizers respect the configured bin count", "[tokenizer]") {
  TokenizerOptions opt;
  opt.bins = 16;
  const auto m = make_mesh({{0, 0, 0}, {15, 0, 0}, {0, 15, 0}, {5, 5, 5}, {6, 5, 5}, {5, 6, 5}}, {{0, 1, 2}, {3, 4, 5}}, 16);
  const Encoded e = make_tokenizer("amt", opt)->encode(m);
  CHECK(std::count(e.tokens.begin(), e.tokens.end(), 16) == 1);  // '&' = bins
  CHECK(same_triangles(make_tokenizer("amt", opt)->decode(e.tokens), m));
}
