// bpt (block-wise indexing, patchified aggregation) on meshes worked out by
// hand, its orientation kept, its compression on a grid, and its decode
// errors. The generic round-trip, grammar and fuzz properties run it with the
// other tokenizers.
#include <catch2/catch.hpp>

#include <algorithm>
#include <map>

#include "core/error.hpp"
#include "data/mesh/triangle_set.hpp"
#include "data/tokenizers/bpt.hpp"
#include "tests/decode_position.hpp"
#include "tests/test_meshes.hpp"

using namespace meshlm;
using test::error_position;
using test::grid_mesh;
using test::make_mesh;

TEST_CASE("bpt layout: 8^3 blocks of 16^3 cells at 128 bins, partial last blocks", "[bpt]") {
  const BptLayout L(128, 16);
  CHECK(L.blocks == 8);
  CHECK(L.alphabet_size() == 2 * 4096 + 512);
  for (const std::array<int, 3> p : {std::array<int, 3>{0, 0, 0}, {127, 127, 127}, {17, 100, 3}, {15, 16, 31}})
    CHECK(L.vertex(L.block_of(p), L.offset_of(p)) == p);
  const BptLayout partial(20, 16);  // two blocks per axis, the second 4 cells wide
  CHECK(partial.blocks == 2);
  CHECK_FALSE(partial.valid(partial.vertex(partial.block_of({16, 0, 0}), partial.offset_of({20, 0, 0}) )));
  CHECK(BptLayout(8, 16).block == 8);  // a block never exceeds the grid
}

// 2048 bins in blocks of 1 make 2048^3 block tokens: the int arithmetic
// wrapped and the tokenizer failed its own round trips without a word.
TEST_CASE("bpt and edgebreaker refuse an alphabet no embedding holds, naming bins, block and references", "[bpt][bad-input]") {
  CHECK_THROWS_WITH(BptLayout(2048, 1, 32), Catch::Contains("bins 2048") && Catch::Contains("bpt block 1") &&
                                                Catch::Contains("32 references") && Catch::Contains("8589934658 tokens"));
  TokenizerOptions o;
  o.bins = 2048;
  o.bpt_block = 1;
  for (const char* name : {"bpt", "edgebreaker"}) {
    INFO(name);
    CHECK_THROWS_WITH(make_tokenizer(name, o), Catch::Contains("bins 2048") && Catch::Contains("an embedding may hold"));
  }
  o.bpt_block = 128;  // 2 * 128^3 offsets + 16^3 blocks: large, and held
  CHECK(make_tokenizer("bpt", o)->alphabet_size() == 2 * 128 * 128 * 128 + 16 * 16 * 16 + 2 * 32);
  o.bins = kMaxAlphabetSize + 1;
  CHECK_THROWS_WITH(make_tokenizer("amt", o), Catch::Contains("bins must be in [2, 16777216]"));
}

TEST_CASE("bpt: a closed fan is one patch, the ring closed by repeating its first vertex", "[bpt]") {
  // Centre (5,5,5) and a hexagon around it in one block, counter-clockwise.
  const std::vector<std::array<int, 3>> v = {{5, 5, 5}, {8, 5, 5}, {7, 8, 5}, {3, 8, 5}, {2, 5, 5}, {3, 2, 5}, {7, 2, 5}};
  std::vector<std::array<int, 3>> f;
  for (int i = 0; i < 6; ++i) f.push_back({0, 1 + i, 1 + (i + 1) % 6});
  const QuantizedMesh fan = make_mesh(v, f);
  const auto tok = make_tokenizer("bpt");
  const BptLayout L(128, 16);
  const Encoded e = tok->encode(fan);
  // The block, the centre (the vertex with the most faces), then the ring
  // from its lowest vertex in sort order (z, y, x), (3,2,5), round to it again.
  const std::vector<std::array<int, 3>> ring = {{3, 2, 5}, {7, 2, 5}, {8, 5, 5}, {7, 8, 5}, {3, 8, 5}, {2, 5, 5}, {3, 2, 5}};
  std::vector<int> expected = {L.first_block() + 0, L.first_centre_offset() + L.offset_of({5, 5, 5})};
  for (const auto& p : ring) expected.push_back(L.offset_of(p));
  CHECK(e.tokens == expected);
  CHECK(e.roles == std::vector<int>{4, 5, 6, 6, 6, 6, 6, 6, 6});
  CHECK(oriented_triangle_set(tok->decode(e.tokens)) == oriented_triangle_set(fan));
}

