// Generation with random weights: masking keeps every sample decodable, the
// cache changes nothing, a seed fixes the samples.
#include <catch2/catch.hpp>

#include "model/generator.hpp"
#include "model/weights.hpp"
#include "tests/generation_setup.hpp"
#include "tests/tiny_model_config.hpp"

using namespace meshlm;

namespace {
ModelConfig tiny(const std::string& tokenizer) { return test::tiny_model_config(tokenizer, 16, 60); }

// A random-weight amt model, its tokenizer and the prefix of `batch` random clouds.
using Setup = test::GenerationSetup;
Setup random_amt_setup(uint64_t seed, int64_t batch) {
  torch::manual_seed(seed);
  Setup s;
  s.model = MeshLM(tiny("amt"));
  s.model->eval();
  TokenizerOptions topt;
  topt.bins = 16;
  s.tokenizer = make_tokenizer("amt", topt);
  torch::NoGradGuard no_grad;
  s.prefix = s.model->encode_prefix(torch::rand({batch, 16, 6}));
  return s;
}
}  // namespace

TEST_CASE("with masking, every sampled sequence decodes (random weights, all tokenizers)", "[generation][property]") {
  for (const auto& name : tokenizer_names()) {
    INFO(name);
    torch::manual_seed(11);
    ModelConfig c = tiny(name);
    MeshLM model(c);
    model->eval();
    const auto tok = make_tokenizer(name, c.tokenizer_options());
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
  Setup s = random_amt_setup(5, 2);
  auto& model = s.model;
  const auto& tok = s.tokenizer;
  const torch::Tensor& prefix = s.prefix;
  SamplingOptions opt;
  opt.greedy = true;
  opt.max_tokens = 60;
  const auto cached = generate(model, *tok, prefix, opt);
  opt.use_cache = false;
  const auto uncached = generate(model, *tok, prefix, opt);
  for (int b = 0; b < 2; ++b) CHECK(cached[b].tokens == uncached[b].tokens);
}

TEST_CASE("a seed fixes the samples, without masking invalid tokens are reported", "[generation]") {
  Setup s = random_amt_setup(6, 4);
  auto& model = s.model;
  const auto& tok = s.tokenizer;
  const torch::Tensor& prefix = s.prefix;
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

#include <fstream>

#include "data/io/npy.hpp"
#include "model/mesh_generation.hpp"
#include "model/model_file.hpp"
#include "tests/temp_dir.hpp"

TEST_CASE("a saved model reloads with its config and generates a decodable mesh", "[generation][model-file]") {
  test::TempDir dir;
  ModelConfig c = tiny("amt_swap");
  {
    torch::manual_seed(9);
    MeshLM model(c);
    save_model(*model, dir.path("m.safetensors"));
  }
  MeshGenerator generator(dir.path("m.safetensors"));
  CHECK(generator.config().tokenizer == "amt_swap");
  CHECK(generator.config().bins == 16);
  PointCloud points = PointCloud::Random(64, 6);
  SamplingOptions opt;
  opt.max_tokens = 120;
  opt.seed = 1;
  const MeshGenerationResult r = generator.generate(points, -1, opt);
  CHECK(r.mesh.has_value());
  CHECK(r.decode_error.empty());
  // Another config's weights are refused with the tensor named.
  ModelConfig other = c;
  other.decoder.hidden = 48;
  {
    MeshLM model(other);
    save_model(*model, dir.path("other.safetensors"));
  }
  const SafetensorsFile file = read_safetensors(dir.path("other.safetensors"));
  MeshLM model(c);
  CHECK_THROWS_WITH(load_weights(*model, file, "other"), Catch::Contains("has shape"));
}

TEST_CASE(".npy point clouds: float16/32/64 read, bad files refused", "[npy]") {
  test::TempDir dir;
  auto npy = [&](const std::string& descr, const std::string& shape, const std::string& data) {
    std::string header = "{'descr': '" + descr + "', 'fortran_order': False, 'shape': " + shape + ", }";
    while ((10 + header.size() + 1) % 64 != 0) header += ' ';
    header += '\n';
    std::string s = "\x93NUMPY\x01";
    s.push_back('\0');
    s.push_back(static_cast<char>(header.size() & 0xff));
    s.push_back(static_cast<char>(header.size() >> 8));
    return s + header + data;
  };
  float values[12];
  for (int i = 0; i < 12; ++i) values[i] = 0.25f * static_cast<float>(i);
  const std::string f32(reinterpret_cast<const char*>(values), sizeof(values));
  const PointCloud p = read_npy_points(dir.file("a.npy", npy("<f4", "(2, 6)", f32)));
  CHECK(p.rows() == 2);
  CHECK(p(1, 5) == 2.75f);
  const std::uint16_t halves[6] = {0x3c00, 0xc000, 0x3800, 0, 0x7bff, 0x0001};  // 1, -2, 0.5, 0, 65504, 2^-24
  const PointCloud h = read_npy_points(dir.file("h.npy", npy("<f2", "(1, 6)", std::string(reinterpret_cast<const char*>(halves), 12))));
  CHECK(h(0, 0) == 1.0f);
  CHECK(h(0, 1) == -2.0f);
  CHECK(h(0, 2) == 0.5f);
  CHECK(h(0, 4) == 65504.0f);
  CHECK(h(0, 5) == Approx(5.9604645e-8f));
  CHECK_THROWS_WITH(read_npy_points(dir.file("s.npy", npy("<f4", "(2, 3)", f32))), Catch::Contains("(P, 6)"));
  CHECK_THROWS_WITH(read_npy_points(dir.file("t.npy", npy("<f4", "(3, 6)", f32))), Catch::Contains("truncated"));
  CHECK_THROWS_WITH(read_npy_points(dir.file("i.npy", npy("<i8", "(2, 6)", f32))), Catch::Contains("float16, float32 or float64"));
  CHECK_THROWS_WITH(read_npy_points(dir.file("x.npy", "hello")), Catch::Contains("not a .npy"));
}

TEST_CASE("face-count condition: one more prefix token, counts clamped into the book, the count reaches the logits",
          "[generation][face-count]") {
  ModelConfig c = tiny("amt");
  c.face_count_condition = true;
  torch::manual_seed(4);
  MeshLM model(c);
  model->eval();
  torch::NoGradGuard no_grad;
  const torch::Tensor points = torch::rand({1, 16, 6}) - 0.5;
  const int64_t last = c.prefix_length() - 1;
  CHECK(c.prefix_length() == c.cond_length() + 1);

  // Counts land in 1..max_faces-1; entry max_faces means "no condition".
  const torch::Tensor ids = model->face_count_ids({0, 7, 59, 60, 1000}, false);
  CHECK(std::vector<int64_t>(ids.data_ptr<int64_t>(), ids.data_ptr<int64_t>() + 5) ==
        std::vector<int64_t>{1, 7, 59, 59, 59});

  const torch::Tensor none = model->encode_prefix(points);
  const torch::Tensor p10 = model->encode_prefix(points, torch::full({1}, 10, torch::kLong));
  const torch::Tensor p50 = model->encode_prefix(points, torch::full({1}, 50, torch::kLong));
  REQUIRE(none.size(1) == c.prefix_length());
  // Only the last slot carries the count; without one it is the book's last entry.
  CHECK(torch::equal(p10.narrow(1, 0, last), p50.narrow(1, 0, last)));
  CHECK(torch::equal(none.narrow(1, 0, last), p10.narrow(1, 0, last)));
  CHECK(!torch::allclose(p10.narrow(1, last, 1), p50.narrow(1, last, 1)));
  CHECK(torch::equal(none.narrow(1, last, 1),
                     model->face_count_embed(torch::full({1}, c.max_faces, torch::kLong)).unsqueeze(1)));
  KVCache cache10, cache50;
  const torch::Tensor l10 = model->start(p10, &cache10), l50 = model->start(p50, &cache50);
  CHECK((l10 - l50).abs().max().item<double>() > 1e-6);

  // Training: dropout to "no condition", else relative noise around the count.
  ModelConfig dropped = c;
  dropped.face_count_drop_prob = 1.0;
  const torch::Tensor all_dropped = MeshLM(dropped)->face_count_ids(std::vector<int>(50, 30), true);
  CHECK(torch::all(all_dropped == c.max_faces).item<bool>());
  ModelConfig noisy = c;
  noisy.face_count_drop_prob = 0.0;
  noisy.face_count_noise = 0.1;
  const torch::Tensor drawn = MeshLM(noisy)->face_count_ids(std::vector<int>(4000, 30), true).to(torch::kDouble);
  CHECK(drawn.mean().item<double>() == Approx(30.0).margin(0.3));
  CHECK(drawn.std().item<double>() == Approx(3.0).margin(0.4));
  CHECK(drawn.min().item<double>() >= 1);

  // Through a saved model: generation with and without a count decodes.
  test::TempDir dir;
  save_model(*model, dir.path("fc.safetensors"));
  MeshGenerator generator(dir.path("fc.safetensors"));
  CHECK(generator.config().face_count_condition);
  SamplingOptions opt;
  opt.max_tokens = 90;
  opt.seed = 2;
  PointCloud cloud = PointCloud::Random(64, 6);
  CHECK(generator.generate(cloud, 20, opt).mesh.has_value());
  CHECK(generator.generate(cloud, -1, opt).mesh.has_value());
}

TEST_CASE("the model config carries bpt's and edgebreaker's knobs into the vocabulary and the model file",
          "[generation][model-file][config]") {
  test::TempDir dir;
  ModelConfig c = tiny("bpt");
  c.bpt_block = 4;
  c.bpt_refs = 3;
  c.bpt_centre = "lowest";
  c.edgebreaker_reach = 5;
  {
    torch::manual_seed(3);
    MeshLM model(c);
    // 16 bins in blocks of 4: 2 x 64 offsets, 64 blocks, 2 x 3 references.
    CHECK(model->vocab_size() == 2 * 64 + 64 + 2 * 3 + 3);
    save_model(*model, dir.path("bpt.safetensors"));
  }
  MeshGenerator generator(dir.path("bpt.safetensors"));
  CHECK(generator.config().bpt_block == 4);
  CHECK(generator.config().bpt_refs == 3);
  CHECK(generator.config().bpt_centre == "lowest");
  CHECK(generator.config().edgebreaker_reach == 5);
  SamplingOptions opt;
  opt.max_tokens = 120;
  opt.seed = 2;
  const MeshGenerationResult r = generator.generate(PointCloud::Random(64, 6), -1, opt);
  CHECK(r.decode_error.empty());  // sampled under the grammar of blocks of 4 with 3 references
  CHECK(r.mesh.has_value());

  // A model file from before the knobs (no bpt_block key) was trained with
  // the bpt of then; a config file without them gets today's defaults.
  const std::string old_text = "model:\n  tokenizer: bpt\n  bins: 128\n";
  CHECK(ModelConfig::from_model_file_text(old_text, "old").bpt_refs == 0);
  CHECK(ModelConfig::from_model_file_text(old_text, "old").bpt_centre == "most_faces");
  CHECK(ModelConfig::from_yaml_text(old_text, "new").bpt_refs == TokenizerOptions{}.bpt_refs);
  CHECK(ModelConfig::from_model_file_text(c.to_yaml(), "now").bpt_refs == 3);
  CHECK_THROWS_WITH(ModelConfig::from_yaml_text("model:\n  bpt_centre: middle\n", "bad.yaml"),
                    Catch::Contains("model.bpt_centre") && Catch::Contains("ring_most_faces"));
}
