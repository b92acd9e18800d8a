// Weights packed once (issue 39, part 3): a packed product equals ATen's
// float32 linear, generation with packed weights equals generation without,
// and the packed snapshots live for one generation only.
#include <catch2/catch.hpp>

#include "model/generator.hpp"
#include "model/mesh_generation.hpp"
#include "model/model_file.hpp"
#include "model/packed_linear.hpp"
#include "model/step_packed_linear.hpp"
#include "tests/close_logits.hpp"
#include "tests/temp_dir.hpp"
#include "tests/tiny_model_config.hpp"

using namespace meshlm;

TEST_CASE("packed linear: equals torch::linear at decode and prefill row counts, with and without bias", "[packed][model]") {
  torch::manual_seed(1);
  torch::NoGradGuard no_grad;
  for (const bool with_bias : {true, false}) {
    for (const auto& [in, out] : std::vector<std::pair<int64_t, int64_t>>{{64, 64}, {256, 1024}, {768, 3072}, {96, 37}}) {
      const torch::Tensor w = torch::randn({out, in}) / std::sqrt(static_cast<double>(in));
      const torch::Tensor b = with_bias ? torch::randn({out}) : torch::Tensor();
      const PackedLinear packed(w, b);
      for (const int64_t rows : {1, 3, 16, 33, 512}) {
        INFO("in " << in << " out " << out << " rows " << rows << " bias " << with_bias << " kernel '" << packed.kernel(rows) << "'");
        const torch::Tensor x = torch::randn({rows, 1, in});
        const torch::Tensor expected = torch::linear(x.to(torch::kFloat64), w.to(torch::kFloat64),
                                                     with_bias ? b.to(torch::kFloat64) : torch::Tensor());
        const torch::Tensor got = packed.forward(x);
        REQUIRE(got.sizes() == expected.sizes());
        CHECK((got.to(torch::kFloat64) - expected).abs().max().item<double>() < 1e-4);
      }
    }
  }
  // A strided input is read as its values, not its storage.
  const torch::Tensor w = torch::randn({32, 48});
  const PackedLinear packed(w, torch::Tensor());
  const torch::Tensor x = torch::randn({48, 5}).t();
  CHECK(torch::allclose(packed.forward(x), torch::linear(x, w), 1e-5, 1e-5));
  CHECK_THROWS_WITH(packed.forward(torch::randn({2, 47})), Catch::Contains("47 features") && Catch::Contains("takes 48"));
}

TEST_CASE("rows_linear (the encoder's products): equals a float64 linear, and keeps autograd's path under gradients",
          "[packed][model]") {
  torch::manual_seed(2);
  for (const bool with_bias : {true, false}) {
    torch::nn::Linear layer(torch::nn::LinearOptions(54, 40).bias(with_bias));
    for (const auto& shape : std::vector<std::vector<int64_t>>{{2, 257, 54}, {4096, 54}, {1, 3, 54}}) {
      INFO("bias " << with_bias << " input " << shape.size() << "-d of " << shape.front() << " rows");
      const torch::Tensor x = torch::randn(shape);
      torch::Tensor got;
      {
        torch::NoGradGuard no_grad;
        got = rows_linear(layer, x);
      }
      const torch::Tensor want = torch::linear(x.to(torch::kFloat64), layer->weight.to(torch::kFloat64),
                                               with_bias ? layer->bias.to(torch::kFloat64) : torch::Tensor());
      REQUIRE(got.sizes() == want.sizes());
      CHECK((got.to(torch::kFloat64) - want).abs().max().item<double>() < 1e-4);
    }
    // Under gradients it is the layer's own differentiable product.
    const torch::Tensor x = torch::randn({3, 54}, torch::requires_grad());
    rows_linear(layer, x).sum().backward();
    REQUIRE(layer->weight.grad().defined());
    CHECK(torch::allclose(layer->weight.grad(), torch::ones({40, 1}) * x.detach().sum(0).unsqueeze(0), 1e-5, 1e-5));
    CHECK(torch::allclose(x.grad(), layer->weight.detach().sum(0).expand({3, 54}), 1e-5, 1e-5));
  }
}

