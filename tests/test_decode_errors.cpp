// decode never crashes: random and mutated sequences either decode or throw a
// DecodeError whose position lies inside the sequence (or at its end).
#include <catch2/catch.hpp>

#include <algorithm>
#include <random>
#include <tuple>

#include "core/error.hpp"
#include "data/tokenizers/bpt.hpp"
#include "data/tokenizers/tokenizer.hpp"
#include "tests/decode_position.hpp"
#include "tests/test_meshes.hpp"

using namespace meshlm;
using test::error_position;

TEST_CASE("decode errors name the offending position", "[decode]") {
  const auto amt = make_tokenizer("amt");
  CHECK(error_position(*amt, {}) == 0);
  CHECK(error_position(*amt, {128}) == 0);                                    // '&' first
  CHECK(error_position(*amt, {1, 2, 3, 4, 5, 6, 128}) == 6);                  // strip of 2 vertices
  CHECK(error_position(*amt, {1, 2, 3, 4, 5, 6, 7, 8, 9, 128, 128}) == 10);   // '&' '&'
  CHECK(error_position(*amt, {1, 2, 3, 4, 5, 6, 7, 8, 9, 10}) == 10);         // ends inside a vertex
  CHECK(error_position(*amt, {1, 2, 3, 4, 5, 6, 7, 8, 9, 128}) == 10);        // ends with '&'
  CHECK(error_position(*amt, {1, 2, 3, 4, 500, 6, 7, 8, 9}) == 4);            // outside the alphabet
  CHECK(error_position(*amt, {1, 2, 3, 4, 128, 6, 7, 8, 9}) == 4);            // '&' inside a vertex
  CHECK(error_position(*amt, {1, 2, -1}) == 2);

  const auto swap = make_tokenizer("amt_swap");
  CHECK(error_position(*swap, {1, 2, 3, 129, 4, 5, 6, 7, 8, 9}) == 3);        // '$' before the first face
  CHECK(error_position(*swap, {1, 2, 3, 4, 5, 6, 7, 8, 9, 129, 129}) == 10);  // '$' '$'
  CHECK(error_position(*swap, {1, 2, 3, 4, 5, 6, 7, 8, 9, 129}) == 10);       // ends after '$'

  const auto naive = make_tokenizer("naive");
  CHECK(error_position(*naive, {1, 2, 3, 4, 5, 6, 7, 8}) == 8);
  CHECK(error_position(*naive, {1, 2, 3, 4, 5, 6, 7, 8, 128}) == 8);

  const auto poly = make_tokenizer("polygen_amt");
  CHECK(error_position(*poly, {1, 2, 3, 4, 5, 6, 7, 8, 9}) == 9);             // no '#'
  CHECK(error_position(*poly, {129, 130, 131, 132}) == 0);                    // no vertex
  CHECK(error_position(*poly, {1, 2, 3, 4, 5, 6, 7, 8, 9, 129, 130, 131, 133}) == 12);  // index 3 of 3
  CHECK(error_position(*poly, {1, 2, 3, 4, 5, 6, 7, 8, 9, 129, 130, 131}) == 12);       // 2-vertex strip
  CHECK(error_position(*poly, {1, 2, 3, 4, 5, 6, 7, 8, 9, 129}) == 10);                 // no face
}

