// edgebreaker on meshes worked out by hand (a tetrahedron's C L E), on a
// torus (a handle), holes, several components, flipped and non-manifold
// faces, its S reach, and its decode errors. The generic round-trip, grammar
// and fuzz properties run it with the other tokenizers.
#include <catch2/catch.hpp>

#include <cmath>

#include "core/error.hpp"
#include "data/mesh/triangle_set.hpp"
#include "data/tokenizers/edgebreaker.hpp"
#include "tests/decode_position.hpp"
#include "tests/test_meshes.hpp"

using namespace meshlm;
using test::error_position;
using test::make_mesh;

namespace {

const EdgebreakerLayout kLayout(128, 16, TokenizerOptions{}.edgebreaker_reach);

// A closed, consistently oriented torus of n x m quads, two faces each.
QuantizedMesh torus(int n, int m) {
  std::vector<std::array<int, 3>> v, f;
  const double pi = std::acos(-1.0);
  for (int i = 0; i < n; ++i)
    for (int j = 0; j < m; ++j) {
      const double u = 2 * pi * i / n, w = 2 * pi * j / m, r = 40 + 16 * std::cos(w);
      v.push_back({static_cast<int>(std::lround(64 + r * std::cos(u))), static_cast<int>(std::lround(64 + r * std::sin(u))),
                   static_cast<int>(std::lround(64 + 16 * std::sin(w)))});
    }
  auto id = [&](int i, int j) { return (i % n) * m + j % m; };
  for (int i = 0; i < n; ++i)
    for (int j = 0; j < m; ++j) {
      f.push_back({id(i, j), id(i + 1, j), id(i + 1, j + 1)});
      f.push_back({id(i, j), id(i + 1, j + 1), id(i, j + 1)});
    }
  return clean(make_mesh(v, f));
}

// An open grid of n x n vertices: one hole, its border.
QuantizedMesh grid(int n) {
  return test::grid_mesh(n, 7, [](int i, int j) { return (i * j) % 5; });
}

double s_ratio(const Encoded& e, const QuantizedMesh& m) {
  return static_cast<double>(e.tokens.size()) / (9.0 * static_cast<double>(m.faces.rows()));
}

}  // namespace

TEST_CASE("edgebreaker: a tetrahedron is its first face, then C L E", "[edgebreaker]") {
  // Outward faces; in sort order (z, y, x) the vertices are 0, 1, 2, 3.
  const QuantizedMesh tet = make_mesh({{0, 0, 0}, {10, 0, 0}, {0, 10, 0}, {0, 0, 10}}, {{0, 2, 1}, {0, 1, 3}, {0, 3, 2}, {1, 2, 3}});
  const auto tok = make_tokenizer("edgebreaker");
  const Encoded e = tok->encode(tet);
  const EdgebreakerLayout& L = kLayout;
  // First face (0,2,1); across its gate 0 -> 2 lies (0,3,2) with a new tip 3
  // (C); across 0 -> 3 lies (0,1,3), whose tip 1 is the vertex before the
  // gate (L); the loop left, 1 3 2, closes with the last face (E).
  CHECK(e.tokens == std::vector<int>{L.first_block(), L.vertices.offset_of({0, 0, 0}), L.vertices.offset_of({0, 10, 0}),
                                     L.vertices.offset_of({10, 0, 0}), L.vertices.offset_of({0, 0, 10}), L.backward(1), L.end_label()});
  CHECK(e.roles == std::vector<int>{4, 5, 5, 5, 6, 7, 7});
  CHECK(oriented_triangle_set(tok->decode(e.tokens)) == oriented_triangle_set(tet));
  CHECK(tok->alphabet_size() == 4096 + 512 + 3 + 2 * 32);
}

TEST_CASE("edgebreaker: a torus (a handle) round-trips with every face's orientation", "[edgebreaker]") {
  const QuantizedMesh t = torus(12, 8);
  REQUIRE(t.faces.rows() == 192);
  REQUIRE(t.vertices.rows() == 96);  // V - E + F = 96 - 288 + 192 = 0: genus 1
  const auto tok = make_tokenizer("edgebreaker");
  const Encoded e = tok->encode(t);
  CHECK(oriented_triangle_set(tok->decode(e.tokens)) == oriented_triangle_set(t));
  // A closed surface: one label per face and each vertex about once.
  INFO("S_Ratio " << s_ratio(e, t));
  CHECK(s_ratio(e, t) < 0.25);
  CHECK(std::count(e.tokens.begin(), e.tokens.end(), kLayout.boundary()) == 0);
  CHECK(std::count(e.tokens.begin(), e.tokens.end(), kLayout.restart()) == 0);

  // With S reaching one place only, far tips are written as vertices again:
  // longer, still exact.
  TokenizerOptions near;
  near.edgebreaker_reach = 1;
  const auto short_reach = make_tokenizer("edgebreaker", near);
  const Encoded n = short_reach->encode(t);
  CHECK(n.tokens.size() > e.tokens.size());
  CHECK(oriented_triangle_set(short_reach->decode(n.tokens)) == oriented_triangle_set(t));
}

