// Batched generation: a batch decodes each row as it would decode alone
// (finished rows leave the batch, the KV cache is compacted), and sampling
// stays reproducible.
#include <catch2/catch.hpp>

#include <ATen/CPUGeneratorImpl.h>

#include <algorithm>
#include <limits>
#include <map>
#include <set>

#include "model/generator.hpp"
#include "tests/close_logits.hpp"
#include "tests/generation_setup.hpp"
#include "tests/tiny_model_config.hpp"

using namespace meshlm;

namespace {

constexpr int64_t kRows = 8;

// A random-weight amt model and kRows random prefixes. Random
// weights alone rarely choose eos, so with `ragged` its row of the LM head
// is set so that rows stop at different steps.
using Setup = test::GenerationSetup;
Setup ragged_setup(uint64_t seed, bool ragged) {
  torch::manual_seed(seed);
  Setup s;
  s.model = MeshLM(test::tiny_model_config("amt", 16, 60));
  s.model->eval();
  TokenizerOptions topt;
  topt.bins = 16;
  s.tokenizer = make_tokenizer("amt", topt);
  torch::NoGradGuard no_grad;
  // Random prefixes, not encoded clouds: an untrained encoder maps random
  // clouds to nearly the same prefix, and the rows would decode alike.
  const int64_t p = s.model->config().prefix_length(), hidden = s.model->config().decoder.hidden;
  s.prefix = torch::randn({kRows, p, hidden}) * 2.0;
  if (!ragged) return s;
  SamplingOptions opt;
  opt.greedy = true;
  opt.max_tokens = 120;
  // eos along the input embedding of one token: its logit is high after that
  // token, which rows emit at different steps. The token and length that
  // spread the stopping steps widest.
  torch::Tensor w = s.model->transformer->lm_head->weight;
  const torch::Tensor embeddings = s.model->transformer->model->decoder->named_parameters()["embed_tokens.weight"];
  std::size_t best_spread = 0;
  torch::Tensor best;
  for (int token = 0; token < s.tokenizer->alphabet_size(); ++token) {
    for (double scale : {4.0, 16.0, 64.0}) {
      const torch::Tensor row = embeddings[token + kTokenShift] * scale;
      w[kEos].copy_(row);
      std::set<int> steps;
      for (const Generated& g : generate(s.model, *s.tokenizer, s.prefix, opt)) steps.insert(g.steps);
      if (steps.size() > best_spread) {
        best_spread = steps.size();
        best = row;
      }
    }
  }
  w[kEos].copy_(best);
  return s;
}

std::vector<Generated> one_at_a_time(Setup& s, SamplingOptions opt) {
  std::vector<Generated> out;
  const uint64_t seed = opt.seed;
  for (int64_t b = 0; b < kRows; ++b) {
    opt.seed = seed + static_cast<uint64_t>(b);  // what row b of a batch uses
    out.push_back(generate(s.model, *s.tokenizer, s.prefix.narrow(0, b, 1), opt).front());
  }
  return out;
}

// Teacher-forced logits (vocab) of the position that predicts tokens[j] of
// the row, computed in one full pass: the independent judge of a near tie.
torch::Tensor logits_at(Setup& s, int64_t row, const std::vector<int>& tokens, std::size_t j) {
  torch::NoGradGuard no_grad;
  OptDecoder& decoder = s.model->transformer->model->decoder;
  const torch::Tensor prefix = s.prefix.narrow(0, row, 1);
  std::vector<int64_t> ids = {kBos}, roles = {kBos};
  auto grammar = s.tokenizer->grammar();
  for (std::size_t i = 0; i < j; ++i) {
    ids.push_back(tokens[i] + kTokenShift);
    roles.push_back(grammar->role_of(tokens[i]));
    grammar->advance(tokens[i]);
  }
  const auto l = static_cast<int64_t>(ids.size()), p = prefix.size(1);
  const torch::Tensor x =
      torch::cat({prefix, decoder->embed(torch::tensor(ids).unsqueeze(0), torch::tensor(roles).unsqueeze(0))}, 1);
  const torch::Tensor segment = torch::cat({torch::zeros({1, p}, torch::kLong), torch::ones({1, l}, torch::kLong)}, 1);
  const torch::Tensor positions = torch::arange(p + l, torch::kLong).unsqueeze(0);
  return s.model->transformer->lm_head(decoder->forward(x, segment, positions, {}, nullptr)).index({0, -1});
}

int model_token(const Generated& g, std::size_t j) { return j < g.tokens.size() ? g.tokens[j] + kTokenShift : kEos; }

}  // namespace

