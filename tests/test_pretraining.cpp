// Encoder pretraining (train.objective: occupancy) through the one training
// loop, and mesh training from a pretrained encoder (model.encoder.init):
// the loss against a plain float64 version, exact resume, a frozen encoder
// left bit for bit, and a wrong init file refused before anything is written.
#include <catch2/catch.hpp>

#include <cmath>
#include <cstdlib>
#include <filesystem>

#include "core/checkpoint_folder.hpp"
#include "core/error.hpp"
#include "eval/evaluator.hpp"
#include "eval/occupancy_eval.hpp"
#include "model/model_file.hpp"
#include "model/occupancy.hpp"
#include "model/weights.hpp"
#include "tests/temp_dir.hpp"
#include "tests/tiny_run.hpp"
#include "trainer/metrics_log.hpp"
#include "trainer/train_config.hpp"
#include "trainer/trainer.hpp"

using namespace meshlm;
using test::TempDir;

namespace {

const char* kEncoder =
    "  encoder: {width: 32, heads: 2, num_latents: 8, encoder_layers: 1, decoder_layers: 1, embed_dim: 8, "
    "trainable: true, occupancy_decoder: true}\n";

std::string pretrain_config(const TempDir& dir) {
  return dir.file("pretrain.yaml",
                  std::string("model:\n  tokenizer: amt\n  max_faces: 100\n"
                              "  decoder: {layers: 1, hidden: 16, heads: 2, ffn: 32, pre_layer_norm: true, dropout: 0.0}\n") +
                      kEncoder + "train:\n  objective: occupancy\n  train_data: " + dir.path("data/train.h5") +
                      "\n  eval_data: " + dir.path("data/eval.h5") +
                      "\n  steps: 12\n  batch_size: 2\n  points: 128\n  lr: 3.0e-3\n  warmup_steps: 2\n  min_lr: 1.0e-4\n"
                      "  eval_every: 6\n  eval_batches: 1\n  log_every: 3\n  checkpoint_every: 3\n  keep_last: 2\n  threads: 1\n"
                      "  occupancy: {near_weight: 0.1, kl_weight: 0.001}\n");
}

std::vector<double> logged_losses(const std::string& run) {
  std::vector<double> out;
  for (const auto& m : read_metrics(run + "/metrics.jsonl")) out.push_back(m.loss);
  return out;
}

EncoderConfig small_encoder() {
  EncoderConfig c;
  c.width = 16;
  c.heads = 2;
  c.num_latents = 4;
  c.encoder_layers = 1;
  c.decoder_layers = 1;
  c.embed_dim = 4;
  return c;
}

double bce(double logit, double label) {
  // log(1 + e^-|x|) + max(x, 0) - x y, the stable form, in float64.
  return std::log1p(std::exp(-std::abs(logit))) + std::max(logit, 0.0) - logit * label;
}

}  // namespace

TEST_CASE("occupancy loss: BCE on volume and near points and the KL term, as a float64 loop", "[pretrain]") {
  torch::manual_seed(3);
  EncoderConfig c = small_encoder();
  c.occupancy_decoder = true;
  ShapePerceiver shape(c);
  OccupancyBatch b;
  b.points = torch::rand({2, 40, 6}) * 2 - 1;
  b.queries = torch::rand({2, 10, 3}) * 2 - 1;
  b.labels = (torch::rand({2, 10}) > 0.5).to(torch::kFloat32);
  b.uniform = 6;
  const OccupancyWeights w{0.25, 0.01};
  const OccupancyLoss got = occupancy_loss(shape, b, w, false);
  // The reference from the model's pieces, every sum in double.
  const torch::Tensor features = shape->encode_latents(b.points);
  const ShapePosterior post = shape->posterior(features.index({torch::indexing::Slice(), torch::indexing::Slice(1)}));
  const torch::Tensor logits = shape->query_occupancy(b.queries, shape->decode(post.mean)).to(torch::kFloat64);
  double far = 0, near = 0;
  for (int i = 0; i < 2; ++i)
    for (int q = 0; q < 10; ++q) {
      const double v = bce(logits[i][q].item<double>(), b.labels[i][q].item<double>());
      (q < 6 ? far : near) += v;
    }
  far /= 12;
  near /= 8;
  const torch::Tensor mean = post.mean.to(torch::kFloat64), logvar = post.logvar.to(torch::kFloat64);
  double kl = 0;
  for (int i = 0; i < 2; ++i)
    for (int l = 0; l < 4; ++l)
      for (int e = 0; e < 4; ++e) {
        const double m = mean[i][l][e].item<double>(), lv = logvar[i][l][e].item<double>();
        kl += 0.5 * (m * m + std::exp(lv) - 1 - lv);
      }
  kl /= 2 * 4 * 4;  // per shape, the mean over its 4 x 4 latent elements
  CHECK(got.far_bce == Approx(far).epsilon(1e-5));
  CHECK(got.near_bce == Approx(near).epsilon(1e-5));
  CHECK(got.kl == Approx(kl).epsilon(1e-5));
  CHECK(got.loss.item<double>() == Approx(far + 0.25 * near + 0.01 * kl).epsilon(1e-5));
  // Sampling the posterior changes the loss (the training path is not the mean).
  torch::manual_seed(4);
  CHECK(occupancy_loss(shape, b, w, true).loss.item<double>() != Approx(got.loss.item<double>()).epsilon(1e-6));
}