TEST_CASE("edgebreaker: holes cost B labels, none at the end, components are joined by '&'", "[edgebreaker]") {
  const auto tok = make_tokenizer("edgebreaker");
  const QuantizedMesh g = grid(9);
  const Encoded e = tok->encode(g);
  CHECK(oriented_triangle_set(tok->decode(e.tokens)) == oriented_triangle_set(g));
  CHECK(std::count(e.tokens.begin(), e.tokens.end(), kLayout.boundary()) > 0);
  CHECK(e.tokens.back() != kLayout.boundary());
  CHECK(s_ratio(e, g) < 0.3);

  // Two triangles apart: the second component follows '&' (no B's before it).
  const QuantizedMesh two = make_mesh({{0, 0, 0}, {3, 0, 0}, {0, 3, 0}, {50, 50, 50}, {53, 50, 50}, {50, 53, 50}}, {{0, 1, 2}, {3, 4, 5}});
  const Encoded t = tok->encode(two);
  const auto& V = kLayout.vertices;
  CHECK(t.tokens == std::vector<int>{kLayout.first_block(), V.offset_of({0, 0, 0}), V.offset_of({3, 0, 0}), V.offset_of({0, 3, 0}),
                                     kLayout.restart(), kLayout.first_block() + V.block_of({50, 50, 50}), V.offset_of({50, 50, 50}),
                                     V.offset_of({53, 50, 50}), V.offset_of({50, 53, 50})});
  CHECK(t.roles == std::vector<int>{4, 5, 5, 5, 3, 4, 5, 5, 5});
  CHECK(oriented_triangle_set(tok->decode(t.tokens)) == oriented_triangle_set(two));
}

TEST_CASE("edgebreaker: a fin of four faces on one edge, two each way round", "[edgebreaker]") {
  // A fin: four faces on one edge, two of each orientation.
  const QuantizedMesh fin = make_mesh({{0, 0, 0}, {9, 0, 0}, {4, 9, 0}, {4, 9, 9}, {4, 0, 9}, {4, 3, 12}},
                                      {{0, 1, 2}, {1, 0, 3}, {0, 1, 4}, {1, 0, 5}});
  const auto tok = make_tokenizer("edgebreaker");
  CHECK(oriented_triangle_set(tok->decode(tok->encode(fin).tokens)) == oriented_triangle_set(fin));
}

TEST_CASE("edgebreaker decode errors name the position and the reason", "[edgebreaker][decode]") {
  const auto tok = make_tokenizer("edgebreaker");
  const EdgebreakerLayout& L = kLayout;
  const int b = L.first_block(), o0 = 0, o1 = L.vertices.offset_of({1, 0, 0}), o2 = L.vertices.offset_of({0, 1, 0}),
            o3 = L.vertices.offset_of({0, 0, 1});
  CHECK(error_position(*tok, {}) == 0);
  CHECK(error_position(*tok, {o0}) == 0);                              // an offset before any block
  CHECK(error_position(*tok, {L.restart()}) == 0);                     // '&' first
  CHECK(error_position(*tok, {b, b + 1}) == 1);                        // two blocks in a row
  CHECK(error_position(*tok, {b, o0, o1, L.boundary()}) == 3);         // a label inside the first face
  CHECK(error_position(*tok, {b, o0, o1, o0}) == 3);                   // first face repeats a vertex
  CHECK(error_position(*tok, {b, o0, o1}) == 3);                       // ends inside the first face
  CHECK(error_position(*tok, {b, o0, o1, o2, b}) == 4);                // the current block again
  CHECK(error_position(*tok, {b, o0, o1, o2, b + 1}) == 5);            // ends after a block
  CHECK(error_position(*tok, {b, o0, o1, o2, o0}) == 4);               // C on the gate's own end
  CHECK(error_position(*tok, {b, o0, o1, o2, L.forward(1)}) == 4);     // R on a loop of 3 (E closes it)
  CHECK(error_position(*tok, {b, o0, o1, o2, o3, L.forward(3)}) == 5); // S+3 past a loop of 4
  CHECK(error_position(*tok, {b, o0, o1, o2, L.end_label(), L.boundary()}) == 5);  // a label after the border closed
  CHECK(error_position(*tok, {b, o0, o1, o2, L.end_label(), o3}) == 5);            // a vertex then too
  CHECK(error_position(*tok, {b, o0, o1, o2, L.alphabet_size()}) == 4);
  CHECK_THROWS_WITH(tok->decode({b, o0, o1, o2, o3, L.forward(3)}), Catch::Contains("S+3") && Catch::Contains("loop has 4"));
  CHECK_THROWS_WITH(tok->decode({b, o0, o1, o2, L.end_label(), L.boundary()}), Catch::Contains("'&'"));
  // Decodes: a triangle with a boundary, one with a second face, and two
  // components; the end may leave open edges (the B's are implied).
  CHECK(tok->decode({b, o0, o1, o2, L.boundary()}).faces.rows() == 1);
  CHECK(tok->decode({b, o0, o1, o2, o3}).faces.rows() == 2);
  CHECK(tok->decode({b, o0, o1, o2, L.restart(), o3, o1, o2}).faces.rows() == 2);
}