TEST_CASE("batched greedy generation equals one at a time, each row stopping at its own eos", "[generation][batch]") {
  Setup s = ragged_setup(21, true);
  SamplingOptions opt;
  opt.greedy = true;
  opt.max_tokens = 120;
  const std::vector<Generated> batched = generate(s.model, *s.tokenizer, s.prefix, opt);
  const std::vector<Generated> alone = one_at_a_time(s, opt);
  // The batch must really be ragged, or compaction went untested.
  std::set<int> steps;
  int eos = 0;
  for (const Generated& g : batched) {
    steps.insert(g.steps);
    eos += g.status == GenerationStatus::kEos;
  }
  INFO("distinct stopping steps " << steps.size() << ", rows ending in eos " << eos);
  REQUIRE(steps.size() >= 3);
  REQUIRE(eos >= 4);
  int equal = 0;
  for (int64_t b = 0; b < kRows; ++b) {
    INFO("row " << b);
    CHECK(batched[b].status == alone[b].status);
    CHECK(batched[b].steps == alone[b].steps);
    if (batched[b].tokens == alone[b].tokens) {
      ++equal;
      continue;
    }
    // A different product order (a matrix for the batch, a vector alone) may
    // flip a near tie; then the two choices must be within rounding of each
    // other at the first difference.
    std::size_t j = 0;
    while (model_token(batched[b], j) == model_token(alone[b], j)) ++j;
    const torch::Tensor logits = logits_at(s, b, alone[b].tokens, j);
    const double margin =
        std::abs(logits[model_token(batched[b], j)].item<double>() - logits[model_token(alone[b], j)].item<double>());
    INFO("first difference at token " << j << ", logit margin " << margin);
    CHECK(margin < 1e-5);
  }
  CHECK(equal >= kRows - 1);
}

TEST_CASE("batched sampling: each row draws as it would alone, and a seed fixes the batch", "[generation][batch]") {
  Setup s = ragged_setup(21, true);
  SamplingOptions opt;
  opt.seed = 9;
  opt.max_tokens = 120;
  const std::vector<Generated> batched = generate(s.model, *s.tokenizer, s.prefix, opt);
  const std::vector<Generated> again = generate(s.model, *s.tokenizer, s.prefix, opt);
  const std::vector<Generated> alone = one_at_a_time(s, opt);
  std::set<int> steps;
  for (int64_t b = 0; b < kRows; ++b) {
    INFO("row " << b);
    steps.insert(batched[b].steps);
    CHECK(batched[b].tokens == again[b].tokens);
    CHECK(batched[b].tokens == alone[b].tokens);
  }
  INFO("distinct stopping steps " << steps.size());
  CHECK(steps.size() >= 2);  // rows went on after others left the batch
  opt.seed = 10;  // row b of seed 10 is row b + 1 of seed 9
  const std::vector<Generated> shifted = generate(s.model, *s.tokenizer, s.prefix.narrow(0, 1, kRows - 1), opt);
  for (int64_t b = 0; b + 1 < kRows; ++b) CHECK(shifted[b].tokens == batched[b + 1].tokens);
}