TEST_CASE("occupancy pretraining resumes bit for bit, logs val_iou, optimizes the encoder alone", "[pretrain][resume]") {
  TempDir dir;
  test::prepare_data(dir, 8, true);
  const std::string config = pretrain_config(dir);
  run_training({config, dir.path("a"), false, {}, true, 0});
  TrainRunOptions b{config, dir.path("b"), false, {}, true, 5};
  CHECK(run_training(b).interrupted);
  b.resume = true;
  b.stop_after = 0;
  run_training(b);
  const auto la = logged_losses(dir.path("a")), lb = logged_losses(dir.path("b"));
  REQUIRE(la.size() == 12);
  REQUIRE(lb.size() == 12);
  for (int i = 0; i < 12; ++i) {
    INFO("step " << i + 1);
    CHECK(std::isfinite(la[i]));
    CHECK(la[i] == lb[i]);
  }
  bool iou_logged = false;
  for (const auto& m : read_metrics(dir.path("a/metrics.jsonl")))
    if (m.has_iou) {
      iou_logged = true;
      CHECK((m.val_iou >= 0 && m.val_iou <= 1));
    }
  CHECK(iou_logged);
  // The decoder was not trained: its weights are those of the seed's initialisation.
  torch::manual_seed(0);
  const MeshLM fresh(RunConfig::from_file(config, {}).model);
  const MeshLM trained = load_model(resolve_model_file(dir.path("a")));
  const auto before = module_tensors(*fresh), after = module_tensors(*trained);
  long changed_encoder = 0;
  for (const auto& [name, t] : after) {
    INFO(name);
    if (name.rfind("point_encoder.", 0) == 0) changed_encoder += !torch::equal(t, before.at(name));
    else CHECK(torch::equal(t, before.at(name)));
  }
  CHECK(changed_encoder > 10);
  // So eval, generate and self-sample refuse it by name, before writing
  // anything, instead of scoring the untrained decoder's noise.
  for (const std::string& where : {dir.path("a"), latest_checkpoint(dir.path("a"))})
    CHECK_THROWS_WITH(require_trained_decoder(where), Catch::Contains(where) && Catch::Contains("decoder was never trained") &&
                                                          Catch::Contains("eval-occupancy"));
  const std::string out = dir.path("eval-out");
  CHECK(std::system((std::string(MESHLM_BINARY) + " eval --checkpoint " + dir.path("a") + " --data " + dir.path("data/eval.h5") +
                     " --out " + out + " > " + dir.path("eval.log") + " 2>&1").c_str()) != 0);
  CHECK_THAT(test::slurp(dir.path("eval.log")), Catch::Contains("decoder was never trained"));
  CHECK_FALSE(std::filesystem::exists(out));
  // eval-occupancy scores it: per-shape IoU whose mean is the summary's,
  // and a reconstruction per shown shape.
  OccupancyEvalOptions occ;
  occ.checkpoint = dir.path("a");
  occ.data = dir.path("data/eval.h5");
  occ.out = dir.path("occ");
  occ.grid = 16;
  occ.report_samples = 1;
  occ.threads = 1;
  const OccupancyEvalSummary scored = run_occupancy_evaluation(occ);
  REQUIRE(scored.shapes >= 1);
  REQUIRE(scored.per_shape_iou.size() == static_cast<std::size_t>(scored.shapes));
  double sum = 0;
  for (const double iou : scored.per_shape_iou) {
    CHECK((iou >= 0 && iou <= 1));
    sum += iou;
  }
  CHECK(scored.iou.mean == Approx(sum / scored.shapes));
  for (const char* file : {"summary.json", "shapes.csv", "report.html"}) CHECK(std::filesystem::exists(dir.path("occ") + "/" + file));
}

