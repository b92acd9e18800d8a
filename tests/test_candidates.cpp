// Candidates (issue 38, part 4): N samples per input, the one nearest the
// input cloud kept; reproducible for a seed whatever the batch; one
// candidate is today's single sample; the hybrid with the retrieved mesh.
#include <catch2/catch.hpp>

#include <cmath>
#include <filesystem>
#include <memory>
#include <nlohmann/json.hpp>

#include "core/checkpoint_folder.hpp"
#include "core/child_process.hpp"
#include "data/dataset.hpp"
#include "data/mesh/point_cloud.hpp"
#include "data/mesh/quantize.hpp"
#include "eval/evaluator.hpp"
#include "model/candidates.hpp"
#include "tests/sphere_assets.hpp"
#include "tests/temp_dir.hpp"
#include "tests/tiny_run.hpp"
#include "trainer/trainer.hpp"

using namespace meshlm;
using test::TempDir;
using test::slurp;

namespace {

Mesh box(double sx, double sy, double sz) {
  Mesh m;
  m.vertices.resize(8, 3);
  for (int i = 0; i < 8; ++i) m.vertices.row(i) << (i & 1 ? sx : -sx), (i & 2 ? sy : -sy), (i & 4 ? sz : -sz);
  m.faces.resize(12, 3);
  m.faces << 0, 2, 1, 1, 2, 3, 4, 5, 6, 5, 7, 6, 0, 1, 4, 1, 5, 4, 2, 6, 3, 3, 6, 7, 0, 4, 2, 2, 4, 6, 1, 3, 5, 3, 7, 5;
  return m;
}

// The candidate tokens of every input, in order.
std::vector<std::vector<int>> tokens_of(const std::vector<CandidateSet>& sets) {
  std::vector<std::vector<int>> out;
  for (const auto& s : sets)
    for (const auto& c : s.candidates) out.push_back(c.generated.tokens);
  return out;
}

// A trained tiny run's generator and the encoder inputs of its first three
// training shapes, without a face-count condition.
struct TrainedGenerator {
  TempDir dir;
  std::unique_ptr<MeshGenerator> generator;
  std::vector<PointCloud> inputs;
  std::vector<int> faces;
  TrainedGenerator() {
    test::trained_tiny_run(dir);
    generator = std::make_unique<MeshGenerator>(resolve_model_file(dir.path("run")));
    const DatasetReader data(dir.path("data/train.h5"));
    for (long i = 0; i < 3; ++i) inputs.push_back(encoder_points(data.read(i).points, 128));
    faces.assign(inputs.size(), -1);
  }
};

}  // namespace

TEST_CASE("candidate score: the pick follows the input cloud, not the ground truth", "[generation][candidates]") {
  // The cloud is a flat slab; the "ground truth" a cube. Scored against the
  // cloud, the slab-shaped candidate wins although the cube equals the truth.
  const Mesh slab = box(0.5, 0.5, 0.1), cube = box(0.5, 0.5, 0.5);
  const PointCloud cloud = encoder_points(sample_surface(slab, 2048, 4), 1024);
  const std::vector<double> scores = {candidate_score(cube, cloud), candidate_score(slab, cloud)};
  INFO("cube " << scores[0] << ", slab " << scores[1]);
  CHECK(scores[1] < 0.06);  // the slab lies on the cloud: the spacing of 1024 samples on its area
  CHECK(scores[0] > 3 * scores[1]);
  CHECK(pick_candidate(scores) == 1);
  CHECK(pick_candidate({std::nan(""), 0.3, 0.2, 0.2}) == 2);  // the first of equal ones, NaN never
  CHECK(pick_candidate({std::nan(""), std::nan("")}) == -1);
  // Reproducible: the same mesh and cloud score the same.
  CHECK(candidate_score(slab, cloud) == scores[1]);
  // The cloud is brought to the mesh frame: a slab twice as large scores worse.
  CHECK(candidate_score(box(1.0, 1.0, 0.2), cloud) > 3 * scores[1]);
  CHECK(candidate_seed(7, 0) == 7);
  CHECK(candidate_seed(7, 2) == 7 + 2 * kCandidateSeedStride);
}

