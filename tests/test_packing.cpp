// Packed training: samples end to end in one row, attention kept inside each
// sample, must give the loss and gradients of the same samples padded, in
// float64 to 1e-10; the varlen kernel must equal the masked reference; the
// loader's token budget must fill batches and resume exactly.
#include <catch2/catch.hpp>
#include <torch/torch.h>

#include <numeric>

#include "data/loader.hpp"
#include "model/attention.hpp"
#include "model/fused_attention.hpp"
#include "model/mesh_lm.hpp"
#include "model/teacher_forcing.hpp"
#include "tests/temp_dir.hpp"
#include "tests/tiny_model_config.hpp"
#include "tests/tiny_run.hpp"
#include "trainer/trainer.hpp"

using namespace meshlm;
using test::TempDir;

namespace {

// Sample ids of rows made of runs of the given lengths.
torch::Tensor runs_of(const std::vector<std::vector<int64_t>>& rows) {
  std::vector<torch::Tensor> out;
  for (const auto& lengths : rows) {
    std::vector<int64_t> ids;
    for (std::size_t s = 0; s < lengths.size(); ++s) ids.insert(ids.end(), static_cast<std::size_t>(lengths[s]), static_cast<int64_t>(s));
    out.push_back(torch::tensor(ids, torch::kLong));
  }
  return torch::stack(out);
}

double max_difference(const torch::Tensor& a, const torch::Tensor& b) { return (a - b).abs().max().item<double>(); }

}  // namespace

TEST_CASE("varlen fused attention equals the reference masked to each packed sample", "[attention][packing]") {
  torch::manual_seed(3);
  // Runs that start inside, at and across the 128-key tiles, one of a single position.
  const torch::Tensor ids = runs_of({{100, 1, 200, 99}, {128, 128, 144}});
  const int64_t b = 2, h = 2, t = 400, d = 16;
  const auto f64 = torch::TensorOptions().dtype(torch::kFloat64);
  const torch::Tensor q0 = torch::randn({b, h, t, d}, f64), k0 = torch::randn({b, h, t, d}, f64),
                      v0 = torch::randn({b, h, t, d}, f64), grad = torch::randn({b, h, t, d}, f64);
  auto run = [&](bool fused) {
    torch::Tensor q = q0.clone().requires_grad_(), k = k0.clone().requires_grad_(), v = v0.clone().requires_grad_();
    AttentionOptions o;
    o.causal = true;
    o.sample_ids = ids;
    const torch::Tensor out = fused ? fused_attention(q, k, v, true, {}, ids) : reference_attention(q, k, v, o);
    (out * grad).sum().backward();
    return std::vector<torch::Tensor>{out.detach(), q.grad(), k.grad(), v.grad()};
  };
  const auto want = run(false), got = run(true);
  for (int i = 0; i < 4; ++i) {
    INFO("output / dq / dk / dv: " << i);
    CHECK(max_difference(got[i], want[i]) < 1e-12);
  }
  // A query never sees another sample: changing sample 0's keys leaves sample 2's outputs alone.
  torch::Tensor k1 = k0.clone();
  k1.narrow(2, 0, 100).add_(1.0);
  const torch::Tensor a = fused_attention(q0, k0, v0, true, {}, ids), c = fused_attention(q0, k1, v0, true, {}, ids);
  CHECK(max_difference(a[0].narrow(1, 101, 299), c[0].narrow(1, 101, 299)) == 0.0);
  CHECK(max_difference(a[0].narrow(1, 0, 100), c[0].narrow(1, 0, 100)) > 0.0);
  CHECK_THROWS_WITH(fused_attention(q0, k0, v0, true, {}, ids.narrow(1, 0, 10)), Catch::Contains("sample_ids"));
}