TEST_CASE("packed weights: generation equals the unpacked path, gradients bypass them, they last one generation",
          "[packed][generation]") {
  torch::manual_seed(7);
  ModelConfig c = test::tiny_model_config("amt", 16, 60);
  MeshLM model(c);
  model->eval();
  const auto tokenizer = make_tokenizer("amt", c.tokenizer_options());
  torch::Tensor prefix;
  {
    torch::NoGradGuard no_grad;
    prefix = model->encode_prefix(torch::rand({4, 16, 6}));
  }
  SamplingOptions opt;
  opt.max_tokens = 60;
  opt.seed = 3;
  for (const bool greedy : {true, false}) {
    opt.greedy = greedy;
    opt.packed_weights = true;
    const auto packed = generate(model, *tokenizer, prefix, opt);
    opt.packed_weights = false;
    const auto plain = generate(model, *tokenizer, prefix, opt);
    for (std::size_t b = 0; b < plain.size(); ++b) {
      INFO("greedy " << greedy << " row " << b);
      CHECK(packed[b].tokens == plain[b].tokens);
    }
  }

  // Logits of one step, within float32 rounding, packed against ATen.
  {
    torch::NoGradGuard no_grad;
    const torch::Tensor h = torch::randn({3, c.decoder.hidden});
    const torch::Tensor expected = model->transformer->logits(h);
    PackedWeightsScope scope(*model->transformer, true);
    CHECK((model->transformer->logits(h) - expected).abs().max().item<float>() < 1e-4);
    // With gradients recorded the layer itself runs, so training sees its weights.
    torch::AutoGradMode grad(true);
    const torch::Tensor with_grad = model->transformer->logits(h.clone().requires_grad_(true));
    CHECK(with_grad.requires_grad());
  }

  // After a generation the snapshots are gone: changed weights change the output.
  const auto before = generate(model, *tokenizer, prefix, opt);
  {
    torch::NoGradGuard no_grad;
    model->transformer->lm_head->weight.mul_(-1.0);
  }
  const auto after = generate(model, *tokenizer, prefix, opt);
  bool any_differs = false;
  for (std::size_t b = 0; b < before.size(); ++b) any_differs = any_differs || before[b].tokens != after[b].tokens;
  CHECK(any_differs);
  opt.packed_weights = false;
  const auto after_plain = generate(model, *tokenizer, prefix, opt);
  for (std::size_t b = 0; b < after.size(); ++b) CHECK(after[b].tokens == after_plain[b].tokens);
}

TEST_CASE("packed weights: a loaded model packs once, keeps them across generations, and packed_weights false drops them",
          "[packed][generation]") {
  test::TempDir dir;
  {
    torch::manual_seed(9);
    MeshLM model(test::tiny_model_config("amt", 16, 60));
    save_model(*model, dir.path("m.safetensors"));
  }
  MeshGenerator generator(dir.path("m.safetensors"));
  const std::vector<PointCloud> inputs = {PointCloud::Random(64, 6), PointCloud::Random(64, 6)};
  SamplingOptions opt;
  opt.max_tokens = 80;
  opt.seed = 4;
  CHECK_FALSE(generator.model()->transformer->packed());  // nothing packed before a generation
  const auto first = generator.generate_batch(inputs, {-1, -1}, opt);
  CHECK(generator.model()->transformer->packed() == packed_linear_available());
  const auto again = generator.generate_batch(inputs, {-1, -1}, opt);
  CHECK(generator.model()->transformer->packed() == packed_linear_available());
  opt.packed_weights = false;
  const auto plain = generator.generate_batch(inputs, {-1, -1}, opt);
  CHECK_FALSE(generator.model()->transformer->packed());
  for (std::size_t i = 0; i < inputs.size(); ++i) {
    CHECK(first[i].generated.tokens == again[i].generated.tokens);
    CHECK(first[i].generated.tokens == plain[i].generated.tokens);
  }
}

