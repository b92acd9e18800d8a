// Retrieve and edit (issue 41): model.reference puts a training mesh's
// tokens between the point prefix and the target. The loss covers the
// target only, training references are other training meshes (never the
// mesh itself, never a held-out uid) or a corrupted copy, generation
// reproduces for a seed whatever the batch, and a model without the option
// is today's.
#include <catch2/catch.hpp>

#include <algorithm>
#include <cmath>
#include <filesystem>
#include <random>
#include <nlohmann/json.hpp>

#include "core/checkpoint_folder.hpp"
#include "core/child_process.hpp"
#include "data/io/mesh_io.hpp"
#include "data/dataset.hpp"
#include "data/loader.hpp"
#include "data/mesh/clean.hpp"
#include "data/mesh/quantize.hpp"
#include "eval/evaluator.hpp"
#include "eval/report.hpp"
#include "eval/run_probe.hpp"
#include "eval/summary_compare.hpp"
#include "eval/retrieval.hpp"
#include "eval/shown_mesh.hpp"
#include "model/mesh_generation.hpp"
#include "model/mesh_lm.hpp"
#include "model/model_file.hpp"
#include "model/weights.hpp"
#include "model/teacher_forcing.hpp"
#include "tests/temp_dir.hpp"
#include "tests/test_assets.hpp"
#include "tests/tiny_model_config.hpp"
#include "tests/tiny_run.hpp"
#include "trainer/trainer.hpp"

using namespace meshlm;
using test::TempDir;
using test::slurp;

namespace {

ModelConfig reference_config() {
  ModelConfig c = test::tiny_model_config("amt", 32, 100);
  c.reference = "nearest";
  return c;
}

Encoded tokens_of(const Mesh& mesh, const Tokenizer& tokenizer, int bins) {
  return tokenizer.encode(clean(quantize(normalize_to_unit_box(mesh), bins)));
}

Mesh stretched(Mesh m, int axis, double by) {
  m.vertices.col(axis) *= by;
  return m;
}

// Cross entropy of `logits` rows against `targets`, summed (float64).
torch::Tensor summed_ce(const torch::Tensor& logits, const torch::Tensor& targets) {
  return torch::nn::functional::cross_entropy(logits, targets, torch::nn::functional::CrossEntropyFuncOptions().reduction(torch::kSum));
}

}  // namespace