TEST_CASE("a packed batch has the loss and gradients of the same samples padded (float64, 1e-10)", "[packing]") {
  TempDir dir;
  test::prepare_data(dir);
  LoaderConfig lc;
  lc.max_seq_ratio = 10;
  Loader loader(dir.path("data/train.h5"), lc);
  std::vector<Sample> samples(3);
  // Three lengths: the padded batch really pads.
  for (long i = 0; i < 3; ++i) REQUIRE(loader.make_sample(i, static_cast<int>(i), &samples[static_cast<std::size_t>(i)]));
  REQUIRE(samples[0].encoded.tokens.size() != samples[1].encoded.tokens.size());

  // With the face-count condition too: its token is part of every sample's prefix.
  const bool face_count = GENERATE(false, true);
  INFO("face_count_condition " << face_count);
  ModelConfig mc = test::tiny_model_config("amt", 128, 100);
  mc.face_count_condition = face_count;
  torch::manual_seed(0);
  MeshLM model(mc);
  model->to(torch::kFloat64);
  auto loss_and_grads = [&](bool packed) {
    model->zero_grad();
    SampleBatch b = to_sample_batch(samples, 64, packed);
    b.points = b.points.to(torch::kFloat64);
    const torch::Tensor face_ids = face_count ? model->face_count_ids(b.faces, false) : torch::Tensor();
    const LossOutput out =
        packed ? model->forward_packed(b.points, b.packed, face_ids) : model->forward(b.points, b.tokens, face_ids);
    out.loss.backward();
    std::vector<torch::Tensor> grads{out.loss.detach().reshape({1})};
    for (const auto& p : model->parameters())
      grads.push_back(p.grad().defined() ? p.grad().detach().clone() : torch::zeros_like(p));
    return std::make_pair(out.tokens, grads);
  };
  const auto padded = loss_and_grads(false), packed = loss_and_grads(true);
  CHECK(padded.first == packed.first);
  const long want_tokens = std::accumulate(samples.begin(), samples.end(), 0L,
                                           [](long n, const Sample& s) { return n + static_cast<long>(s.encoded.tokens.size()) + 2; });
  CHECK(packed.first == want_tokens);
  REQUIRE(padded.second.size() == packed.second.size());
  double worst = 0;
  for (std::size_t i = 0; i < padded.second.size(); ++i) worst = std::max(worst, max_difference(packed.second[i], padded.second[i]));
  INFO("loss " << padded.second[0].item<double>() << ", largest difference " << worst);
  CHECK(worst < 1e-10);
  CHECK(padded.second[0].item<double>() > 1.0);  // an untrained model: a real loss, not a trivial zero
}

TEST_CASE("train.tokens_per_batch fills each batch to the budget and resumes exactly", "[packing][trainer]") {
  TempDir dir;
  test::prepare_data(dir, 12);
  const std::string config = test::write_config(dir);
  const long budget = 700;
  LoaderConfig lc;
  lc.max_seq_ratio = 10;
  lc.tokens_per_batch = budget;
  lc.prefix_tokens = 9;
  lc.augment = false;
  Loader loader(dir.path("data/train.h5"), lc);
  loader.start_epoch(0);
  std::vector<Sample> batch;
  long batches = 0, samples = 0;
  bool several = false;
  while (loader.next(&batch)) {
    long cost = 0;
    for (const auto& s : batch) cost += 9 + static_cast<long>(s.encoded.tokens.size()) + 2;
    CHECK((cost <= budget || batch.size() == 1));
    several = several || batch.size() > 1;
    samples += static_cast<long>(batch.size());
    ++batches;
    CHECK(loader.position() == samples);
  }
  CHECK(several);
  CHECK(samples == loader.samples_per_epoch());

  const std::vector<std::string> overrides = {"train.tokens_per_batch=" + std::to_string(budget), "train.steps=12",
                                              "model.decoder.dropout=0.0"};
  run_training({config, dir.path("straight"), false, overrides, true, 0});
  const auto want = test::losses(dir.path("straight"));
  REQUIRE(want.size() == 12);
  for (long stop : {3, 7}) {
    TrainRunOptions o{config, dir.path("stopped-" + std::to_string(stop)), false, overrides, true, stop};
    run_training(o);
    o.resume = true;
    o.stop_after = 0;
    run_training(o);
    CHECK(test::losses(o.run_dir) == want);
  }
  CHECK_THROWS_WITH(run_training({config, dir.path("small"), false, {"train.tokens_per_batch=50"}, true, 0}),
                    Catch::Contains("tokens_per_batch") && Catch::Contains("positions"));
}
