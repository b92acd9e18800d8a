// AMT on hand-made meshes whose token sequences can be worked out on paper,
// and against the literal reference loop on random meshes.
#include <catch2/catch.hpp>

#include "data/mesh/sort.hpp"
#include "data/mesh/triangle_set.hpp"
#include "data/tokenizers/tokenizer.hpp"
#include "tests/reference_amt.hpp"
#include "tests/test_meshes.hpp"

using namespace meshlm;
using test::make_mesh;

namespace {
std::vector<int> amt(const QuantizedMesh& m) { return make_tokenizer("amt")->encode(m).tokens; }
constexpr int kAmp = 128;
}  // namespace

TEST_CASE("amt: two triangles sharing an edge form one strip", "[amt]") {
  // Sorted by (z, y, x): v0 (0,0,0), v1 (1,0,0), v2 (0,1,0), v3 (1,1,0).
  const auto m = make_mesh({{1, 1, 0}, {0, 0, 0}, {0, 1, 0}, {1, 0, 0}}, {{1, 3, 2}, {3, 0, 2}});
  CHECK(amt(m) == std::vector<int>{0, 0, 0, 1, 0, 0, 0, 1, 0, 1, 1, 0});
}

TEST_CASE("amt: a strip of four triangles needs one vertex per added face", "[amt]") {
  // Zig-zag strip along x: bottom row y=0, top row y=1.
  const auto m = make_mesh({{0, 0, 0}, {0, 1, 0}, {1, 0, 0}, {1, 1, 0}, {2, 0, 0}, {2, 1, 0}},
                           {{0, 2, 1}, {2, 3, 1}, {2, 4, 3}, {4, 5, 3}});
  // Sorted: (0,0,0)=0 (1,0,0)=1 (2,0,0)=2 (0,1,0)=3 (1,1,0)=4 (2,1,0)=5
  // Faces: {0,1,3} {1,3,4} {1,2,4} {2,4,5}. Start 0,1,3; edge (1,3) -> 4;
  // edge (3,4): nothing -> '&'; start {1,2,4}; edge (2,4) -> 5.
  CHECK(amt(m) == std::vector<int>{0, 0, 0, 1, 0, 0, 0, 1, 0, 1, 1, 0, kAmp, 1, 0, 0, 2, 0, 0, 1, 1, 0, 2, 1, 0});
}

TEST_CASE("amt: a fan is walked around its centre", "[amt]") {
  // Centre (0,0,0) = 0, rim (1,0,0)=1, (0,1,0)=2, (1,1,0)=3 ... in sort order.
  const auto m = make_mesh({{0, 0, 0}, {1, 0, 0}, {0, 1, 0}, {1, 1, 0}}, {{0, 1, 3}, {0, 3, 2}});
  // Faces {0,1,3} {0,2,3}. Start 0 1 3; edge (1,3): common neighbour 0 is
  // already used -> '&'; start 0 2 3.
  CHECK(amt(m) == std::vector<int>{0, 0, 0, 1, 0, 0, 1, 1, 0, kAmp, 0, 0, 0, 0, 1, 0, 1, 1, 0});
  CHECK(amt(m) == test::reference_amt_tokens(sort_mesh(m)));
}

TEST_CASE("amt: disconnected triangles are separated by '&'", "[amt]") {
  const auto m = make_mesh({{0, 0, 0}, {1, 0, 0}, {0, 1, 0}, {5, 5, 5}, {6, 5, 5}, {5, 6, 5}}, {{3, 4, 5}, {0, 1, 2}});
  CHECK(amt(m) == std::vector<int>{0, 0, 0, 1, 0, 0, 0, 1, 0, kAmp, 5, 5, 5, 6, 5, 5, 5, 6, 5});
}

TEST_CASE("amt: a tetrahedron", "[amt]") {
  // Sorted: (0,0,0)=0 (1,0,0)=1 (0,1,0)=2 (0,0,1)=3.
  const auto m = make_mesh({{0, 0, 1}, {0, 1, 0}, {1, 0, 0}, {0, 0, 0}}, {{3, 2, 1}, {3, 0, 2}, {3, 1, 0}, {2, 0, 1}});
  // Faces {0,1,2} {0,1,3} {0,2,3} {1,2,3}. Start 0 1 2; edge (1,2): 0 used,
  // 3 -> face {1,2,3}; edge (2,3): 0 -> {0,2,3}; edge (3,0): 1 -> {0,1,3}.
  CHECK(amt(m) == std::vector<int>{0, 0, 0, 1, 0, 0, 0, 1, 0, 0, 0, 1, 0, 0, 0, 1, 0, 0});
  CHECK(amt(m) == test::reference_amt_tokens(sort_mesh(m)));
}

TEST_CASE("amt: an edge shared by three faces (non-manifold)", "[amt]") {
  const auto m = make_mesh({{0, 0, 0}, {1, 0, 0}, {0, 1, 0}, {0, 0, 1}, {1, 1, 1}}, {{0, 1, 2}, {0, 1, 3}, {0, 1, 4}});
  // Sorted: 0 (0,0,0), 1 (1,0,0), 2 (0,1,0), 3 (0,0,1), 4 (1,1,1). Each face's
  // last edge (1, k) has only the used neighbour 0, so each is its own strip.
  CHECK(amt(m) == std::vector<int>{0, 0, 0, 1, 0, 0, 0, 1, 0, kAmp, 0, 0, 0, 1, 0, 0, 0, 0, 1, kAmp,
                                   0, 0, 0, 1, 0, 0, 1, 1, 1});
  const auto back = make_tokenizer("amt")->decode(amt(m));
  CHECK(same_triangles(back, m));
}

TEST_CASE("amt: roles follow the reference face_ids", "[amt]") {
  const auto m = make_mesh({{0, 0, 0}, {1, 0, 0}, {0, 1, 0}, {1, 1, 0}, {5, 5, 5}, {6, 5, 5}, {5, 6, 5}},
                           {{0, 1, 2}, {1, 2, 3}, {4, 5, 6}});
  const Encoded e = make_tokenizer("amt")->encode(m);
  REQUIRE(e.tokens.size() == e.roles.size());
  CHECK(e.roles == std::vector<int>{4, 5, 6, 4, 5, 6, 4, 5, 6, 7, 8, 9, 3, 4, 5, 6, 4, 5, 6, 4, 5, 6});
}

TEST_CASE("amt equals the literal reference loop on random meshes", "[amt][property]") {
  test::RandomMeshes gen(20261214);
  const auto tok = make_tokenizer("amt");
  for (int i = 0; i < 500; ++i) {
    const QuantizedMesh m = gen.next();
    if (m.faces.rows() == 0) continue;
    INFO("mesh " << i);
    REQUIRE(tok->encode(m).tokens == test::reference_amt_tokens(sort_mesh(m)));
  }
}