TEST_CASE("model.reference: the loss covers the target's tokens only (float64, gradients too)", "[reference][model]") {
  const ModelConfig mc = reference_config();
  torch::manual_seed(3);
  MeshLM model(mc);
  model->to(torch::kFloat64);
  const auto tokenizer = make_tokenizer(mc.tokenizer, mc.tokenizer_options());
  const std::vector<Encoded> targets = {tokens_of(test::cube(), *tokenizer, mc.bins),
                                        tokens_of(stretched(test::icosphere(), 1, 0.5), *tokenizer, mc.bins)};
  const std::vector<Encoded> references = {tokens_of(stretched(test::cube(), 0, 0.7), *tokenizer, mc.bins),
                                           tokens_of(test::icosphere(), *tokenizer, mc.bins)};
  REQUIRE(references[0].tokens.size() != references[1].tokens.size());  // prefixes of two lengths
  const torch::Tensor points = torch::rand({2, 32, 6}, torch::kFloat64);
  const PackedTokens packed = make_packed_tokens(targets);

  // The same rows built here by hand, one sample at a time: the loss over
  // the target's positions, and over the reference's as well.
  auto by_hand = [&](bool with_reference_positions) {
    const torch::Tensor prefix = model->encode_prefix(points);
    OptDecoder& decoder = model->transformer->model->decoder;
    torch::Tensor total = torch::zeros({}, torch::kFloat64);
    long count = 0;
    for (int s = 0; s < 2; ++s) {
      const torch::Tensor head = model->reference_prefix(prefix.narrow(0, s, 1), references[s]);
      const PackedTokens t = make_packed_tokens({targets[s]});
      const torch::Tensor x = torch::cat({head, decoder->embed(t.tokens.unsqueeze(0), t.roles.unsqueeze(0))}, 1);
      const int64_t p = head.size(1), l = t.tokens.size(0), n = p + l;
      const torch::Tensor segment = torch::cat({torch::zeros({1, p}, torch::kLong), torch::ones({1, l}, torch::kLong)}, 1);
      const torch::Tensor logits = model->transformer->lm_head(
          decoder->forward(x, segment, torch::arange(n, torch::kLong).unsqueeze(0), {}, nullptr))[0];
      total = total + summed_ce(logits.narrow(0, p - 1, l), t.tokens);
      count += l;
      if (with_reference_positions) {
        const PackedTokens r = make_packed_tokens({references[s]});
        const int64_t first = p - r.tokens.size(0);  // the reference's bos
        total = total + summed_ce(logits.narrow(0, first, r.tokens.size(0) - 1), r.tokens.narrow(0, 1, r.tokens.size(0) - 1));
        count += r.tokens.size(0) - 1;
      }
    }
    return total / static_cast<double>(count);
  };
  auto grads_of = [&](const torch::Tensor& loss) {
    model->zero_grad();
    loss.backward();
    std::vector<torch::Tensor> g;
    for (const auto& p : model->parameters()) g.push_back(p.grad().defined() ? p.grad().clone() : torch::zeros_like(p));
    return g;
  };
  auto largest_difference = [](const std::vector<torch::Tensor>& a, const std::vector<torch::Tensor>& b) {
    double worst = 0;
    for (std::size_t i = 0; i < a.size(); ++i) worst = std::max(worst, (a[i] - b[i]).abs().max().item<double>());
    return worst;
  };
  const LossOutput out = model->forward_packed(points, packed, {}, references);
  CHECK(out.tokens == static_cast<long>(targets[0].tokens.size() + targets[1].tokens.size() + 4));
  const double loss = out.loss.item<double>();
  const std::vector<torch::Tensor> g_model = grads_of(out.loss);
  const torch::Tensor target_only = by_hand(false), with_reference = by_hand(true);
  CHECK(target_only.item<double>() == Approx(loss).epsilon(1e-12));
  CHECK(std::abs(with_reference.item<double>() - loss) > 1e-3);
  const std::vector<torch::Tensor> g_target = grads_of(target_only), g_all = grads_of(with_reference);
  CHECK(largest_difference(g_model, g_target) < 1e-10);
  CHECK(largest_difference(g_model, g_all) > 1e-4);
  // The target reads its reference: the reference segment gets a gradient.
  CHECK(model->reference_embed->weight.grad().abs().sum().item<double>() > 0);
  // A reference changes the target's loss.
  CHECK(std::abs(model->forward_packed(points, packed, {}, {references[1], references[0]}).loss.item<double>() - loss) > 1e-6);
}