// Training with weights packed once per step (model/step_packed_linear.hpp).
// Hidden ([.brgemm]): ctest runs these through tests/run_or_skip.sh, which
// skips them on a CPU without AVX-512 (oneDNN's float32 brgemm), where
// nothing is packed and there would be nothing to test.
TEST_CASE("step-packed linear: output and all three gradients equal a float64 product, per layer shape", "[.brgemm][packed]") {
  REQUIRE(packed_linear_available());
  torch::manual_seed(2);
  StepPackedWeights scope(true);
  REQUIRE(StepPackedWeights::active());
  for (const bool with_bias : {true, false}) {
    for (const auto& [in, out] : std::vector<std::pair<int64_t, int64_t>>{{256, 256}, {256, 1024}, {1024, 256}, {768, 3072}, {96, 37}}) {
      torch::nn::Linear layer(torch::nn::LinearOptions(in, out).bias(with_bias));
      for (const int64_t rows : {3, 33, 512}) {
        INFO("in " << in << " out " << out << " rows " << rows << " bias " << with_bias);
        // A strided input (every other column), as attention's views are.
        const torch::Tensor x = torch::randn({2, rows, 2 * in}).slice(2, 0, 2 * in, 2).requires_grad_(true);
        const torch::Tensor dy = torch::randn({2, rows, out});
        layer->zero_grad();
        const torch::Tensor y = run_linear(layer, nullptr, x);
        y.backward(dy);
        const torch::Tensor dx = x.grad().clone();
        // The float64 reference, by hand.
        const torch::Tensor x64 = x.detach().to(torch::kFloat64).reshape({-1, in}), dy64 = dy.to(torch::kFloat64).reshape({-1, out});
        const torch::Tensor w64 = layer->weight.detach().to(torch::kFloat64);
        torch::Tensor y64 = torch::mm(x64, w64.t());
        if (with_bias) y64 = y64 + layer->bias.detach().to(torch::kFloat64);
        const auto gap = [](const torch::Tensor& a, const torch::Tensor& b) {
          return (a.to(torch::kFloat64).reshape(b.sizes()) - b).abs().max().item<double>();
        };
        CHECK(y.grad_fn()->name().find("StepPacked") != std::string::npos);
        CHECK(gap(y, y64) < 1e-4);
        CHECK(gap(dx, torch::mm(dy64, w64)) < 1e-4);
        CHECK(gap(layer->weight.grad(), torch::mm(dy64.t(), x64)) < 1e-3);
        if (with_bias) CHECK(gap(layer->bias.grad(), dy64.sum(0)) < 1e-3);
      }
    }
  }
}

TEST_CASE("step-packed linear: packed once per optimizer step, repacked after it, today's path without the scope",
          "[.brgemm][packed]") {
  REQUIRE(packed_linear_available());
  torch::manual_seed(4);
  torch::nn::Linear layer(64, 96);
  torch::optim::AdamW optimizer(layer->parameters(), torch::optim::AdamWOptions(1e-2));
  const torch::Tensor x = torch::randn({40, 64});
  const auto step = [&](int micro_batches) {
    optimizer.zero_grad();
    for (int i = 0; i < micro_batches; ++i) run_linear(layer, nullptr, x).square().mean().backward();
  };
  {
    StepPackedWeights scope(true);
    const long before = StepPackedWeights::packings();
    step(3);  // three micro-batches, one packing
    CHECK(StepPackedWeights::packings() == before + 1);
    optimizer.step();
    // The changed weights are packed again, and the product follows them.
    const torch::Tensor y = run_linear(layer, nullptr, x);
    CHECK(StepPackedWeights::packings() == before + 2);
    CHECK((y - torch::linear(x, layer->weight, layer->bias)).abs().max().item<float>() < 1e-4);
    // A backward whose packed copies were reordered since its forward (a
    // forward after a step) is refused, not run with the new weights.
    optimizer.zero_grad();
    const torch::Tensor early = run_linear(layer, nullptr, x).square().mean();
    optimizer.step();
    run_linear(layer, nullptr, x);
    CHECK_THROWS_WITH(early.backward(), Catch::Contains("changed between its forward and its backward"));
    // Without gradients, or under a disabled scope, ATen's layer runs.
    StepPackedWeights off(false);
    torch::NoGradGuard no_grad;
    const long packed_so_far = StepPackedWeights::packings();
    run_linear(layer, nullptr, x);
    CHECK(StepPackedWeights::packings() == packed_so_far);
  }
  CHECK_FALSE(StepPackedWeights::active());
  const torch::Tensor y = run_linear(layer, nullptr, x.clone().requires_grad_(true));
  CHECK(y.grad_fn()->name().find("StepPacked") == std::string::npos);
}