TEST_CASE("candidates: one is today's sample, the batch does not change a draw, greedy refused", "[generation][candidates]") {
  const TrainedGenerator trained;
  MeshGenerator& generator = *trained.generator;
  const std::vector<PointCloud>& inputs = trained.inputs;
  const std::vector<int>& faces = trained.faces;
  SamplingOptions o;
  o.seed = 5;
  o.max_tokens = 60;
  const std::vector<MeshGenerationResult> today = generator.generate_batch(inputs, faces, o);
  const std::vector<CandidateSet> one = generate_candidates(generator, inputs, faces, o, 1, 16);
  for (std::size_t i = 0; i < inputs.size(); ++i) {
    INFO("input " << i);
    REQUIRE(one[i].candidates.size() == 1);
    CHECK(one[i].candidates[0].generated.tokens == today[i].generated.tokens);
  }
  const std::vector<CandidateSet> wide = generate_candidates(generator, inputs, faces, o, 4, 12);
  const std::vector<CandidateSet> narrow = generate_candidates(generator, inputs, faces, o, 4, 5);
  CHECK(tokens_of(wide) == tokens_of(narrow));
  bool differ = false;
  for (std::size_t i = 0; i < inputs.size(); ++i) {
    INFO("input " << i);
    CHECK(wide[i].candidates[0].generated.tokens == today[i].generated.tokens);  // candidate 0 draws with seed + i
    CHECK(wide[i].chosen == pick_candidate(wide[i].scores));
    CHECK(wide[i].chosen == narrow[i].chosen);
    for (std::size_t c = 0; c < 4; ++c) {
      CHECK(std::isfinite(wide[i].scores[c]) == (wide[i].candidates[c].mesh && wide[i].candidates[c].mesh->faces.rows() > 0));
      if (std::isfinite(wide[i].scores[c])) CHECK(wide[i].scores[c] == narrow[i].scores[c]);
      differ |= wide[i].candidates[c].generated.tokens != wide[i].candidates[0].generated.tokens;
    }
  }
  CHECK(differ);  // the candidates are draws of their own, not copies
  o.greedy = true;
  CHECK_THROWS_WITH(generate_candidates(generator, inputs, faces, o, 2, 8), Catch::Contains("--greedy"));
  CHECK_NOTHROW(generate_candidates(generator, inputs, faces, o, 1, 8));
  o.greedy = false;
  CHECK_THROWS_WITH(generate_candidates(generator, inputs, faces, o, kMaxCandidates + 1, 8), Catch::Contains("1..256"));
}

TEST_CASE("candidates: a caller's batching of decoder rows into inputs, and inputs per call", "[generation][candidates]") {
  SamplingOptions o;
  o.parallel_batches = 2;
  o.candidates = 4;
  CandidateBatching b = candidate_batching(16, o);
  CHECK(b.inputs_per_batch == 4);
  CHECK(b.rows_per_batch == 16);
  CHECK(b.inputs_per_call == 8);
  o.candidates = 16;
  b = candidate_batching(4, o);  // fewer rows than candidates: one input, all its candidates
  CHECK(b.inputs_per_batch == 1);
  CHECK(b.rows_per_batch == 16);
  CHECK(b.inputs_per_call == 2);
  o.candidates = 3;
  b = candidate_batching(16, o);  // whole inputs only
  CHECK(b.inputs_per_batch == 5);
  CHECK(b.rows_per_batch == 15);
}

TEST_CASE("candidates: batches decoded on two threads at once draw what one thread draws", "[generation][candidates][threads]") {
  const TrainedGenerator trained;
  MeshGenerator& generator = *trained.generator;
  const std::vector<PointCloud>& inputs = trained.inputs;
  const std::vector<int>& faces = trained.faces;
  const int threads = at::get_num_threads();
  torch::set_num_threads(2);
  for (const bool packed : {true, false}) {
    INFO("packed weights " << packed);
    SamplingOptions o;
    o.seed = 9;
    o.max_tokens = 60;
    o.packed_weights = packed;
    o.parallel_batches = 1;
    const std::vector<CandidateSet> one = generate_candidates(generator, inputs, faces, o, 4, 3);  // 4 batches
    o.parallel_batches = 2;
    const std::vector<CandidateSet> two = generate_candidates(generator, inputs, faces, o, 4, 3);
    CHECK(tokens_of(two) == tokens_of(one));
    for (std::size_t i = 0; i < inputs.size(); ++i) {
      CHECK(two[i].chosen == one[i].chosen);
      for (std::size_t c = 0; c < 4; ++c)
        if (std::isfinite(one[i].scores[c])) CHECK(two[i].scores[c] == one[i].scores[c]);
    }
    CHECK(at::get_num_threads() == 2);  // the workers' own counts stay theirs
  }
  torch::set_num_threads(threads);
}