TEST_CASE("model.reference_aligned: the target takes a plain model's positions, and teacher forcing, the cache and recomputation agree",
          "[reference][model]") {
  for (int lead : {0, 1}) {
    INFO("reference_lead " << lead);
    ModelConfig mc = reference_config();
    mc.reference_aligned = true;
    mc.reference_lead = lead;
    // The reference reuses the target's rows (and one more for a lead).
    CHECK(mc.max_positions() == mc.max_mesh_tokens() + mc.prefix_length() + lead);
    torch::manual_seed(4);
    MeshLM model(mc);
    model->to(torch::kFloat64);
    model->eval();
    const auto tokenizer = make_tokenizer(mc.tokenizer, mc.tokenizer_options());
    const Encoded target = tokens_of(test::cube(), *tokenizer, mc.bins);
    const Encoded reference = tokens_of(test::icosphere(), *tokenizer, mc.bins);
    const torch::Tensor points = torch::rand({1, 32, 6}, torch::kFloat64);
    const PackedTokens t = make_packed_tokens({target});
    const LossOutput out = model->forward_packed(points, t, {}, {reference});
    const int64_t l = t.tokens.size(0);
    REQUIRE(out.logits.size(1) == l);

    // By hand: the reference right after the point prefix, the target's
    // positions from the prefix length (plus the lead) on.
    const torch::Tensor head = model->reference_prefix(model->encode_prefix(points), reference);
    const int64_t p = head.size(1), p0 = mc.prefix_length();
    REQUIRE(p > p0);
    OptDecoder& decoder = model->transformer->model->decoder;
    const torch::Tensor x = torch::cat({head, decoder->embed(t.tokens.unsqueeze(0), t.roles.unsqueeze(0))}, 1);
    const torch::Tensor segment = torch::cat({torch::zeros({1, p}, torch::kLong), torch::ones({1, l}, torch::kLong)}, 1);
    auto logits_with = [&](const torch::Tensor& positions) {
      return model->transformer->lm_head(decoder->forward(x, segment, positions.unsqueeze(0), {}, nullptr))[0].narrow(0, p - 1, l);
    };
    const torch::Tensor aligned = torch::cat({torch::arange(p, torch::kLong), p0 + lead + torch::arange(l, torch::kLong)});
    CHECK((logits_with(aligned) - out.logits[0]).abs().max().item<double>() < 1e-10);
    CHECK((logits_with(torch::arange(p + l, torch::kLong)) - out.logits[0]).abs().max().item<double>() > 1e-6);

    // Decoding through the cache gives the same logits, token by token.
    KVCache cache;
    std::vector<torch::Tensor> stepped = {model->start(head, &cache)};
    CHECK(cache.position_shift == p - p0 - lead);
    for (int64_t j = 0; j + 1 < l; ++j) stepped.push_back(model->step(t.tokens.narrow(0, j, 1), t.roles.narrow(0, j, 1), &cache));
    CHECK((torch::cat(stepped, 0) - out.logits[0]).abs().max().item<double>() < 1e-10);

    // Generation draws the same with the cache and by recomputing everything.
    torch::manual_seed(4);
    const std::string file = (std::filesystem::temp_directory_path() / "meshlm-aligned-test.safetensors").string();
    {
      MeshLM saved(mc);
      save_model(*saved, file);
    }
    MeshGenerator generator(file);
    std::filesystem::remove(file);
    const PointCloud cloud = encoder_points(sample_surface(normalize_to_unit_box(test::cube()), 256, 0), 64);
    const QuantizedMesh ref = clean(quantize(normalize_to_unit_box(test::icosphere()), mc.bins));
    SamplingOptions o;
    o.seed = 2;
    o.max_tokens = 40;
    o.packed_weights = false;
    const MeshGenerationResult cached = generator.generate_batch({cloud}, {-1}, o, {ref}).front();
    o.use_cache = false;
    const MeshGenerationResult recomputed = generator.generate_batch({cloud}, {-1}, o, {ref}).front();
    CHECK(cached.generated.tokens.size() > 3);
    CHECK(cached.generated.tokens == recomputed.generated.tokens);
    CHECK(ModelConfig::from_yaml_text(mc.to_yaml(), "test").reference_lead == lead);
  }
  ModelConfig mc = reference_config();
  mc.reference_aligned = true;
  CHECK(ModelConfig::from_yaml_text(mc.to_yaml(), "test").reference_aligned);
  ModelConfig plain = mc;
  plain.reference = "none";
  CHECK_THROWS_WITH(plain.validate(), Catch::Contains("model.reference_aligned needs model.reference: nearest"));
  mc.reference_lead = 2;
  CHECK_THROWS_WITH(mc.validate(), Catch::Contains("model.reference_lead must be 0, or 1"));
  mc.reference_aligned = false;
  mc.reference_lead = 1;
  CHECK_THROWS_WITH(mc.validate(), Catch::Contains("model.reference_lead must be 0, or 1"));
}

TEST_CASE("model.reference: a reference too long is refused whole, a plain model is today's", "[reference][model][bad-input]") {
  const ModelConfig mc = reference_config();
  MeshLM model(mc);
  Encoded too_long;
  too_long.tokens.assign(static_cast<std::size_t>(mc.reference_positions() - 1), 3);
  too_long.roles.assign(too_long.tokens.size(), 3);
  const torch::Tensor prefix = model->encode_prefix(torch::rand({1, 16, 6}));
  CHECK_THROWS_WITH(model->reference_prefix(prefix, too_long), Catch::Contains("does not fit") && Catch::Contains("reference positions"));
  too_long.tokens.pop_back();
  too_long.roles.pop_back();
  CHECK(model->reference_prefix(prefix, too_long).size(1) == prefix.size(1) + mc.reference_positions());  // the longest that fits
  const PackedTokens one = make_packed_tokens({too_long});
  CHECK_THROWS_WITH(model->forward(torch::rand({1, 16, 6}), make_token_batch({too_long})), Catch::Contains("train.pack"));
  CHECK_THROWS_WITH(model->forward_packed(torch::rand({1, 16, 6}), one), Catch::Contains("a reference per sample"));

  ModelConfig plain_config = mc;
  plain_config.reference = "none";
  MeshLM plain(plain_config);
  CHECK(plain_config.max_positions() == plain_config.max_mesh_tokens() + plain_config.prefix_length());
  CHECK(mc.max_positions() == plain_config.max_positions() + mc.max_mesh_tokens());
  for (const auto& p : plain->named_parameters()) CHECK(p.key().find("reference") == std::string::npos);
  CHECK(model->named_parameters().contains("reference_embed.weight"));
  CHECK_THROWS_WITH(plain->forward_packed(torch::rand({1, 16, 6}), one, {}, {too_long}), Catch::Contains("without model.reference"));
  ModelConfig wrong = mc;
  wrong.reference = "nearests";
  CHECK_THROWS_WITH(wrong.validate(), Catch::Contains("model.reference must be none or nearest"));
  // The option travels with the model file's config.
  CHECK(ModelConfig::from_yaml_text(mc.to_yaml(), "test").reference == "nearest");
  CHECK(ModelConfig::from_yaml_text(plain_config.to_yaml(), "test").reference == "none");
}