TEST_CASE("packed weights: a scope of the other type packs as its own and leaves them as they were, and --bf16's products are named",
          "[packed][generation]") {
  torch::manual_seed(5);
  MeshLM model(test::tiny_model_config("amt", 16, 60));
  OptCausalLMImpl& lm = *model->transformer;
  {
    PackedWeightsScope outer(lm, true);
    CHECK(lm.packed());
    CHECK(lm.packed_type() == torch::kFloat32);
    {
      PackedWeightsScope inner(lm, true, torch::kBFloat16);
      CHECK(lm.packed_type() == torch::kBFloat16);
    }
    CHECK(lm.packed());
    CHECK(lm.packed_type() == torch::kFloat32);
  }
  CHECK_FALSE(lm.packed());
  SamplingOptions opt;
  CHECK(products_path(opt) == "float32 packed");
  opt.bfloat16 = true;
  CHECK(packed_bfloat16(opt) == packed_bfloat16_available());
  CHECK(products_path(opt) == (packed_bfloat16_available() ? "bfloat16 packed" : "bfloat16 autocast"));
  opt.packed_weights = false;
  CHECK(products_path(opt) == "bfloat16 autocast");
  opt.bfloat16 = false;
  CHECK(products_path(opt) == "float32 aten");
}

// Bfloat16 weights packed once (--bf16 on a CPU with bfloat16 units).
// Hidden ([.brgemm-bf16]): ctest runs these through tests/run_or_skip.sh,
// which skips them on a CPU without AVX512_BF16, where --bf16 is autocast.
TEST_CASE("bfloat16 packed linear: equals a float64 product of the rounded input and weights, not float32's",
          "[.brgemm-bf16][packed]") {
  REQUIRE(packed_bfloat16_available());
  torch::manual_seed(3);
  torch::NoGradGuard no_grad;
  const auto round = [](const torch::Tensor& t) { return t.to(torch::kBFloat16).to(torch::kFloat64); };
  for (const bool with_bias : {true, false}) {
    for (const auto& [in, out] : std::vector<std::pair<int64_t, int64_t>>{{64, 64}, {256, 1024}, {768, 3072}, {96, 37}}) {
      const torch::Tensor w = torch::randn({out, in}) / std::sqrt(static_cast<double>(in));
      const torch::Tensor b = with_bias ? torch::randn({out}) : torch::Tensor();
      const PackedLinear packed(w, b, torch::kBFloat16);
      CHECK(packed.type() == torch::kBFloat16);
      for (const int64_t rows : {1, 3, 16, 33, 512}) {
        INFO("in " << in << " out " << out << " rows " << rows << " bias " << with_bias << " kernel '" << packed.kernel(rows) << "'");
        CHECK(packed.kernel(rows).find("brg") != std::string::npos);
        const torch::Tensor x = torch::randn({rows, 1, in});
        // The bias is added in float32, unrounded.
        const torch::Tensor want = torch::linear(round(x), round(w), with_bias ? b.to(torch::kFloat64) : torch::Tensor());
        const torch::Tensor got = packed.forward(x);
        REQUIRE(got.scalar_type() == torch::kFloat32);
        REQUIRE(got.sizes() == want.sizes());
        CHECK((got.to(torch::kFloat64) - want).abs().max().item<double>() < 1e-4);
        const torch::Tensor full = torch::linear(x.to(torch::kFloat64), w.to(torch::kFloat64), with_bias ? b.to(torch::kFloat64) : torch::Tensor());
        CHECK((got.to(torch::kFloat64) - full).abs().max().item<double>() > 1e-3);  // the rounding shows
      }
    }
  }
}

namespace {
// The bfloat16 tests' model: tiny, seeded, in eval mode.
MeshLM seeded_tiny_model(uint64_t seed, const ModelConfig& c) {
  torch::manual_seed(seed);
  MeshLM model(c);
  model->eval();
  return model;
}
}  // namespace