TEST_CASE("mesh training from a pretrained encoder: frozen stays bit for bit, fine-tuned moves", "[pretrain][init]") {
  TempDir dir;
  test::prepare_data(dir, 8, true);
  run_training({pretrain_config(dir), dir.path("pre"), false, {"train.steps=3"}, true, 0});
  const std::string config = test::write_config(dir);
  const MeshLM pretrained = load_model(resolve_model_file(dir.path("pre")));
  const auto encoder = module_tensors(*pretrained->point_encoder);
  const std::vector<std::string> init = {"model.encoder.init=" + dir.path("pre"), "train.steps=6"};
  for (bool trainable : {false, true}) {
    INFO("trainable " << trainable);
    std::vector<std::string> o = init;
    o.push_back(std::string("model.encoder.trainable=") + (trainable ? "true" : "false"));
    const std::string run = dir.path(trainable ? "tuned" : "frozen");
    run_training({config, run, false, o, true, 0});
    const MeshLM after = load_model(resolve_model_file(run));
    long equal = 0, total = 0;
    for (const auto& [name, t] : module_tensors(*after->point_encoder)) {
      if (name.find("geo_decoder") != std::string::npos) continue;
      ++total;
      equal += torch::equal(t, encoder.at(name));
    }
    REQUIRE(total > 10);
    if (trainable) CHECK(equal < total);
    else CHECK(equal == total);  // every encoder tensor bit for bit
  }
}

TEST_CASE("model.encoder.init: a missing or mismatched file fails before the run folder is written", "[pretrain][init]") {
  TempDir dir;
  test::prepare_data(dir, 8, true);
  const std::string config = test::write_config(dir);
  const std::string run = dir.path("run");
  CHECK_THROWS_WITH(run_training({config, run, false, {"model.encoder.init=" + dir.path("nothing.safetensors")}, true, 0}),
                    Catch::Contains("model.encoder.init") && Catch::Contains(dir.path("nothing.safetensors")));
  CHECK_FALSE(std::filesystem::exists(run));
  // An encoder of another width: the first tensor named, with both shapes.
  torch::manual_seed(0);
  ModelConfig other = RunConfig::from_file(config, {}).model;
  other.encoder.width = 16;
  MeshLM wide(other);
  const std::string file = dir.path("other.safetensors");
  save_model(*wide, file);
  CHECK_THROWS_WITH(run_training({config, run, false, {"model.encoder.init=" + file}, true, 0}),
                    Catch::Contains(file) && Catch::Contains("point_encoder.model.shape_model.") &&
                        Catch::Contains("has shape") && Catch::Contains("the model expects"));
  CHECK_FALSE(std::filesystem::exists(run));
}

TEST_CASE("train.occupancy.sample_posterior: the mean by default, posterior samples when asked, and the run records it",
          "[pretrain]") {
  TempDir dir;
  test::prepare_data(dir, 8, true);
  const std::string config = pretrain_config(dir);
  run_training({config, dir.path("mean"), false, {"train.steps=3"}, true, 0});
  run_training({config, dir.path("sampled"), false, {"train.steps=3", "train.occupancy.sample_posterior=true"}, true, 0});
  const auto mean = logged_losses(dir.path("mean")), sampled = logged_losses(dir.path("sampled"));
  REQUIRE(mean.size() == 3);
  REQUIRE(sampled.size() == 3);
  CHECK(mean[0] != sampled[0]);  // the same first batch, another latent
  CHECK(RunConfig::from_file(dir.path("mean/config.yaml"), {}).train.occupancy_sample_posterior == false);
  CHECK(RunConfig::from_file(dir.path("sampled/config.yaml"), {}).train.occupancy_sample_posterior == true);
}