TEST_CASE("model.reference: train.init from a plain model copies its weights, new rows keep theirs, the reverse is refused",
          "[reference][model][bad-input]") {
  TempDir dir;
  const ModelConfig mc = reference_config();
  ModelConfig plain_config = mc;
  plain_config.reference = "none";
  torch::manual_seed(5);
  MeshLM plain(plain_config);
  save_model(*plain, dir.path("plain.safetensors"));
  torch::manual_seed(6);
  MeshLM model(mc);
  std::map<std::string, torch::Tensor> kept;
  for (const auto& [name, t] : module_tensors(*model)) kept[name] = t.clone();
  load_all_weights(*model, dir.path("plain.safetensors"));

  const auto source = module_tensors(*plain);
  const std::string positions = "transformer.model.decoder.embed_positions.weight";
  REQUIRE(source.count(positions) == 1);
  for (const auto& [name, t] : module_tensors(*model)) {
    INFO(name);
    if (name == "reference_embed.weight") {
      CHECK(torch::equal(t, kept.at(name)));  // new: its initialisation
    } else if (name == positions) {
      const int64_t rows = source.at(name).size(0);
      CHECK(t.size(0) == rows + mc.reference_positions());
      CHECK(torch::equal(t.narrow(0, 0, rows), source.at(name)));
      CHECK(torch::equal(t.narrow(0, rows, t.size(0) - rows), kept.at(name).narrow(0, rows, t.size(0) - rows)));
    } else {
      CHECK(torch::equal(t, source.at(name)));
    }
  }

  // A reference model cannot start a plain one, and nothing is changed when refused.
  save_model(*model, dir.path("reference.safetensors"));
  const torch::Tensor plain_positions = module_tensors(*plain).at(positions).clone();
  CHECK_THROWS_WITH(load_all_weights(*plain, dir.path("reference.safetensors")),
                    Catch::Contains("train.init:") && Catch::Contains("model.reference nearest"));
  CHECK(torch::equal(module_tensors(*plain).at(positions), plain_positions));
}

TEST_CASE("model.reference: generation reproduces for a seed, whatever the batch and its references' lengths",
          "[reference][generation]") {
  TempDir dir;
  ModelConfig mc = reference_config();
  torch::manual_seed(1);
  {
    MeshLM model(mc);
    save_model(*model, dir.path("ref.safetensors"));
  }
  MeshGenerator generator(dir.path("ref.safetensors"));
  REQUIRE(generator.config().has_reference());
  const std::vector<Mesh> shapes = {test::cube(), test::icosphere(), stretched(test::icosphere(), 2, 0.4)};
  std::vector<PointCloud> inputs;
  std::vector<QuantizedMesh> references;
  for (std::size_t i = 0; i < shapes.size(); ++i) {
    inputs.push_back(encoder_points(sample_surface(normalize_to_unit_box(shapes[i]), 256, i), 64));
    references.push_back(clean(quantize(normalize_to_unit_box(shapes[(i + 1) % shapes.size()]), mc.bins)));
  }
  const std::vector<int> faces(inputs.size(), -1);
  SamplingOptions o;
  o.seed = 9;
  o.max_tokens = 30;
  const std::vector<MeshGenerationResult> all = generator.generate_batch(inputs, faces, o, references);
  const std::vector<MeshGenerationResult> again = generator.generate_batch(inputs, faces, o, references);
  for (std::size_t i = 0; i < inputs.size(); ++i) {
    INFO("input " << i);
    CHECK(all[i].generated.tokens == again[i].generated.tokens);
    SamplingOptions alone = o;
    alone.seed = o.seed + i;  // input i of a batch samples with seed + i
    const MeshGenerationResult one = generator.generate_batch({inputs[i]}, {-1}, alone, {references[i]}).front();
    CHECK(one.generated.tokens == all[i].generated.tokens);
  }
  // Another reference, another draw: the reference is read.
  const MeshGenerationResult other = generator.generate_batch({inputs[0]}, {-1}, o, {references[2]}).front();
  CHECK(other.generated.tokens != all[0].generated.tokens);
  CHECK_THROWS_WITH(generator.generate_batch(inputs, faces, o), Catch::Contains("--retrieval"));
}