TEST_CASE("bpt: a block token only where the block changes", "[bpt]") {
  // (0,0,0), (20,0,0) and (0,20,0) lie in blocks 0, 64 and 8.
  const QuantizedMesh m = make_mesh({{0, 0, 0}, {20, 0, 0}, {0, 20, 0}, {1, 1, 0}}, {{0, 1, 2}, {0, 2, 3}});
  const auto tok = make_tokenizer("bpt");
  const BptLayout L(128, 16);
  const Encoded e = tok->encode(m);
  const int b = L.first_block(), c = L.first_centre_offset();
  // One fan around (0,0,0) (the lower of the two vertices with two faces):
  // ring (20,0,0) (0,20,0) (1,1,0), each in another block than the one before.
  CHECK(e.tokens == std::vector<int>{b, c + 0, b + 64, L.offset_of({20, 0, 0}), b + 8, L.offset_of({0, 20, 0}), b,
                                     L.offset_of({1, 1, 0})});
  CHECK(oriented_triangle_set(tok->decode(e.tokens)) == oriented_triangle_set(m));
}

TEST_CASE("bpt compresses a grid below 0.3 of the naive sequence, three quarters of amt", "[bpt]") {
  const QuantizedMesh grid = grid_mesh(20, 6, [](int i, int j) { return (i * j) % 7; });
  const auto bpt = make_tokenizer("bpt");
  const double s_ratio = static_cast<double>(bpt->encode(grid).tokens.size()) / (9.0 * static_cast<double>(grid.faces.rows()));
  const double amt = static_cast<double>(make_tokenizer("amt")->encode(grid).tokens.size()) / (9.0 * static_cast<double>(grid.faces.rows()));
  INFO("bpt S_Ratio " << s_ratio << ", amt " << amt);
  CHECK(s_ratio < 0.30);
  CHECK(s_ratio < 0.75 * amt);
}

TEST_CASE("bpt decode errors name the position and the reason", "[bpt][decode]") {
  const auto tok = make_tokenizer("bpt");
  const BptLayout L(128, 16);
  const int b = L.first_block(), c = L.first_centre_offset();
  CHECK(error_position(*tok, {}) == 0);
  CHECK(error_position(*tok, {5}) == 0);                             // a vertex before any block
  CHECK(error_position(*tok, {b, b + 1}) == 1);                      // two blocks in a row
  CHECK(error_position(*tok, {b, 1, 2}) == 1);                       // a ring vertex before any centre
  CHECK(error_position(*tok, {b, c, 1, c, 2}) == 3);                 // a patch of one ring vertex
  CHECK(error_position(*tok, {b, c, 0}) == 2);                       // ring vertex = centre
  CHECK(error_position(*tok, {b, c, 1, 1}) == 3);                    // ring vertex repeated
  CHECK(error_position(*tok, {b, c, 1, b, 2}) == 3);                 // block 0 again
  CHECK(error_position(*tok, {b, c, 1, b + 1}) == 4);                // ends after a block token
  CHECK(error_position(*tok, {b, c, 1}) == 3);                       // ends with one ring vertex
  CHECK(error_position(*tok, {b, c, 1, 16, tok->alphabet_size()}) == 4);  // outside the alphabet
  CHECK_THROWS_WITH(tok->decode({b, c, 1, 1}), Catch::Contains("repeats"));
  TokenizerOptions partial;
  partial.bins = 20;
  const BptLayout P(20, 16);
  // Block (1,0,0) is 4 cells wide in x: offset x = 5 lies outside the grid.
  CHECK_THROWS_WITH(make_tokenizer("bpt", partial)->decode({P.first_block() + 4, P.first_centre_offset() + 5 * 256, 0, 1}),
                    Catch::Contains("token 1") && Catch::Contains("outside the grid"));
  // (0,0,1) (0,1,0) (1,0,0) around (0,0,0): two faces.
  CHECK(tok->decode({b, c, 1, 16, 256}).faces.rows() == 2);
}

