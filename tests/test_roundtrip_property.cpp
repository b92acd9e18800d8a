// decode(encode(m)) == m, as triangle sets, for every method on thousands of
// random meshes (fixed seed); with every face's orientation for the methods
// that keep it.
#include <catch2/catch.hpp>

#include "data/mesh/triangle_set.hpp"
#include "data/tokenizers/tokenizer.hpp"
#include "tests/test_meshes.hpp"

using namespace meshlm;

TEST_CASE("every tokenizer round-trips thousands of random meshes", "[property][roundtrip]") {
  for (int bins : {8, 128}) {
    TokenizerOptions opt;
    opt.bins = bins;
    test::RandomMeshes gen(1234u + static_cast<unsigned>(bins), bins);
    std::vector<std::unique_ptr<Tokenizer>> toks;
    for (const auto& n : tokenizer_names()) toks.push_back(make_tokenizer(n, opt));
    int meshes = 0;
    for (int i = 0; i < 2500; ++i) {
      const QuantizedMesh m = gen.next();
      if (m.faces.rows() == 0) continue;
      ++meshes;
      for (const auto& t : toks) {
        INFO("bins " << bins << ", mesh " << i << ", method " << t->name());
        const Encoded e = t->encode(m);
        REQUIRE(e.roles.size() == e.tokens.size());
        for (int tok : e.tokens) REQUIRE((tok >= 0 && tok < t->alphabet_size()));
        REQUIRE(same_triangles(t->decode(e.tokens), m));
      }
    }
    CHECK(meshes > 2000);
  }
}

TEST_CASE("bpt and edgebreaker keep every face's orientation, also where neighbours disagree", "[property][roundtrip][orientation]") {
  for (const char* name : {"bpt", "edgebreaker"}) {
    for (int bins : {8, 128}) {
      TokenizerOptions opt;
      opt.bins = bins;
      const auto tok = make_tokenizer(name, opt);
      test::RandomMeshes gen(31u + static_cast<unsigned>(bins), bins);
      for (int i = 0; i < 1500; ++i) {
        const QuantizedMesh m = gen.next();
        if (m.faces.rows() == 0) continue;
        INFO(name << " bins " << bins << " mesh " << i);
        REQUIRE(oriented_triangle_set(tok->decode(tok->encode(m).tokens)) == oriented_triangle_set(m));
        // One face flipped: still the same faces, each its own way round.
        QuantizedMesh flipped = m;
        std::swap(flipped.faces(0, 1), flipped.faces(0, 2));
        REQUIRE(oriented_triangle_set(tok->decode(tok->encode(flipped).tokens)) == oriented_triangle_set(flipped));
      }
    }
  }
}