TEST_CASE("model.reference: the loader's references are other training meshes or a corrupted copy, never held out",
          "[reference][loader]") {
  TempDir dir;
  test::prepare_data(dir, 8);
  const std::string train = dir.path("data/train.h5"), held = dir.path("data/eval.h5");
  const RetrievalOptions ro{128, 0, 1};
  LoaderConfig lc = reference_config().loader_settings();
  REQUIRE(lc.reference);
  lc.max_seq_ratio = 10;
  lc.augment = false;
  lc.reference_data = train;
  lc.reference_table = find_reference_neighbours(train, {held}, 2, ro);
  const DatasetReader data(train);
  const auto tokenizer = make_tokenizer(lc.tokenizer, lc.tokenizer_options);
  std::map<std::string, Mesh> meshes;
  for (long i = 0; i < data.size(); ++i) meshes[data.read(i).uid] = data.read(i).mesh;

  lc.reference_corrupt_share = 0;
  {
    Loader loader(train, lc);
    for (long i = 0; i < data.size(); ++i) {
      Sample s;
      REQUIRE(loader.make_sample(i, 0, &s));
      INFO(s.uid << " -> " << s.reference_uid);
      const auto& row = lc.reference_table.rows[static_cast<std::size_t>(i)];
      REQUIRE(row.uid == s.uid);
      CHECK(std::find(row.neighbours.begin(), row.neighbours.end(), s.reference_uid) != row.neighbours.end());
      CHECK(s.reference_uid != s.uid);
      CHECK_FALSE(s.reference_is_copy);
      CHECK(s.reference.tokens == tokens_of(meshes.at(s.reference_uid), *tokenizer, lc.tokenizer_options.bins).tokens);
    }
  }
  lc.reference_corrupt_share = 1;
  {
    Loader loader(train, lc);
    Sample s;
    REQUIRE(loader.make_sample(0, 0, &s));
    CHECK(s.reference_is_copy);
    CHECK(s.reference_uid == s.uid);
    CHECK_FALSE(s.reference.tokens.empty());
    CHECK(s.reference.tokens != s.encoded.tokens);  // faces dropped, vertices moved: something to edit
    Sample again;
    REQUIRE(loader.make_sample(0, 0, &again));
    CHECK(again.reference.tokens == s.reference.tokens);  // seeded by (seed, epoch, index)
  }
  // A copy with every change off stands in the target's frame: its tokens are the target's.
  {
    LoaderConfig unchanged = lc;
    unchanged.reference_corruption = {0, 0, 0, 0};
    Loader loader(train, unchanged);
    for (long i = 0; i < data.size(); ++i) {
      Sample s;
      REQUIRE(loader.make_sample(i, 0, &s));
      CHECK(s.reference_is_copy);
      CHECK(s.reference.tokens == s.encoded.tokens);
    }
    unchanged.reference_corruption.drop_faces = 0.1;
    Loader dropping(train, unchanged);
    Sample s;
    REQUIRE(dropping.make_sample(0, 0, &s));
    CHECK(s.reference.tokens != s.encoded.tokens);  // faces dropped (the sequence may grow: holes break strips)
  }
  // eval --reference self: the target itself, with no neighbours file.
  {
    LoaderConfig self = lc;
    self.reference_table = {};
    self.reference_corrupt_share = 0;
    self.reference_is_target = true;
    Loader loader(train, self.for_scoring());
    Sample s;
    REQUIRE(loader.make_sample(1, 0, &s));
    CHECK(s.reference_uid == s.uid);
    CHECK(s.reference.tokens == s.encoded.tokens);
  }
  // Validation's references: each held-out mesh's nearest training meshes.
  const ReferenceNeighbours for_eval = find_reference_neighbours(train, {held}, 1, ro, held);
  REQUIRE(static_cast<long>(for_eval.rows.size()) == DatasetReader(held).size());
  REQUIRE_FALSE(for_eval.rows.empty());
  for (const auto& row : for_eval.rows) CHECK(meshes.count(row.neighbours[0]) == 1);
  // A file that names a held-out mesh as a training mesh's reference is
  // refused: references come from the training split only.
  ReferenceNeighbours leaky = lc.reference_table;
  leaky.rows[0].neighbours[0] = for_eval.rows[0].uid;
  LoaderConfig bad = lc;
  bad.reference_table = leaky;
  CHECK_THROWS_WITH(Loader(train, bad), Catch::Contains(for_eval.rows[0].uid) && Catch::Contains("training split only"));
  bad.reference_table.rows.pop_back();
  bad.reference_table.rows[0] = lc.reference_table.rows[0];
  CHECK_THROWS_WITH(Loader(train, bad), Catch::Contains("no row in the neighbours file"));
}

