// MeshLM against the independent plain-torch reference of
// tests/golden/make_model_goldens.py: same weights (official names), same
// inputs, outputs within 1e-4 relative in float32, pre- and post-LN.
#include <catch2/catch.hpp>

#include <filesystem>

#include "model/mesh_lm.hpp"
#include "model/weights.hpp"
#include "tests/tiny_model_config.hpp"

using namespace meshlm;

namespace {

const std::filesystem::path kGolden = std::filesystem::path(MESHLM_SOURCE_DIR) / "tests" / "golden";

ModelConfig golden_config(bool pre_ln) { return test::tiny_model_config("amt", 128, 20, pre_ln); }

double relative_error(const torch::Tensor& a, const torch::Tensor& b) {
  return (a.to(torch::kFloat64) - b.to(torch::kFloat64)).abs().max().item<double>() /
         b.to(torch::kFloat64).abs().max().item<double>();
}

}  // namespace

TEST_CASE("MeshLM matches the plain-torch reference (golden files)", "[model][parity]") {
  for (bool pre_ln : {true, false}) {
    const std::string tag = pre_ln ? "pre_ln" : "post_ln";
    INFO(tag);
    MeshLM model(golden_config(pre_ln));
    model->eval();
    const auto weights = read_safetensors((kGolden / ("model_" + tag + "_weights.safetensors")).string());
    const WeightLoadReport report = load_weights(*model, weights, tag);
    CHECK(report.missing.empty());
    const auto io = read_safetensors((kGolden / ("model_" + tag + "_io.safetensors")).string()).tensors;
    torch::NoGradGuard no_grad;
    const torch::Tensor points = io.at("input.points");
    CHECK(relative_error(model->point_encoder->shape()->encode_latents(points), io.at("output.encode_latents")) < 1e-4);
    {
      // Under autograd the encoder's products take the differentiable path (rows_linear).
      torch::AutoGradMode with_grad(true);
      CHECK(relative_error(model->point_encoder->shape()->encode_latents(points).detach(), io.at("output.encode_latents")) <
            1e-4);
    }
    CHECK(relative_error(model->encode_prefix(points), io.at("output.prefix")) < 1e-4);
    TokenBatch batch{io.at("input.tokens"), io.at("input.roles"), io.at("input.mask")};
    const LossOutput out = model->forward(points, batch);
    const torch::Tensor mask = batch.mask.unsqueeze(-1).expand_as(out.logits);
    CHECK(relative_error(out.logits.masked_select(mask), io.at("output.logits").masked_select(mask)) < 1e-4);
    CHECK(out.loss.item<double>() == Approx(io.at("output.loss").item<double>()).epsilon(1e-5));
  }
}

TEST_CASE("KV-cache decoding gives the logits of full recomputation", "[model][generation]") {
  for (bool pre_ln : {true, false}) {
    torch::manual_seed(3);
    ModelConfig c = golden_config(pre_ln);
    MeshLM model(c);
    model->eval();
    torch::NoGradGuard no_grad;
    const torch::Tensor points = torch::rand({1, 32, 6});
    Encoded seq;
    seq.tokens = {5, 9, 11, 128, 2, 7, 7};
    seq.roles = {4, 5, 6, 3, 4, 5, 6};
    const TokenBatch batch = make_token_batch({seq});
    const torch::Tensor full = model->forward(points, batch).logits;  // (1, L, V)
    KVCache cache;
    torch::Tensor step_logits = model->start(model->encode_prefix(points), &cache);
    CHECK(relative_error(step_logits, full.index({0, 0}).unsqueeze(0)) < 1e-5);
    for (int64_t j = 0; j + 1 < batch.tokens.size(1); ++j) {
      step_logits = model->step(batch.tokens.index({torch::indexing::Slice(), j}),
                                batch.roles.index({torch::indexing::Slice(), j}), &cache);
      INFO("step " << j);
      CHECK(relative_error(step_logits, full.index({0, j + 1}).unsqueeze(0)) < 1e-5);
    }
    // prefill (what generation runs) fills the cache start fills, skipping
    // the last layer's work past its keys and values: the next steps agree bit for bit.
    KVCache started, prefilled;
    model->start(model->encode_prefix(points), &started);
    model->prefill(model->encode_prefix(points), &prefilled);
    CHECK(prefilled.length() == started.length());
    CHECK(prefilled.position_shift == started.position_shift);
    for (int64_t j = 0; j < 3; ++j) {
      const torch::Tensor token = batch.tokens.index({torch::indexing::Slice(), j});
      const torch::Tensor role = batch.roles.index({torch::indexing::Slice(), j});
      CHECK(torch::equal(model->step(token, role, &prefilled), model->step(token, role, &started)));
    }
  }
}