TEST_CASE("farthest-point samples: from point 0, each next the farthest from those taken, in any input order", "[pretrain][encoder]") {
  const torch::Tensor line = torch::tensor({0.0, 0.1, 0.9, 1.0, 0.5, 0.3}).view({1, 6, 1}).expand({1, 6, 3}).contiguous();
  // 0, then 1.0 (index 3), then 0.5 (4), then 0.3 (5): 0.2 from the nearest taken, where 0.1 and 0.9 are 0.1.
  CHECK(farthest_point_indices(line, 4).equal(torch::tensor({0, 3, 4, 5}, torch::kLong).view({1, 4})));
  torch::manual_seed(1);
  const torch::Tensor cloud = torch::rand({2, 64, 3});
  torch::Tensor order = torch::cat({torch::zeros({1}, torch::kLong), torch::randperm(63, torch::kLong) + 1});
  const torch::Tensor shuffled = cloud.index_select(1, order);
  const torch::Tensor a = farthest_point_indices(cloud, 16), b = farthest_point_indices(shuffled, 16);
  for (int64_t s = 0; s < 2; ++s)
    CHECK(cloud[s].index_select(0, a[s]).equal(shuffled[s].index_select(0, b[s])));  // the same points, the same order
}

TEST_CASE("model.encoder.point_queries: latents start at the cloud's farthest-point samples, and read the cloud as a set",
          "[pretrain][encoder][init]") {
  EncoderConfig c = small_encoder();
  torch::manual_seed(2);
  ShapePerceiver learned(c);
  c.point_queries = true;
  ShapePerceiver anchored(c);
  torch::NoGradGuard no_grad;
  const auto source = module_tensors(*learned);
  for (const auto& [name, t] : module_tensors(*anchored)) t.copy_(source.at(name));
  torch::Tensor points = torch::cat({torch::rand({1, 32, 3}) - 0.5, torch::nn::functional::normalize(torch::randn({1, 32, 3}),
                                                                                                      torch::nn::functional::NormalizeFuncOptions().dim(-1))}, -1);
  const torch::Tensor with_points = anchored->encode_latents(points), without = learned->encode_latents(points);
  CHECK_FALSE(torch::allclose(with_points, without, 1e-3, 1e-3));
  // The cross-attention reads the cloud as a set and FPS picks the same points from any order (point 0 first).
  const torch::Tensor order = torch::cat({torch::zeros({1}, torch::kLong), torch::randperm(31, torch::kLong) + 1});
  CHECK(torch::allclose(anchored->encode_latents(points.index_select(1, order)), with_points, 1e-5, 1e-5));
  CHECK_THROWS_WITH(anchored->encode_latents(points.narrow(1, 0, 3)), Catch::Contains("point_queries") && Catch::Contains("3"));
}

TEST_CASE("model.encoder.init: an encoder pretrained with other point_queries is refused, naming the switch", "[pretrain][init]") {
  TempDir dir;
  test::prepare_data(dir, 8, true);
  const std::string config = test::write_config(dir);
  ModelConfig other = RunConfig::from_file(config, {}).model;
  other.encoder.point_queries = true;
  MeshLM anchored(other);
  const std::string file = dir.path("anchored.safetensors");
  save_model(*anchored, file);
  const std::string run = dir.path("run");
  CHECK_THROWS_WITH(run_training({config, run, false, {"model.encoder.init=" + file}, true, 0}),
                    Catch::Contains(file) && Catch::Contains("point_queries"));
  CHECK_FALSE(std::filesystem::exists(run));
  run_training({config, run, false, {"model.encoder.init=" + file, "model.encoder.point_queries=true", "train.steps=2"}, true, 0});
  CHECK(RunConfig::from_file(run + "/config.yaml", {}).model.encoder.point_queries);
}
