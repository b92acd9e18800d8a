// Generation with random weights: masking keeps every sample decodable, the
// cache changes nothing, a seed fixes the samples.
#include <catch2/catch.hpp>

#include "model/generator.hpp"

using namespace meshlm;

namespace {
ModelConfig tiny(const std::string& tokenizer) {
  ModelConfig c;
  c.tokenizer = tokenizer;
  c.bins = 16;
  c.max_faces = 60;
  c.decoder = DecoderConfig{2, 32, 4, 64, true, 0.0, 0.0};
  c.encoder.width = 32;
  c.encoder.heads = 4;
  c.encoder.num_latents = 8;
  c.encoder.encoder_layers = 1;
  c.encoder.decoder_layers = 1;
  c.encoder.embed_dim = 8;
  return c;
}
}  // namespace

TEST_CASE("with masking, every sampled sequence decodes (random weights, all tokenizers)", "[generation][property]") {
  for (const auto& name : tokenizer_names()) {
    INFO(name);
    torch::manual_seed(11);
    ModelConfig c = tiny(name);
    MeshLM model(c);
    model->eval();
    TokenizerOptions topt;
    topt.bins = c.bins;
    const auto tok = make_tokenizer(name, topt);
    torch::NoGradGuard no_grad;
    const torch::Tensor prefix = model->encode_prefix(torch::rand({6, 16, 6}) - 0.5);
    int decoded = 0;
    for (uint64_t seed = 0; seed < 4; ++seed) {
      SamplingOptions opt;
      opt.seed = seed;
      opt.top_k = 0;
      opt.top_p = 1.0;
      opt.max_tokens = 200;
      for (const Generated& g : generate(model, *tok, prefix, opt)) {
        INFO("seed " << seed << " status " << to_string(g.status) << " length " << g.tokens.size());
        REQUIRE(g.status != GenerationStatus::kInvalidToken);
        REQUIRE_NOTHROW(tok->decode(g.tokens));
        ++decoded;
      }
    }
    CHECK(decoded == 24);
  }
}

TEST_CASE("greedy generation is the same with and without the KV cache", "[generation]") {
  torch::manual_seed(5);
  MeshLM model(tiny("amt"));
  model->eval();
  TokenizerOptions topt;
  topt.bins = 16;
  const auto tok = make_tokenizer("amt", topt);
  torch::NoGradGuard no_grad;
  const torch::Tensor prefix = model->encode_prefix(torch::rand({2, 16, 6}));
  SamplingOptions opt;
  opt.greedy = true;
  opt.max_tokens = 60;
  const auto cached = generate(model, *tok, prefix, opt);
  opt.use_cache = false;
  const auto uncached = generate(model, *tok, prefix, opt);
  for (int b = 0; b < 2; ++b) CHECK(cached[b].tokens == uncached[b].tokens);
}

TEST_CASE("a seed fixes the samples; without masking invalid tokens are reported", "[generation]") {
  torch::manual_seed(6);
  MeshLM model(tiny("amt"));
  model->eval();
  TokenizerOptions topt;
  topt.bins = 16;
  const auto tok = make_tokenizer("amt", topt);
  torch::NoGradGuard no_grad;
  const torch::Tensor prefix = model->encode_prefix(torch::rand({4, 16, 6}));
  SamplingOptions opt;
  opt.seed = 42;
  opt.max_tokens = 80;
  const auto a = generate(model, *tok, prefix, opt);
  const auto b = generate(model, *tok, prefix, opt);
  for (int i = 0; i < 4; ++i) CHECK(a[i].tokens == b[i].tokens);
  opt.use_grammar = false;
  int invalid = 0;
  for (uint64_t seed = 0; seed < 5; ++seed) {
    opt.seed = seed;
    for (const auto& g : generate(model, *tok, prefix, opt)) invalid += g.status == GenerationStatus::kInvalidToken;
  }
  CHECK(invalid > 0);  // random weights break the grammar quickly when nothing masks them
}