TEST_CASE("model.reference: train, validate and eval with the retrieval's pick, random references, refusals",
          "[reference][trainer][eval]") {
  TempDir dir;
  test::prepare_data(dir, 8);
  const std::string train = dir.path("data/train.h5"), held = dir.path("data/eval.h5");
  const std::string config = test::write_config(dir);
  const std::vector<std::string> on = {"model.reference=nearest", "train.pack=true", "train.steps=4"};
  // No neighbours file yet: refused before the run folder exists, naming the command.
  CHECK_THROWS_WITH(run_training({config, dir.path("run"), false, on, true, 0}),
                    Catch::Contains("meshlm neighbours --data " + train));
  CHECK_FALSE(std::filesystem::exists(dir.path("run")));
  CHECK_THROWS_WITH(run_training({config, dir.path("run"), false, {"model.reference=nearest", "train.steps=4"}, true, 0}),
                    Catch::Contains("train.pack: true"));
  const RetrievalOptions ro{128, 0, 1};
  find_reference_neighbours(train, {held}, 2, ro).write(neighbours_path_for(train));
  CHECK_THROWS_WITH(run_training({config, dir.path("run"), false, on, true, 0}), Catch::Contains("--references " + train));
  find_reference_neighbours(train, {held}, 1, ro, held).write(neighbours_path_for(held));
  std::vector<std::string> probed = on;
  probed.insert(probed.end(), {"train.probe.data=" + held, "train.probe.shapes=1", "train.probe.samples=256", "train.probe.every=2"});
  const TrainSummary t = run_training({config, dir.path("run"), false, probed, true, 0}, run_probe);
  CHECK(t.steps == 4);
  CHECK(std::isfinite(t.best_val_loss));
  // The probe edits the retrieval's pick from the run's training split.
  const nlohmann::json probe = nlohmann::json::parse(slurp(dir.path("run/probe/step_4/summary.json")));
  CHECK(probe["reference"]["pick"] == "nearest");
  CHECK(std::filesystem::exists(dir.path("run/probe.jsonl")));
  // loader.reference_fit: stretch trains on the neighbours fitted to each mesh's cloud, from the files
  // beside each split; until they exist it is refused, naming the command that makes them.
  std::vector<std::string> fit_on = probed;
  fit_on.push_back("loader.reference_fit=stretch");
  CHECK_THROWS_WITH(run_training({config, dir.path("run-fit"), false, fit_on, true, 0}, run_probe),
                    Catch::Contains("meshlm neighbours --data " + train) && Catch::Contains("--retrieval-fit stretch"));
  {
    ShowOptions show;
    show.fit = "stretch";
    const RetrievalIndex index(train, ro);
    for (const std::string& split : {train, held})
      write_fitted_neighbours(ReferenceNeighbours::read(neighbours_path_for(split)), split, index, show,
                              fitted_references_path_for(split, "stretch"), 1)
          .write(fitted_neighbours_path_for(split, "stretch"));
  }
  const TrainSummary fit_run = run_training({config, dir.path("run-fit"), false, fit_on, true, 0}, run_probe);
  CHECK(fit_run.steps == 4);
  CHECK(std::isfinite(fit_run.best_val_loss));
  // Its probe shows the references fitted as training fits them.
  CHECK(nlohmann::json::parse(slurp(dir.path("run-fit/probe/step_4/summary.json")))["retrieval"]["fit"] == "stretch");
  CHECK_THROWS_WITH(run_training({config, dir.path("run-bad"), false, {"model.reference=nearest", "train.pack=true", "loader.reference_fit=squash"}, true, 0}),
                    Catch::Contains("loader.reference_fit must be none, stretch or stretch-snap"));

  EvalOptions o;
  o.checkpoint = dir.path("run");
  o.data = held;
  o.out = dir.path("eval");
  o.samples = 500;
  o.progress = false;
  o.sampling.max_tokens = 60;
  o.retrieval_points = 128;
  CHECK_THROWS_WITH(run_evaluation(o), Catch::Contains("--retrieval"));
  o.retrieval = train;
  const EvalSummary nearest = run_evaluation(o);
  REQUIRE(nearest.has_reference);
  CHECK(std::isfinite(nearest.perplexity));
  for (const auto& r : nearest.rows) {
    INFO(r.uid);
    CHECK(r.reference_uid == r.retrieved_uid);  // the held-out shape edits what retrieval picked
    CHECK(std::filesystem::exists(dir.path("eval/meshes/" + sample_file_stem(r.uid, &r - &nearest.rows[0]) + ".ref.obj")));
    if (r.decoded) CHECK(r.reference_floor > 0);
  }
  const nlohmann::json j = nlohmann::json::parse(slurp(dir.path("eval/summary.json")));
  CHECK(j["reference"]["pick"] == "nearest");
  CHECK_THAT(slurp(dir.path("eval/report.html")), Catch::Contains("data-mesh='ref0'"));
  CHECK_THAT(slurp(dir.path("eval/samples.csv")), Catch::Contains("reference_uid,reference_cd,reference_floor"));
  // --retrieval-fit stretch: the retrieval row and the reference are the same pick, stretched to each
  // shape's cloud; perplexity reads those stretched references from the report folder.
  o.retrieval_fit = "stretch";
  o.out = dir.path("eval-fit");
  const EvalSummary fitted = run_evaluation(o);
  CHECK(fitted.retrieval_fit == "stretch");
  CHECK(std::isfinite(fitted.perplexity));
  CHECK(DatasetReader(dir.path("eval-fit/references.h5")).size() == DatasetReader(held).size());
  REQUIRE(fitted.rows.size() == nearest.rows.size());
  for (std::size_t i = 0; i < fitted.rows.size(); ++i) {
    const SampleResult& r = fitted.rows[i];
    INFO(r.uid);
    CHECK(r.retrieved_uid == nearest.rows[i].retrieved_uid);
    CHECK(r.reference_uid == r.retrieved_uid);
    CHECK(r.retrieval_factors.allFinite());
    CHECK(r.reference_factors == r.retrieval_factors);
    if (r.decoded) CHECK(r.reference_floor > 0);
  }
  CHECK(nlohmann::json::parse(slurp(dir.path("eval-fit/summary.json")))["retrieval"]["fit"] == "stretch");
  CHECK_THAT(slurp(dir.path("eval-fit/samples.csv")), Catch::Contains(",retrieval_factors,reference_factors"));
  CHECK_THAT(slurp(dir.path("eval-fit/summary.md")), Catch::Contains("stretched per axis to the input cloud"));
  // stretch-snap: the same stretch, then vertices far from each cloud moved onto it.
  o.retrieval_fit = "stretch-snap";
  o.out = dir.path("eval-snap");
  const EvalSummary snapped = run_evaluation(o);
  CHECK(snapped.retrieval_fit == "stretch-snap");
  REQUIRE(snapped.rows.size() == fitted.rows.size());
  int moved = 0;
  for (std::size_t i = 0; i < snapped.rows.size(); ++i) {
    const SampleResult& r = snapped.rows[i];
    INFO(r.uid);
    CHECK(r.retrieved_uid == fitted.rows[i].retrieved_uid);
    CHECK(r.reference_uid == r.retrieved_uid);
    CHECK(r.retrieval_factors == fitted.rows[i].retrieval_factors);
    if (r.retrieval.cd != fitted.rows[i].retrieval.cd) ++moved;
  }
  CHECK(moved > 0);
  CHECK_THAT(slurp(dir.path("eval-snap/summary.md")), Catch::Contains("vertices far from the cloud moved onto it"));
  o.retrieval_fit = "squash";
  CHECK_THROWS_WITH(run_evaluation(o), Catch::Contains("--retrieval-fit must be none, stretch or stretch-snap"));
  o.retrieval_fit = "stretch";
  o.retrieval.clear();
  CHECK_THROWS_WITH(run_evaluation(o), Catch::Contains("--retrieval-fit stretch") && Catch::Contains("--retrieval TRAIN.h5"));
  o.retrieval = train;
  o.retrieval_fit = "none";
  o.reference = "random";
  o.out = dir.path("eval-random");
  const EvalSummary random = run_evaluation(o);
  CHECK(random.reference_pick == "random");
  for (const auto& r : random.rows) CHECK(r.reference_uid != r.uid);
  const std::string table = compare_evaluations({{"nearest", dir.path("eval")}, {"random", dir.path("eval-random")}});
  CHECK_THAT(table, Catch::Contains("| nearest | nearest | ") && Catch::Contains("| random | random | ") &&
                        Catch::Contains("generation to reference"));
  // self: the shape itself as its reference, for training shapes; a held-out shape is refused by uid.
  o.reference = "self";
  o.out = dir.path("eval-self");
  CHECK_THROWS_WITH(run_evaluation(o), Catch::Contains(DatasetReader(held).read(0).uid) && Catch::Contains("training shapes only"));
  CHECK_FALSE(std::filesystem::exists(dir.path("eval-self")));
  o.data = train;
  o.limit = 2;
  const EvalSummary self = run_evaluation(o);
  CHECK(self.reference_pick == "self");
  CHECK(std::isfinite(self.perplexity));
  for (const auto& r : self.rows) CHECK(r.reference_uid == r.uid);
  o.data = held;
  o.limit = 0;
  o.reference = "nearer";
  CHECK_THROWS_WITH(run_evaluation(o), Catch::Contains("--reference must be nearest, random or self"));

  // generate: the reference is the retrieved training mesh, named; without --retrieval, refused.
  const std::string mesh = dir.path("ref-input.obj");
  write_obj(mesh, DatasetReader(held).read(0).mesh);
  // With --retrieval-fit stretch the reference is the retrieved mesh stretched to the input, named with its factors.
  for (const std::string how : {"retrieval", "retrieval-fit", "none"}) {
    std::vector<std::string> args = {MESHLM_BINARY, "generate", "--checkpoint", dir.path("run"), "--mesh", mesh,
                                     "--max-tokens", "40", "--out", dir.path("g.obj")};
    if (how != "none") args.insert(args.end(), {"--retrieval", train});
    if (how == "retrieval-fit") args.insert(args.end(), {"--retrieval-fit", "stretch"});
    std::vector<ChildProcess> child{spawn_child(args, dir.path("generate.log"))};
    const int code = wait_any(&child).exit_code;
    const std::string log = slurp(dir.path("generate.log"));
    INFO(log);
    if (how == "retrieval") {
      CHECK(code == 0);
      CHECK_THAT(log, Catch::Contains("reference: training mesh '") && !Catch::Contains("stretched"));
    } else if (how == "retrieval-fit") {
      CHECK(code == 0);
      CHECK_THAT(log, Catch::Contains("reference: training mesh '") && Catch::Contains("', stretched by ") &&
                          Catch::Contains("(stretched), score"));
    } else {
      CHECK(code != 0);
      CHECK_THAT(log, Catch::Contains("--retrieval TRAIN.h5"));
    }
  }
}