TEST_CASE("sample_rows draws the token torch::multinomial draws for each row from its generator", "[generation][batch]") {
  torch::manual_seed(3);
  int differing = 0;  // draws that differ between rows: the test would see a shuffled generator
  for (int trial = 0; trial < 20; ++trial) {
    // Probabilities as top-k and top-p leave them: zeros, and a few large entries.
    torch::Tensor logits = torch::randn({5, 131}) * 3.0;
    logits.masked_fill_(torch::rand({5, 131}) < 0.6, -std::numeric_limits<float>::infinity());
    logits.select(1, trial % 131).fill_(1.0f);  // every row keeps a token
    const torch::Tensor probs = logits.softmax(-1);
    std::vector<torch::Generator> mine, theirs;
    std::vector<torch::Generator*> pointers;
    for (int a = 0; a < 5; ++a) {
      mine.push_back(at::detail::createCPUGenerator(1000 * trial + a));
      theirs.push_back(at::detail::createCPUGenerator(1000 * trial + a));
    }
    for (auto& g : mine) pointers.push_back(&g);
    for (int draw = 0; draw < 3; ++draw) {  // the streams stay in step across draws
      const torch::Tensor got = sample_rows(probs, pointers);
      REQUIRE(got.sizes() == torch::IntArrayRef({5}));
      for (int64_t a = 0; a < 5; ++a) {
        const int64_t expected = torch::multinomial(probs[a], 1, false, theirs[a]).item<int64_t>();
        REQUIRE(got[a].item<int64_t>() == expected);
        REQUIRE(probs[a][expected].item<float>() > 0);
        if (a > 0 && expected != got[0].item<int64_t>()) ++differing;
      }
    }
  }
  CHECK(differing > 0);
  CHECK_THROWS_WITH(sample_rows(torch::ones({2, 4}), {}), Catch::Contains("0 generators"));
}

namespace {

// The sampling distribution by ATen's ops, as generate computed it before
// sampling_probabilities: the reference it is checked against.
torch::Tensor aten_sampling_probabilities(const torch::Tensor& scores, double temperature, int top_k, double top_p) {
  const double neg_inf = -std::numeric_limits<double>::infinity();
  torch::Tensor logits = scores / temperature;
  if (top_k > 0 && top_k < logits.size(-1)) {
    const torch::Tensor kth = std::get<0>(logits.topk(top_k, -1)).index({torch::indexing::Slice(), -1}).unsqueeze(-1);
    logits = logits.masked_fill(logits < kth, neg_inf);
  }
  if (top_p < 1.0) {
    auto [sorted, order] = logits.sort(-1, /*descending=*/true);
    const torch::Tensor p = sorted.softmax(-1);
    logits = logits.scatter(-1, order, sorted.masked_fill((p.cumsum(-1) - p) >= top_p, neg_inf));
  }
  return logits.softmax(-1);
}

}  // namespace

TEST_CASE("sampling_probabilities keeps what ATen's top-k, top-p and softmax keep, within 1e-6", "[generation]") {
  torch::manual_seed(12);
  struct Setting {
    double temperature;
    int top_k;
    double top_p;
  };
  for (const Setting& st : {Setting{1.0, 50, 0.95}, Setting{0.7, 0, 0.9}, Setting{1.3, 10, 1.0}, Setting{1.0, 0, 1.0},
                            Setting{1.0, 200, 0.5}, Setting{2.0, 3, 0.99}}) {
    for (int trial = 0; trial < 10; ++trial) {
      CAPTURE(st.temperature, st.top_k, st.top_p, trial);
      torch::Tensor logits = torch::randn({6, 131}) * 3.0;
      logits.masked_fill_(torch::rand({6, 131}) < 0.5, -std::numeric_limits<float>::infinity());
      logits.select(1, trial).fill_(2.0f);  // every row keeps a token
      // Ties at the k-th score; not with top-p, where which of tied tokens
      // reaches p first is the sort's order, unspecified in ATen.
      if (st.top_p == 1.0) logits[5] = torch::randint(0, 4, {131}).to(torch::kFloat32);
      const torch::Tensor got = sampling_probabilities(logits, st.temperature, st.top_k, st.top_p);
      const torch::Tensor want = aten_sampling_probabilities(logits, st.temperature, st.top_k, st.top_p);
      CHECK((got - want).abs().max().item<double>() < 1e-6);
      CHECK(torch::equal(got > 0, want > 0));
      CHECK((got.sum(1) - 1).abs().max().item<double>() < 1e-6);
    }
  }
  // A row that allows nothing is all 0 (its draw, token 0, ends it as invalid).
  const torch::Tensor none = torch::full({1, 8}, -std::numeric_limits<float>::infinity());
  CHECK(torch::equal(sampling_probabilities(none, 1.0, 50, 0.95), torch::zeros({1, 8})));
}