TEST_CASE("bpt references: a recent vertex in another block is one token, and each saves one", "[bpt]") {
  // A grid across many blocks (6 bins apart), so fans keep returning to
  // vertices of earlier rings in other blocks.
  const QuantizedMesh grid = grid_mesh(12, 11, [](int i, int j) { return (i + j) % 5; });
  TokenizerOptions none;
  none.bpt_refs = 0;
  const auto with = make_tokenizer("bpt"), without = make_tokenizer("bpt", none);
  const BptLayout L(128, 16, TokenizerOptions{}.bpt_refs);
  const Encoded e = with->encode(grid), e0 = without->encode(grid);
  const long refs = std::count_if(e.tokens.begin(), e.tokens.end(), [&](int t) { return t >= L.first_ring_ref(); });
  CHECK(refs > 0);
  // The same vertices in the same order: a reference stands for a block and
  // an offset, nothing else changes.
  CHECK(static_cast<long>(e0.tokens.size()) - static_cast<long>(e.tokens.size()) == refs);
  CHECK(oriented_triangle_set(with->decode(e.tokens)) == oriented_triangle_set(grid));
  CHECK(oriented_triangle_set(without->decode(e0.tokens)) == oriented_triangle_set(grid));
}

TEST_CASE("bpt references decode by hand, and bad ones name their position", "[bpt][decode]") {
  const auto tok = make_tokenizer("bpt");
  const BptLayout L(128, 16, TokenizerOptions{}.bpt_refs);
  const int b = L.first_block(), c = L.first_centre_offset(), r = L.first_ring_ref(), cr = L.first_centre_ref();
  // Centre (0,0,0), ring (16,0,0) (16,0,1) in block 64; then centre (0,0,0)
  // again by reference (the third most recent), ring (0,0,1) and (16,0,0),
  // the latter by reference: recent is (16,0,0) (16,0,1) (0,0,0) (0,0,1).
  const std::vector<int> tokens = {b, c, b + 64, 0, 1, cr + 2, 1, r + 3};
  const QuantizedMesh m = tok->decode(tokens);
  CHECK(oriented_triangle_set(m) ==
        oriented_triangle_set(make_mesh({{0, 0, 0}, {16, 0, 0}, {16, 0, 1}, {0, 0, 1}}, {{0, 1, 2}, {0, 3, 1}})));
  const auto grammar = tok->grammar();
  for (int t : tokens) grammar->advance(t);  // throws for a token it masks
  CHECK(grammar->can_end());
  CHECK(error_position(*tok, {b, c, r}) == 2);           // (0,0,0) is in the current block
  CHECK(error_position(*tok, {b, c, r + 5}) == 2);       // only one vertex written
  CHECK(error_position(*tok, {b, c, b + 64, r}) == 3);   // a block is followed by an offset
  CHECK(error_position(*tok, {b, c, b + 64, 0, r}) == 4);  // ref 0 is (16,0,0), the vertex before
  CHECK(error_position(*tok, {b, c, b + 64, 0, r + 1}) == 4);  // ref 1 is the centre
  CHECK_THROWS_WITH(tok->decode({b, c, r + 5}), Catch::Contains("not written"));
}