TEST_CASE("bfloat16 packed weights: --bf16 generation on them, near float32's logits, reproducible, dropped after",
          "[.brgemm-bf16][generation]") {
  REQUIRE(packed_bfloat16_available());
  const ModelConfig c = test::tiny_model_config("amt", 16, 60);
  MeshLM model = seeded_tiny_model(8, c);
  const auto tokenizer = make_tokenizer("amt", c.tokenizer_options());
  torch::NoGradGuard no_grad;
  const torch::Tensor prefix = model->encode_prefix(torch::rand({3, 16, 6}));
  const torch::Tensor h = torch::randn({3, c.decoder.hidden});
  const torch::Tensor full = model->transformer->logits(h);
  {
    PackedWeightsScope scope(*model->transformer, true, torch::kBFloat16);
    const torch::Tensor narrow = model->transformer->logits(h);
    CHECK(narrow.scalar_type() == torch::kFloat32);
    test::check_near_not_equal(narrow, full, 0.05);
  }
  SamplingOptions opt;
  opt.max_tokens = 60;
  opt.seed = 2;
  opt.bfloat16 = true;
  REQUIRE(products_path(opt) == "bfloat16 packed");
  const auto first = generate(model, *tokenizer, prefix, opt);
  CHECK_FALSE(model->transformer->packed());
  const auto again = generate(model, *tokenizer, prefix, opt);
  for (std::size_t b = 0; b < first.size(); ++b) CHECK(first[b].tokens == again[b].tokens);

  // A loaded model packs as each generation asks: float32, then bfloat16, then float32 again.
  test::TempDir dir;
  save_model(*model, dir.path("m.safetensors"));
  MeshGenerator generator(dir.path("m.safetensors"));
  const std::vector<PointCloud> inputs = {PointCloud::Random(64, 6)};
  opt.bfloat16 = false;
  const auto wide = generator.generate_batch(inputs, {-1}, opt);
  CHECK(generator.model()->transformer->packed_type() == torch::kFloat32);
  CHECK_FALSE(generator.model()->point_encoder->shape()->packed());  // float32 encodes on the layers' own weights
  opt.bfloat16 = true;
  const auto bf16 = generator.generate_batch(inputs, {-1}, opt);
  CHECK(generator.model()->transformer->packed());
  CHECK(generator.model()->transformer->packed_type() == torch::kBFloat16);
  CHECK(generator.model()->point_encoder->shape()->packed());
  CHECK(generator.model()->point_encoder->shape()->packed_type() == torch::kBFloat16);
  CHECK(generator.generate_batch(inputs, {-1}, opt)[0].generated.tokens == bf16[0].generated.tokens);
  opt.bfloat16 = false;
  CHECK(generator.generate_batch(inputs, {-1}, opt)[0].generated.tokens == wide[0].generated.tokens);
  CHECK(generator.model()->transformer->packed_type() == torch::kFloat32);
  CHECK_FALSE(generator.model()->point_encoder->shape()->packed());
}

TEST_CASE("bfloat16 packed encoder: the prefix near float32's, not equal, and float32's bit for bit after the scope",
          "[.brgemm-bf16][packed]") {
  REQUIRE(packed_bfloat16_available());
  MeshLM model = seeded_tiny_model(9, test::tiny_model_config("amt", 16, 60));
  torch::NoGradGuard no_grad;
  const torch::Tensor cloud = torch::rand({2, 300, 6}) - 0.5;
  const torch::Tensor full = model->encode_prefix(cloud);
  ShapePerceiverImpl& shape = *model->point_encoder->shape();
  {
    PackedEncoderScope scope(shape, torch::kBFloat16);
    CHECK(shape.packed());
    const torch::Tensor narrow = model->encode_prefix(cloud);
    CHECK(narrow.scalar_type() == torch::kFloat32);
    test::check_near_not_equal(narrow, full, 0.05);
    CHECK(torch::equal(model->encode_prefix(cloud), narrow));  // the same rounding each time
  }
  CHECK_FALSE(shape.packed());
  CHECK(torch::equal(model->encode_prefix(cloud), full));
}