TEST_CASE("the KV cache grows in place and keeps the rows asked for", "[generation][batch]") {
  LayerCache cache;
  const torch::Tensor k0 = torch::randn({3, 2, 5, 4}), v0 = torch::randn({3, 2, 5, 4});
  auto [k, v] = cache.append(k0, v0);
  CHECK(cache.length() == 5);
  CHECK(torch::equal(k, k0));
  CHECK(torch::equal(v, v0));
  std::vector<torch::Tensor> ks = {k0}, vs = {v0};
  for (int i = 0; i < 100; ++i) {  // past the first capacity (64): storage regrows
    ks.push_back(torch::randn({3, 2, 1, 4}));
    vs.push_back(torch::randn({3, 2, 1, 4}));
    std::tie(k, v) = cache.append(ks.back(), vs.back());
  }
  CHECK(cache.length() == 105);
  CHECK(torch::equal(k, torch::cat(ks, 2)));
  CHECK(torch::equal(v, torch::cat(vs, 2)));
  cache.keep_rows(torch::tensor({2, 0}, torch::kLong));
  std::tie(k, v) = cache.append(torch::zeros({2, 2, 1, 4}), torch::ones({2, 2, 1, 4}));
  CHECK(cache.length() == 106);
  CHECK(torch::equal(k.narrow(2, 0, 105), torch::cat(ks, 2).index_select(0, torch::tensor({2, 0}, torch::kLong))));
  CHECK(torch::equal(v.narrow(2, 105, 1), torch::ones({2, 2, 1, 4})));
}

TEST_CASE("a KV cache shared by rows keeps their prefix once and gives each row what a copy would", "[generation][batch]") {
  torch::manual_seed(8);
  const torch::Tensor copy_of = torch::tensor({1, 0, 1, 1}, torch::kLong);
  LayerCache copied, shared;
  const torch::Tensor k0 = torch::randn({2, 3, 7, 4}), v0 = torch::randn({2, 3, 7, 4});
  copied.append(k0, v0);
  shared.append(k0, v0);
  copied.keep_rows(copy_of);
  shared.share_rows(copy_of);
  REQUIRE(shared.shares_rows());
  CHECK(shared.length() == 7);
  CHECK(shared.shared_keys().size(0) == 2);  // stored once, not once per row
  CHECK(!shared.own_keys().defined());
  auto same = [&] {
    const auto [ck, cv] = copied.positions();
    const auto [sk, sv] = shared.positions();
    CHECK(torch::equal(ck, sk));
    CHECK(torch::equal(cv, sv));
    CHECK(shared.length() == copied.length());
  };
  same();
  for (int i = 0; i < 3; ++i) {
    const torch::Tensor k = torch::randn({4, 3, 1, 4}), v = torch::randn({4, 3, 1, 4});
    copied.append(k, v);
    shared.store(k, v);
    same();
  }
  CHECK(shared.own_keys().size(2) == 3);
  // Rows that end are dropped from both; several positions at once take the gathered copy.
  copied.keep_rows(torch::tensor({3, 0}, torch::kLong));
  shared.keep_rows(torch::tensor({3, 0}, torch::kLong));
  same();
  const torch::Tensor k2 = torch::randn({2, 3, 2, 4}), v2 = torch::randn({2, 3, 2, 4});
  const auto [ck, cv] = copied.append(k2, v2);
  const auto [sk, sv] = shared.append(k2, v2);
  CHECK(torch::equal(ck, sk));
  CHECK(torch::equal(cv, sv));
  CHECK_THROWS_WITH(shared.share_rows(copy_of), Catch::Contains("already share"));
  LayerCache empty;
  CHECK_THROWS_WITH(empty.share_rows(copy_of), Catch::Contains("nothing stored"));
}