TEST_CASE("eval --candidates with --retrieval: scores, the pick, the oracle and the hybrid row", "[eval][candidates]") {
  TempDir dir;
  test::trained_tiny_run(dir);
  EvalOptions o;
  o.checkpoint = dir.path("run");
  o.data = dir.path("data/eval.h5");
  o.out = dir.path("eval");
  o.samples = 500;
  o.progress = false;
  o.sampling.max_tokens = 60;
  o.retrieval = dir.path("data/train.h5");
  o.retrieval_points = 128;
  o.sampling.candidates = 3;
  o.batch = 4;  // one sample's candidates per decoder batch
  const EvalSummary s = run_evaluation(o);
  CHECK(s.candidates == 3);
  for (const auto& r : s.rows) {
    INFO(r.uid);
    REQUIRE(r.candidate_scores.size() == 3);
    CHECK(r.chosen_candidate == std::max(0, pick_candidate(r.candidate_scores)));
    CHECK(std::isfinite(r.retrieval_score));
    if (r.decoded) {
      CHECK(r.oracle_cd <= r.metrics.cd);
      CHECK(r.hybrid_retrieved == (r.retrieval_score < r.candidate_scores[static_cast<std::size_t>(r.chosen_candidate)]));
    } else {
      CHECK(r.hybrid_retrieved);
    }
    CHECK(r.hybrid_cd == (r.hybrid_retrieved ? r.retrieval.cd : r.metrics.cd));
  }
  const nlohmann::json j = nlohmann::json::parse(slurp(dir.path("eval/summary.json")));
  CHECK(j["candidates"]["count"].get<int>() == 3);
  CHECK(j["candidates"]["per_sample"].size() == s.rows.size());
  CHECK(j["candidates"]["per_sample"][0]["scores"].size() == 3);
  CHECK(j["retrieval"]["hybrid"].contains("paired"));
  const std::string md = slurp(dir.path("eval/summary.md"));
  CHECK_THAT(md, Catch::Contains("| oracle of 3 candidates (picked by the ground truth: an upper bound) |"));
  CHECK_THAT(md, Catch::Contains("| hybrid (generation or retrieved mesh, by the input cloud) |"));
  // With one candidate, the same samples draw what they drew before candidates existed.
  EvalOptions single = o;
  single.sampling.candidates = 1;
  single.out = dir.path("eval1");
  const EvalSummary s1 = run_evaluation(single);
  for (std::size_t i = 0; i < s1.rows.size(); ++i) {
    CHECK(s1.rows[i].candidate_scores.size() == 1);
    CHECK(std::isnan(s1.rows[i].oracle_cd));
  }
  // generate --candidates with --retrieval names the retrieved training mesh.
  std::vector<ChildProcess> child{spawn_child({MESHLM_BINARY, "generate", "--checkpoint", dir.path("run"), "--mesh",
                                               dir.path("assets/s0.obj"), "--max-tokens", "40", "--candidates", "2",
                                               "--retrieval", dir.path("data/train.h5"), "--out", dir.path("g.obj")},
                                              dir.path("generate.log"))};
  wait_any(&child);
  const std::string log = slurp(dir.path("generate.log"));
  INFO(log);
  CHECK_THAT(log, Catch::Contains("candidate 1: generated "));
  CHECK_THAT(log, Catch::Contains("retrieved training mesh 's"));
  CHECK(std::filesystem::exists(dir.path("g.obj")));  // the retrieved mesh at worst: a hybrid always has a mesh
}