// Whether the decoder can learn to read its reference at all: random token
// sequences whose reference is the sequence itself and whose point clouds
// say nothing, so that copying is the only way below chance. For each
// layout: the loss of the last 20 of 800 Adam steps against log(bins)
// (about 3.2 until step 500, then below 0.02).
TEST_CASE("model.reference: a decoder learns to copy a reference that is its target (each position layout)",
          "[reference][model][copy]") {
  struct Layout {
    bool aligned;
    int lead;
  };
  for (const Layout layout : {Layout{false, 0}, Layout{true, 0}, Layout{true, 1}}) {
    INFO("aligned " << layout.aligned << ", lead " << layout.lead);
    ModelConfig mc = reference_config();
    mc.decoder = DecoderConfig{2, 64, 4, 128, true, 0.0, 0.0};
    mc.reference_aligned = layout.aligned;
    mc.reference_lead = layout.lead;
    torch::manual_seed(7);
    MeshLM model(mc);
    model->train();
    torch::optim::Adam adam(model->parameters(), torch::optim::AdamOptions(1e-3));
    std::mt19937_64 rng(3);
    std::uniform_int_distribution<int> coordinate(0, mc.bins - 1);
    double last = 0;
    const int steps = 800;  // the copy forms at about step 550 in every layout (a phase change, as induction heads do)
    for (int step = 0; step < steps; ++step) {
      std::vector<Encoded> targets;
      for (int s = 0; s < 4; ++s) {
        Encoded e;
        for (int j = 0; j < 24; ++j) {
          e.tokens.push_back(coordinate(rng));
          e.roles.push_back(j % 3);
        }
        targets.push_back(e);
      }
      const LossOutput out = model->forward_packed(torch::zeros({4, 16, 6}), make_packed_tokens(targets), {}, targets);
      adam.zero_grad();
      out.loss.backward();
      adam.step();
      if (step >= steps - 20) last += out.loss.item<double>() / 20;
    }
    const double chance = std::log(static_cast<double>(mc.bins));
    UNSCOPED_INFO("loss " << last << " against chance " << chance);
    CHECK(last < 0.5 * chance);
  }
}