TEST_CASE("a bfloat16 KV cache stores rounded keys and values, and generation with it reproduces", "[generation][batch]") {
  LayerCache cache;
  cache.set_bfloat16(true);
  const torch::Tensor k0 = torch::randn({2, 2, 5, 4}), v0 = torch::randn({2, 2, 5, 4});
  auto [k, v] = cache.append(k0, v0);  // several positions: handed back in the model's type
  CHECK(k.scalar_type() == torch::kFloat32);
  CHECK(torch::equal(k, k0.to(torch::kBFloat16).to(torch::kFloat32)));
  CHECK_FALSE(torch::equal(k, k0));
  const torch::Tensor k1 = torch::randn({2, 2, 1, 4});
  std::tie(k, v) = cache.append(k1, torch::randn({2, 2, 1, 4}));  // one position: the decode step reads bfloat16
  CHECK(k.scalar_type() == torch::kBFloat16);
  CHECK(torch::equal(k.narrow(2, 5, 1), k1.to(torch::kBFloat16)));
  cache.keep_rows(torch::tensor({1}, torch::kLong));
  CHECK(cache.append(torch::randn({1, 2, 1, 4}), torch::randn({1, 2, 1, 4})).first.scalar_type() == torch::kBFloat16);

  // A model's step: close to the float32 cache's logits, not equal to them.
  Setup s = ragged_setup(23, false);
  torch::NoGradGuard no_grad;
  KVCache wide, narrow;
  narrow.bfloat16 = true;
  s.model->start(s.prefix, &wide);
  s.model->start(s.prefix, &narrow);
  const torch::Tensor tokens = torch::full({kRows}, 10, torch::kLong), roles = torch::full({kRows}, 7, torch::kLong);
  torch::Tensor a, b;
  for (int i = 0; i < 5; ++i) {
    a = s.model->step(tokens, roles, &wide);
    b = s.model->step(tokens, roles, &narrow);
  }
  test::check_near_not_equal(b, a, 0.05);

  SamplingOptions opt;
  opt.seed = 4;
  opt.max_tokens = 60;
  opt.kv_bfloat16 = true;
  const std::vector<Generated> first = generate(s.model, *s.tokenizer, s.prefix, opt);
  const std::vector<Generated> again = generate(s.model, *s.tokenizer, s.prefix, opt);
  for (int64_t r = 0; r < kRows; ++r) CHECK(first[r].tokens == again[r].tokens);
}

TEST_CASE("batched generation: min_tokens forbids eos before that many tokens, and only then", "[generation]") {
  Setup s = ragged_setup(31, false);
  {
    // Every logit 0: greedy takes the lowest allowed index, eos wherever the grammar allows it.
    torch::NoGradGuard no_grad;
    s.model->transformer->lm_head->weight.zero_();
  }
  SamplingOptions opt;
  opt.greedy = true;
  opt.max_tokens = 100;
  const std::vector<Generated> early = generate(s.model, *s.tokenizer, s.prefix, opt);
  opt.min_tokens = 40;
  const std::vector<Generated> held = generate(s.model, *s.tokenizer, s.prefix, opt);
  for (int64_t r = 0; r < kRows; ++r) {
    INFO("row " << r << ": " << early[r].tokens.size() << " tokens without, " << held[r].tokens.size() << " with min_tokens 40");
    CHECK(early[r].status == GenerationStatus::kEos);
    CHECK(early[r].tokens.size() < 40);
    CHECK(held[r].status == GenerationStatus::kEos);
    CHECK(held[r].tokens.size() >= 40);
    CHECK(held[r].tokens.size() < 60);  // and it ends at the first end allowed after them
  }
}

TEST_CASE("batched generation: rows sharing a prefix (a shape's candidates) decode as each would alone", "[generation]") {
  Setup s = ragged_setup(37, false);
  torch::NoGradGuard no_grad;
  // Rows 0, 1 and 3 share row 0's prefix; row 2 has its own.
  const torch::Tensor prefix = s.prefix.index_select(0, torch::tensor({0, 0, 1, 0}, torch::kLong)).contiguous();
  for (const bool kv16 : {false, true}) {
    SamplingOptions opt;
    opt.max_tokens = 60;
    opt.kv_bfloat16 = kv16;
    opt.row_seeds = {5, 6, 7, 8};
    const std::vector<Generated> together = generate(s.model, *s.tokenizer, prefix, opt);
    for (int64_t r = 0; r < 4; ++r) {
      SamplingOptions alone = opt;
      alone.row_seeds = {opt.row_seeds[static_cast<std::size_t>(r)]};
      const std::vector<Generated> one = generate(s.model, *s.tokenizer, prefix.narrow(0, r, 1), alone);
      INFO("row " << r << " bfloat16 cache " << kv16);
      CHECK(together[r].tokens == one[0].tokens);
      CHECK(together[r].steps == one[0].steps);
    }
    // Different seeds on one prefix still draw different samples.
    CHECK(together[0].tokens != together[1].tokens);
  }
}