TEST_CASE("decode survives random and mutated sequences", "[decode][property]") {
  std::mt19937 rng(77);
  test::RandomMeshes gen(99);
  for (const auto& name : tokenizer_names()) {
    const auto t = make_tokenizer(name);
    // The whole alphabet, and most often the tokens beside the edges of its
    // sections (where a fresh grammar's role changes: coordinates, '&', bpt's
    // blocks and references, edgebreaker's labels), where off-by-one
    // mistakes live.
    std::uniform_int_distribution<int> any(-3, t->alphabet_size() + 3);
    const auto fresh = t->grammar();
    std::vector<int> edges = {0, t->alphabet_size()};
    for (int v = 1; v < t->alphabet_size(); ++v)
      if (fresh->role_of(v) != fresh->role_of(v - 1)) edges.push_back(v);
    std::uniform_int_distribution<std::size_t> pick_edge(0, edges.size() - 1);
    std::uniform_int_distribution<int> offset(-3, 3);
    auto near_special = [&](std::mt19937& r) { return edges[pick_edge(r)] + offset(r); };
    int decoded = 0, rejected = 0;
    for (int i = 0; i < 3000; ++i) {
      std::vector<int> tokens;
      if (i % 2 == 0) {
        const int n = std::uniform_int_distribution<int>(0, 60)(rng);
        for (int k = 0; k < n; ++k) tokens.push_back(k % 3 == 0 ? near_special(rng) : any(rng));
      } else {  // a valid sequence with a few tokens changed, dropped or cut
        tokens = t->encode(gen.next()).tokens;
        const int edits = std::uniform_int_distribution<int>(1, 3)(rng);
        for (int k = 0; k < edits && !tokens.empty(); ++k) {
          const std::size_t at = std::uniform_int_distribution<std::size_t>(0, tokens.size() - 1)(rng);
          switch (k % 3) {
            case 0: tokens[at] = near_special(rng); break;
            case 1: tokens.erase(tokens.begin() + static_cast<long>(at)); break;
            default: tokens.resize(at); break;
          }
        }
      }
      try {
        const QuantizedMesh m = t->decode(tokens);
        for (Eigen::Index f = 0; f < m.faces.rows(); ++f)
          for (int c = 0; c < 3; ++c) REQUIRE((m.faces(f, c) >= 0 && m.faces(f, c) < m.vertices.rows()));
        ++decoded;
      } catch (const DecodeError& e) {
        REQUIRE(e.position() <= tokens.size());
        ++rejected;
      }
    }
    INFO(name << ": decoded " << decoded << ", rejected " << rejected << "; alphabet " << t->alphabet_size() << ", "
              << edges.size() << " section edges");
    CHECK(decoded > 0);
    CHECK(rejected > 0);
    if (t->alphabet_size() > 128) CHECK(edges.size() >= 3);  // coordinates and at least one kind of special token
  }
}

TEST_CASE("every encoded sequence is accepted by its grammar, which gives the same roles", "[grammar]") {
  test::RandomMeshes gen(4242);
  std::vector<std::unique_ptr<Tokenizer>> toks;
  for (const auto& n : tokenizer_names()) toks.push_back(make_tokenizer(n));
  for (int i = 0; i < 800; ++i) {
    const QuantizedMesh m = gen.next();
    if (m.faces.rows() == 0) continue;
    for (const auto& t : toks) {
      INFO("mesh " << i << " " << t->name());
      const Encoded e = t->encode(m);
      const auto& tokens = e.tokens;
      auto g = t->grammar();
      for (std::size_t k = 0; k < tokens.size(); ++k) {
        INFO("token " << k);
        REQUIRE(g->role_of(tokens[k]) == e.roles[k]);
        REQUIRE_NOTHROW(g->advance(tokens[k]));
      }
      REQUIRE(g->can_end());
    }
  }
}

TEST_CASE("random walks through a grammar always decode", "[grammar][property]") {
  std::mt19937 rng(5);
  // The third: small blocks and few references, so that a walk takes bpt's
  // references often (counted below).
  long bpt_refs_taken = 0;
  for (const auto& [bins, block, refs] : {std::tuple{4, 16, 32}, {128, 16, 32}, {16, 4, 8}}) {
    TokenizerOptions opt;
    opt.bins = bins;
    opt.max_vertices = 64;
    opt.bpt_block = block;
    opt.bpt_refs = refs;
    const BptLayout bpt(bins, block, refs);
    for (const auto& name : tokenizer_names()) {
      const auto t = make_tokenizer(name, opt);
      for (int walk = 0; walk < 300; ++walk) {
        auto g = t->grammar();
        std::vector<int> tokens;
        std::vector<char> ok;
        const int length = std::uniform_int_distribution<int>(1, 300)(rng);
        while (true) {
          g->allowed(&ok);
          std::vector<int> choices;
          for (std::size_t k = 0; k < ok.size(); ++k)
            if (ok[k]) choices.push_back(static_cast<int>(k));
          if ((static_cast<int>(tokens.size()) >= length && g->can_end()) || choices.empty()) break;
          const int tok = choices[std::uniform_int_distribution<std::size_t>(0, choices.size() - 1)(rng)];
          g->advance(tok);
          tokens.push_back(tok);
        }
        INFO(name << " bins " << bins << " block " << block << " walk " << walk << " length " << tokens.size());
        REQUIRE(g->can_end());  // never stuck with nothing allowed
        REQUIRE_NOTHROW(t->decode(tokens));
        if (name == "bpt" && block == 4)
          bpt_refs_taken += std::count_if(tokens.begin(), tokens.end(), [&](int k) { return k >= bpt.first_ring_ref(); });
      }
    }
  }
  CHECK(bpt_refs_taken > 100);
}
