#include "eval/evaluator.hpp"

#include <torch/torch.h>

#include <chrono>
#include <cmath>
#include <cstdio>
#include <filesystem>
#include <limits>
#include <optional>
#include <random>
#include <thread>

#include "core/atomic_file.hpp"
#include "core/checkpoint_folder.hpp"
#include "core/config_reader.hpp"
#include "core/error.hpp"
#include "core/machine_share.hpp"
#include "core/parallel_for.hpp"
#include "core/reference_pick.hpp"
#include "core/run_folder.hpp"
#include "data/dataset.hpp"
#include "data/io/load_quantized.hpp"
#include "data/io/mesh_io.hpp"
#include "data/mesh/mesh_connectivity.hpp"
#include "data/mesh/quantize.hpp"
#include "core/statistics.hpp"
#include "data/tokenizers/tokenizer.hpp"
#include "eval/report.hpp"
#include "eval/retrieval.hpp"
#include "eval/shown_mesh.hpp"
#include "model/candidates.hpp"
#include "model/mesh_generation.hpp"
#include "model/teacher_forcing.hpp"

namespace meshlm {

namespace fs = std::filesystem;

namespace {

// The ground truth as the model sees it: quantized to its bins, cleaned,
// back in the [-0.5, 0.5] frame; and its token count under the tokenizer.
struct GroundTruth {
  Mesh mesh;
  long tokens = 0;
  std::vector<int> token_ids;  // empty when not encodable
  std::string note;
};

GroundTruth ground_truth(const DatasetRecord& r, const Tokenizer& tokenizer, const ModelConfig& config) {
  GroundTruth gt;
  try {
    const QuantizedMesh q = quantize_and_clean(r.mesh, config.bins, r.uid);
    gt.mesh = dequantize(q);
    gt.token_ids = tokenizer.encode(q).tokens;
    gt.tokens = static_cast<long>(gt.token_ids.size());
    if (q.faces.rows() > config.max_faces)
      gt.note = std::to_string(q.faces.rows()) + " faces, more than the model's max_faces " + std::to_string(config.max_faces);
    else if (gt.tokens + 2 > config.max_mesh_tokens())
      gt.note = std::to_string(gt.tokens) + " tokens, more than the model's positions allow";
  } catch (const Error& e) {
    gt.mesh = r.mesh;  // metrics still compare against the stored mesh
    gt.tokens = 0;
    gt.note = std::string("not encodable: ") + e.what();
  }
  return gt;
}

// The mean of `value` over `rows` (non-finite values left out) with its
// bootstrap interval, stored under `name`.
template <typename F>
double mean_with_interval(EvalSummary* s, const char* name, const std::vector<SampleResult>& rows, F&& value,
                          const BootstrapOptions& bootstrap) {
  std::vector<double> values;
  values.reserve(rows.size());
  for (const auto& r : rows) values.push_back(value(r));
  const Interval ci = bootstrap_mean(values, bootstrap);
  s->intervals[name] = ci;
  return ci.mean;
}

void summarize(EvalSummary* s, const BootstrapOptions& b) {
  std::vector<SampleResult> decoded;
  for (const auto& r : s->rows) {
    if (r.decoded) decoded.push_back(r);
    if (r.status == "length_limit") ++s->length_limited;
    if (r.gt_note.rfind("not encodable", 0) == 0) ++s->not_encodable;
    if (r.decoded && !std::isfinite(r.metrics.ecd)) ++s->ecd_undefined;
    if (r.first_difference == -1) ++s->exact;
    if (r.first_difference == 0) ++s->first_token_wrong;
  }
  s->samples = static_cast<long>(s->rows.size());
  s->decoded = static_cast<long>(decoded.size());
  s->decode_failures = s->samples - s->decoded;
  using R = const SampleResult&;
  s->cd = mean_with_interval(s, "cd", decoded, [](R r) { return r.metrics.cd; }, b);
  s->ecd = mean_with_interval(s, "ecd", decoded, [](R r) { return r.metrics.ecd; }, b);
  s->nc = mean_with_interval(s, "nc", decoded, [](R r) { return r.metrics.nc; }, b);
  s->num_v = mean_with_interval(s, "num_v", decoded, [](R r) { return static_cast<double>(r.num_v); }, b);
  s->num_f = mean_with_interval(s, "num_f", decoded, [](R r) { return static_cast<double>(r.num_f); }, b);
  s->v_ratio = mean_with_interval(s, "v_ratio", decoded, [](R r) { return static_cast<double>(r.num_v) / r.gt_vertices; }, b);
  s->f_ratio = mean_with_interval(s, "f_ratio", decoded, [](R r) { return static_cast<double>(r.num_f) / r.gt_faces; }, b);
  s->s_ratio = mean_with_interval(s, "s_ratio", s->rows, [](R r) { return r.s_ratio; }, b);
  s->condition_accuracy =
      mean_with_interval(s, "condition_accuracy", s->rows, [](R r) { return r.condition_correct ? 1.0 : 0.0; }, b);
  s->cd_precision = mean_with_interval(s, "cd_precision", decoded, [](R r) { return r.metrics.cd_precision; }, b);
  s->cd_completeness = mean_with_interval(s, "cd_completeness", decoded, [](R r) { return r.metrics.cd_completeness; }, b);
  s->boundary_edges = mean_with_interval(s, "boundary_edges", decoded, [](R r) { return r.boundary_edges; }, b);
  s->near_misses = mean_with_interval(s, "near_misses", decoded, [](R r) { return r.near_misses; }, b);
  s->gt_boundary_edges = mean_with_interval(s, "gt_boundary_edges", s->rows, [](R r) { return r.gt_boundary_edges; }, b);
  s->gt_near_misses = mean_with_interval(s, "gt_near_misses", s->rows, [](R r) { return r.gt_near_misses; }, b);
  {
    std::vector<double> gen, gt;
    for (const auto& r : decoded) gen.push_back(static_cast<double>(r.num_v) / static_cast<double>(r.num_f));
    for (const auto& r : s->rows)
      if (r.gt_faces > 0) gt.push_back(static_cast<double>(r.gt_vertices) / static_cast<double>(r.gt_faces));
    if (!gen.empty()) s->median_v_per_f = median(gen);
    if (!gt.empty()) s->gt_median_v_per_f = median(gt);
  }
  if (s->has_reference) {
    s->reference_cd = mean_with_interval(s, "reference_cd", decoded, [](R r) { return r.reference_cd; }, b);
    s->reference_floor = mean_with_interval(s, "reference_floor", decoded, [](R r) { return r.reference_floor; }, b);
    s->reference_ratio =
        mean_with_interval(s, "reference_ratio", decoded, [](R r) { return r.reference_cd / r.reference_floor; }, b);
  }
  if (s->candidates > 1) s->oracle_cd = mean_with_interval(s, "oracle_cd", s->rows, [](R r) { return r.oracle_cd; }, b);
  s->floor_cd = mean_with_interval(s, "floor_cd", s->rows, [](R r) { return r.floor.cd; }, b);
  s->floor_ecd = mean_with_interval(s, "floor_ecd", s->rows, [](R r) { return r.floor.ecd; }, b);
  s->floor_nc = mean_with_interval(s, "floor_nc", s->rows, [](R r) { return r.floor.nc; }, b);
  if (s->has_retrieval) {
    s->retrieval_cd = mean_with_interval(s, "retrieval_cd", s->rows, [](R r) { return r.retrieval.cd; }, b);
    s->retrieval_ecd = mean_with_interval(s, "retrieval_ecd", s->rows, [](R r) { return r.retrieval.ecd; }, b);
    s->retrieval_cd_precision =
        mean_with_interval(s, "retrieval_cd_precision", s->rows, [](R r) { return r.retrieval.cd_precision; }, b);
    s->retrieval_cd_completeness =
        mean_with_interval(s, "retrieval_cd_completeness", s->rows, [](R r) { return r.retrieval.cd_completeness; }, b);
    s->retrieval_boundary_edges =
        mean_with_interval(s, "retrieval_boundary_edges", s->rows, [](R r) { return r.retrieval_boundary_edges; }, b);
    s->retrieval_near_misses =
        mean_with_interval(s, "retrieval_near_misses", s->rows, [](R r) { return r.retrieval_near_misses; }, b);
    std::vector<double> generated, retrieved;
    for (const auto& r : s->rows) {
      generated.push_back(r.decoded ? r.metrics.cd : kNaN);
      retrieved.push_back(r.retrieval.cd);
    }
    s->paired_retrieval = paired_difference(generated, retrieved, b);
    std::vector<double> hybrid;
    for (const auto& r : s->rows) hybrid.push_back(r.hybrid_cd);
    s->paired_hybrid = paired_difference(hybrid, retrieved, b);
    s->hybrid_cd = mean_with_interval(s, "hybrid_cd", s->rows, [](R r) { return r.hybrid_cd; }, b);
    s->hybrid_retrieved_share =
        mean_with_interval(s, "hybrid_retrieved_share", s->rows, [](R r) { return r.hybrid_retrieved ? 1.0 : 0.0; }, b);
    s->retrieval_nc = mean_with_interval(s, "retrieval_nc", s->rows, [](R r) { return r.retrieval.nc; }, b);
    s->retrieval_num_f = mean_with_interval(s, "retrieval_num_f", s->rows, [](R r) { return static_cast<double>(r.retrieved_faces); }, b);
    s->retrieval_f_ratio = mean_with_interval(
        s, "retrieval_f_ratio", s->rows, [](R r) { return static_cast<double>(r.retrieved_faces) / r.gt_faces; }, b);
    s->nearest_train_cd = mean_with_interval(s, "nearest_train_cd", decoded, [](R r) { return r.nearest_train_cd; }, b);
    s->nearest_train_floor =
        mean_with_interval(s, "nearest_train_floor", decoded, [](R r) { return r.nearest_train_floor; }, b);
  }
}

// Every generation against every evaluated ground truth.
void match_all_conditions(EvalSummary* s, const std::vector<Mesh>& truths, const std::vector<std::optional<Mesh>>& generated,
                          const EvalOptions& o) {
  const auto t0 = std::chrono::steady_clock::now();
  std::vector<const Mesh*> gens;
  for (const auto& g : generated) gens.push_back(g ? &*g : nullptr);
  ConditionOptions co;
  co.samples = o.condition_samples;
  co.seed = o.sampling.seed;
  const std::vector<ConditionMatch> matches = match_conditions(gens, truths, co);
  for (std::size_t i = 0; i < matches.size(); ++i) {
    SampleResult& r = s->rows[i];
    const ConditionMatch& m = matches[i];
    if (m.nearest < 0) continue;
    r.nearest_uid = s->rows[static_cast<std::size_t>(m.nearest)].uid;
    r.nearest_distance = m.nearest_distance;
    r.own_distance = m.own_distance;
    r.condition_correct = m.correct();
  }
  s->condition_seconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
}

}  // namespace

int training_points(const std::string& checkpoint, int fallback) {
  const auto run = RunFolder::containing(checkpoint);
  return run ? run->train_points() : fallback;
}

TrainingSampling training_sampling(const std::string& checkpoint) {
  TrainingSampling t;
  const auto run = RunFolder::containing(checkpoint);
  if (!run) {
    t.note = checkpoint + " is not in a run folder: sampling with prepare's defaults";
    return t;
  }
  const std::string data = run->train_data();
  if (data.empty() || !fs::exists(data)) {
    t.note = "the run's training data (" + data + ") is not here: sampling with prepare's defaults";
    return t;
  }
  t.sampling = DatasetReader(data).layout().sampling;
  t.from_dataset = data;
  return t;
}

void require_trained_decoder(const std::string& checkpoint) {
  if (const auto run = RunFolder::containing(checkpoint)) run->require_trained_decoder(checkpoint);
}

long first_difference(const std::vector<int>& generated, const std::vector<int>& truth) {
  if (truth.empty()) return -2;
  const std::size_t n = std::min(generated.size(), truth.size());
  for (std::size_t i = 0; i < n; ++i)
    if (generated[i] != truth[i]) return static_cast<long>(i);
  return generated.size() == truth.size() ? -1 : static_cast<long>(n);
}

namespace {

// The options with their defaults filled from the run, checked before
// anything is written.
EvalOptions resolve_options(const EvalOptions& options) {
  EvalOptions o = options;
  // Fewer or more points than in training change the encoder's prefix: the
  // condition the model learned is the one of its training point count.
  require_trained_decoder(o.checkpoint);
  if (o.points <= 0) o.points = training_points(o.checkpoint, kDefaultEncoderPoints);
  MESHLM_CHECK(!o.data.empty(), "eval: no eval dataset (--data)");
  if (!o.retrieval.empty()) DatasetReader check(o.retrieval);  // throws naming the file, before anything is written
  MESHLM_CHECK(o.samples > 0, "eval: --samples must be positive");
  MESHLM_CHECK(o.faces_scale > 0, "eval: --faces-scale must be positive");
  MESHLM_CHECK(o.batch > 0, "eval: --batch must be positive (got " << o.batch << ")");
  MESHLM_CHECK(o.sampling.candidates >= 1 && o.sampling.candidates <= kMaxCandidates,
               "eval: --candidates must lie in 1.." << kMaxCandidates << " (got " << o.sampling.candidates << ")");
  MESHLM_CHECK(!(o.sampling.greedy && o.sampling.candidates > 1),
               "eval: --candidates " << o.sampling.candidates << " with --greedy: greedy decoding draws the same mesh every time");
  MESHLM_CHECK(is_reference_pick(o.reference), "eval: --reference must be " << kReferencePicks << ", got '" << o.reference << "'");
  MESHLM_CHECK(is_retrieval_fit(o.retrieval_fit), "eval: --retrieval-fit must be " << kRetrievalFits << ", got '" << o.retrieval_fit << "'");
  MESHLM_CHECK(o.retrieval_fit == "none" || !o.retrieval.empty(),
               "eval: --retrieval-fit " << o.retrieval_fit << " fits the retrieved mesh: give the training split with --retrieval TRAIN.h5");
  MESHLM_CHECK(o.retrieval_fit_scale > 0, "eval: --retrieval-fit-scale must be positive (got " << o.retrieval_fit_scale << ")");
  return o;
}

ShowOptions show_options(const EvalOptions& o, const ModelConfig& config) {
  return meshlm::show_options(o.retrieval_fit, o.retrieval_fit_scale, config.bins, o.sampling.seed);
}

// The retrieval baseline for one record: the training mesh nearest its
// cloud, as the model would emit it (quantized, cleaned, fitted to the cloud
// with --retrieval-fit), against the target. `reference`, the mesh a
// reference model was shown, is reused where it is the same record: shown
// for the same cloud with the same options, it is the same mesh.
void add_retrieval(SampleResult* row, const DatasetRecord& record, const PointCloud& input, const Mesh& truth,
                   const RetrievalIndex& index, const ModelConfig& config, const EvalOptions& o, const MetricOptions& metric_options,
                   std::uint64_t score_seed, const std::string& mesh_path, const std::optional<ShownMesh>& reference) {
  const RetrievalMatch m = index.nearest_cloud(record.points);
  const ShownMesh shown =
      reference && reference->index == m.index ? *reference : shown_mesh(index, m.index, record.points, show_options(o, config));
  const Mesh& retrieved = shown.mesh;
  if (shown.fitted) row->retrieval_factors = shown.factors;
  row->has_retrieval = true;
  row->retrieved_uid = m.uid;
  row->retrieval_distance = m.distance;
  row->retrieved_faces = retrieved.faces.rows();
  row->retrieval = compare_meshes(retrieved, truth, metric_options);
  row->retrieval_boundary_edges = boundary_edge_share(retrieved.faces);
  row->retrieval_near_misses = near_miss_share(retrieved, config.bins);
  row->retrieval_score = candidate_score(retrieved, input, score_seed);
  write_obj(mesh_path, retrieved);
}

// model.reference: the training record shape `index` (uid `uid`, cloud
// `cloud`) edits, by EvalOptions::reference; never a record of its own uid.
long reference_record(const RetrievalIndex& index, const std::string& uid, const PointCloud& cloud, long i, const EvalOptions& o) {
  if (o.reference == "nearest") return index.nearest_cloud(cloud, uid).index;
  if (o.reference == "self") {
    for (long r = 0; r < index.size(); ++r)
      if (index.uid(r) == uid) return r;
    MESHLM_FAIL("eval: --reference self: '" << uid << "' is not in the training split " << o.retrieval
                                            << " (self shows each shape itself, so it evaluates training shapes only)");
  }
  std::mt19937_64 rng(o.sampling.seed + static_cast<std::uint64_t>(i) * 7919 + 1);
  for (int tries = 0; tries < 1000; ++tries) {
    const long pick = static_cast<long>(rng() % static_cast<std::uint64_t>(index.size()));
    if (index.uid(pick) != uid) return pick;
  }
  MESHLM_FAIL("eval: no training record other than '" << uid << "' to take as a reference");
}

// One record before its generation: the ground truth as the model sees it,
// its numbers and sampling floor, and the face count the model is asked for.
struct PendingSample {
  long index = 0;
  DatasetRecord record;
  GroundTruth gt;
  SampleResult row;
  int faces = -1;
  std::optional<ShownMesh> reference;  // model.reference: the training mesh it edits, as shown
};

PendingSample prepare_sample(long i, DatasetRecord record, const ModelConfig& config, const Tokenizer& tokenizer,
                             const EvalOptions& o, const MetricOptions& metric_options, EvalSummary* summary) {
  PendingSample p;
  p.index = i;
  p.gt = ground_truth(record, tokenizer, config);
  SampleResult& row = p.row;
  row.uid = record.uid;
  row.gt_vertices = p.gt.mesh.vertices.rows();
  row.gt_faces = p.gt.mesh.faces.rows();
  row.gt_tokens = p.gt.tokens;
  row.s_ratio = p.gt.tokens > 0 ? static_cast<double>(p.gt.tokens) / (9.0 * static_cast<double>(row.gt_faces)) : kNaN;
  row.gt_note = p.gt.note;
  const auto t_metric = std::chrono::steady_clock::now();
  row.floor = sampling_floor(p.gt.mesh, metric_options);
  summary->metric_seconds += std::chrono::duration<double>(std::chrono::steady_clock::now() - t_metric).count();
  const int faces = static_cast<int>(std::lround(o.faces_scale * static_cast<double>(row.gt_faces)));
  p.faces = config.face_count_condition ? faces : -1;
  p.record = std::move(record);
  return p;
}

// The rest once the generation is there: its metrics against the truth, the
// retrieval row, the files. `truth` and `generation` are kept for the
// condition matching over all samples.
SampleResult finish_sample(PendingSample& p, const CandidateSet& candidates, const PointCloud& input, const ModelConfig& config,
                           const EvalOptions& o, const MetricOptions& metric_options, const RetrievalIndex* retrieval,
                           double* metric_seconds, Mesh* truth, std::optional<Mesh>* generation) {
  SampleResult& row = p.row;
  const GroundTruth& gt = p.gt;
  const MeshGenerationResult& g = candidates.best();
  const std::uint64_t score_seed = o.sampling.seed + static_cast<std::uint64_t>(p.index);
  row.candidate_scores = candidates.scores;
  row.chosen_candidate = candidates.chosen >= 0 ? candidates.chosen : 0;
  *truth = gt.mesh;
  generation->reset();
  row.status = to_string(g.generated.status);
  row.generated_tokens = static_cast<long>(g.generated.tokens.size());
  row.first_difference = first_difference(g.generated.tokens, gt.token_ids);
  const std::string stem = sample_file_stem(p.record.uid, static_cast<std::size_t>(p.index));
  write_obj((fs::path(o.out) / "meshes" / (stem + ".gt.obj")).string(), gt.mesh);
  row.gt_boundary_edges = boundary_edge_share(gt.mesh.faces);
  row.gt_near_misses = near_miss_share(gt.mesh, config.bins);
  auto t_metric = std::chrono::steady_clock::now();
  if (p.reference) {
    row.reference_uid = p.reference->uid;
    if (p.reference->fitted) row.reference_factors = p.reference->factors;
    write_obj((fs::path(o.out) / "meshes" / (stem + ".ref.obj")).string(), p.reference->mesh);
  }
  if (retrieval) {
    add_retrieval(&row, p.record, input, gt.mesh, *retrieval, config, o, metric_options, score_seed,
                  (fs::path(o.out) / "meshes" / (stem + ".ret.obj")).string(), p.reference);
    *metric_seconds += std::chrono::duration<double>(std::chrono::steady_clock::now() - t_metric).count();
  }
  if (!g.mesh) {
    row.decode_error = g.decode_error;
  } else if (g.mesh->faces.rows() == 0) {
    row.decode_error = "decoded to a mesh with no faces";
  } else {
    const Mesh generated = dequantize(*g.mesh);
    row.decoded = true;
    row.num_v = generated.vertices.rows();
    row.num_f = generated.faces.rows();
    t_metric = std::chrono::steady_clock::now();
    row.metrics = compare_meshes(generated, gt.mesh, metric_options);
    row.boundary_edges = boundary_edge_share(generated.faces);
    row.near_misses = near_miss_share(generated, config.bins);
    *metric_seconds += std::chrono::duration<double>(std::chrono::steady_clock::now() - t_metric).count();
    if (retrieval) {
      const RetrievalMatch copy = retrieval->nearest_mesh(generated);
      row.nearest_train_uid = copy.uid;
      row.nearest_train_cd = copy.distance;
      row.nearest_train_floor = retrieval->copy_floor(copy.index);
    }
    if (p.reference && p.reference->fitted) {
      row.reference_cd = retrieval->surface_distance(generated, p.reference->mesh);
      row.reference_floor = retrieval->surface_distance(p.reference->mesh, p.reference->mesh);
    } else if (p.reference) {
      row.reference_cd = retrieval->mesh_distance(generated, p.reference->index);
      row.reference_floor = retrieval->copy_floor(p.reference->index);
    }
    *generation = generated;
    write_obj((fs::path(o.out) / "meshes" / (stem + ".gen.obj")).string(), generated);
  }
  if (candidates.candidates.size() > 1) {
    t_metric = std::chrono::steady_clock::now();
    for (std::size_t c = 0; c < candidates.candidates.size(); ++c) {
      if (!std::isfinite(candidates.scores[c])) continue;
      const double cd = static_cast<int>(c) == candidates.chosen
                            ? row.metrics.cd
                            : compare_meshes(dequantize(*candidates.candidates[c].mesh), gt.mesh, metric_options).cd;
      if (row.oracle_candidate < 0 || cd < row.oracle_cd) {
        row.oracle_cd = cd;
        row.oracle_candidate = static_cast<int>(c);
      }
    }
    *metric_seconds += std::chrono::duration<double>(std::chrono::steady_clock::now() - t_metric).count();
  }
  if (retrieval) {
    // The retrieved mesh is one more candidate: a generation is kept only
    // where it scores at least as well against the input cloud.
    const double generated_score = row.decoded ? row.candidate_scores[static_cast<std::size_t>(row.chosen_candidate)] : kNaN;
    row.hybrid_retrieved = !(generated_score <= row.retrieval_score);
    row.hybrid_cd = row.hybrid_retrieved ? row.retrieval.cd : row.metrics.cd;
  }
  return row;
}

// One line per sample, with the time left at the rate so far.
void print_sample(long i, long count, const SampleResult& row, double elapsed) {
  const double eta = elapsed / static_cast<double>(i + 1) * static_cast<double>(count - i - 1);
  std::printf("[%ld/%ld] %s: %s, %ld tokens, %s%s  ETA %.0f s\n", i + 1, count, row.uid.c_str(), row.status.c_str(),
              row.generated_tokens, row.decoded ? ("CD " + std::to_string(row.metrics.cd * 100) + "e-2").c_str() : "no mesh",
              row.decode_error.empty() ? "" : (" (" + row.decode_error + ")").c_str(), eta);
  std::fflush(stdout);
}

// Perplexity under teacher forcing on the whole split (not only --limit),
// with the generator's model (loaded once). `shown[i]`, where set, is the
// reference record i's generation was shown, reused rather than fitted again.
void add_perplexity(EvalSummary* summary, const MeshGenerator& generator, const EvalOptions& o, const RetrievalIndex* retrieval,
                    const std::vector<std::optional<ShownMesh>>& shown_before) {
  const ModelConfig& config = generator.config();
  MeshLM model(generator.model());
  LoaderConfig lc = config.loader_settings();
  lc.batch_size = 1;
  if (config.has_reference() && o.retrieval_fit != "none") {
    // The references as generation saw them, fitted to each shape's cloud:
    // written beside the report for the loader to read.
    const DatasetReader data(o.data);
    const ShowOptions show = show_options(o, config);
    // One at a time: HDF5 reads from one thread (a fit takes 0.1 s).
    std::vector<ShownMesh> shown;
    std::vector<std::string> uids;
    for (long i = 0; i < data.size(); ++i) {
      const DatasetRecord r = data.read(i);
      uids.push_back(r.uid);
      const auto before = static_cast<std::size_t>(i);
      shown.push_back(before < shown_before.size() && shown_before[before]
                          ? *shown_before[before]
                          : shown_mesh(*retrieval, reference_record(*retrieval, r.uid, r.points, i, o), r.points, show));
    }
    lc.reference_data = (fs::path(o.out) / "references.h5").string();
    std::vector<std::string> fitted_uids;
    for (std::size_t i = 0; i < shown.size(); ++i) {
      fitted_uids.push_back(fitted_uid(shown[i].uid, static_cast<long>(i)));
      lc.reference_table.rows.push_back({uids[i], {fitted_uids.back()}, {0.0}});
    }
    write_shown_meshes(lc.reference_data, shown, fitted_uids, DatasetReader(o.retrieval).layout());
  } else if (config.has_reference() && o.reference == "self") {
    lc.reference_is_target = true;
  } else if (config.has_reference()) {
    // Each shape's tokens after the reference its generation edited.
    const DatasetReader data(o.data);
    for (long i = 0; i < data.size(); ++i) {
      const DatasetRecord r = data.read(i);
      const long pick = reference_record(*retrieval, r.uid, r.points, i, o);
      lc.reference_table.rows.push_back({r.uid, {retrieval->uid(pick)}, {0.0}});
    }
    lc.reference_data = o.retrieval;
  }
  // Every sample the positions hold counts; the training-time ratio filter
  // (which uncompressed tokenizers raise above 1) does not apply here.
  lc.max_seq_ratio = std::numeric_limits<double>::infinity();
  lc.prefetch = 2;
  const TeacherForcedLoss tf = teacher_forced_loss(model, o.data, lc, o.perplexity_batches, o.points, o.sampling.bfloat16);
  summary->perplexity = std::exp(tf.mean_loss);
  summary->perplexity_tokens = tf.tokens;
}

}  // namespace

EvalSummary run_evaluation(const EvalOptions& options) {
  EvalOptions o = resolve_options(options);
  // Everything is written into a fresh folder beside --out and moved onto it
  // at the end: an earlier evaluation's files (meshes of shapes this one
  // does not have) never mix with this one's, and a failed run leaves the
  // earlier folder as it was.
  fs::path final_out = fs::absolute(o.out).lexically_normal();
  if (final_out.filename().empty()) final_out = final_out.parent_path();
  const fs::path work = temporary_path_for(final_out);
  {
    std::error_code stale;
    fs::remove_all(work, stale);  // a run that died before its move
  }
  o.out = work.string();
  const std::string model_file = resolve_model_file(o.checkpoint);
  const DatasetReader dataset(o.data);  // throws naming the file
  MESHLM_CHECK(o.points <= dataset.points_per_mesh(), "eval: --num-points " << o.points << " is more than the "
                                                          << dataset.points_per_mesh() << " points per mesh that "
                                                          << o.data << " stores");
  std::error_code ec;
  fs::create_directories(fs::path(o.out) / "meshes", ec);
  MESHLM_CHECK(!ec, o.out << ": cannot create the output folder: " << ec.message());
  // --threads 0: this run's share of the machine (core/machine_share.hpp), taken once.
  std::optional<MachineShare> share;
  if (o.threads <= 0) share.emplace(static_cast<int>(std::thread::hardware_concurrency()));
  torch::set_num_threads(o.threads > 0 ? o.threads : share->threads());

  MeshGenerator generator(model_file, o.model_config);
  const auto tokenizer = make_tokenizer(generator.config().tokenizer, generator.config().tokenizer_options());

  std::unique_ptr<RetrievalIndex> retrieval;
  if (!o.retrieval.empty()) {
    RetrievalOptions ro;
    ro.points = o.retrieval_points;
    ro.seed = o.sampling.seed;
    ro.threads = o.threads;
    retrieval = std::make_unique<RetrievalIndex>(o.retrieval, ro);
  }
  MESHLM_CHECK(!generator.config().has_reference() || retrieval,
               "eval: " << model_file << " edits a reference (model.reference: nearest): give the training split with --retrieval TRAIN.h5");
  EvalSummary summary;
  summary.has_reference = generator.config().has_reference();
  if (summary.has_reference) summary.reference_pick = o.reference;
  summary.has_retrieval = retrieval != nullptr;
  summary.retrieval_data = o.retrieval;
  summary.retrieval_fit = o.retrieval_fit;
  summary.tokenizer = generator.config().tokenizer;
  summary.checkpoint = model_file;
  summary.data = o.data;
  const long count = o.limit > 0 ? std::min(o.limit, dataset.size()) : dataset.size();
  std::vector<Mesh> truths(static_cast<std::size_t>(count));
  std::vector<std::optional<ShownMesh>> shown_references(static_cast<std::size_t>(count));  // reused by perplexity
  std::vector<std::optional<Mesh>> generations(static_cast<std::size_t>(count));
  const ModelConfig& config = generator.config();
  MetricOptions metric_options;
  metric_options.samples = o.samples;
  metric_options.seed = o.sampling.seed;
  const auto started = std::chrono::steady_clock::now();
  // Samples are generated o.batch at a time; sample i still samples with
  // seed + i, so the batch size changes speed, not what a sample draws.
  // o.batch is the decoder's rows: with N candidates, o.batch / N samples.
  const int candidate_count = o.sampling.candidates;
  summary.candidates = candidate_count;
  // As many batches at a time as threads: generate_candidates decodes them
  // at once, a thread each (model/candidates.hpp), each batch as before.
  const CandidateBatching batching = candidate_batching(o.batch, o.sampling);
  const long samples_at_once = batching.inputs_per_call;
  for (long first = 0; first < count; first += samples_at_once) {
    const long n = std::min<long>(samples_at_once, count - first);
    std::vector<PendingSample> pending;
    std::vector<PointCloud> inputs;
    std::vector<int> faces;
    std::vector<QuantizedMesh> references;
    for (long i = first; i < first + n; ++i) {
      pending.push_back(prepare_sample(i, dataset.read(i), config, *tokenizer, o, metric_options, &summary));
      PendingSample& p = pending.back();
      inputs.push_back(encoder_points(p.record.points, o.points));
      faces.push_back(p.faces);
      if (summary.has_reference) {
        p.reference = shown_mesh(*retrieval, reference_record(*retrieval, p.record.uid, p.record.points, i, o), p.record.points,
                                 show_options(o, config));
        MESHLM_CHECK(p.reference->quantized.faces.rows() > 0,
                     "eval: the reference of '" << p.record.uid << "', training mesh '" << p.reference->uid
                                                << "', has no face left after cleaning at " << config.bins << " bins");
        references.push_back(p.reference->quantized);
        shown_references[static_cast<std::size_t>(i)] = p.reference;
      }
    }
    SamplingOptions sampling = o.sampling;
    sampling.seed = o.sampling.seed + static_cast<std::uint64_t>(first);
    const auto t0 = std::chrono::steady_clock::now();
    const std::vector<CandidateSet> generated =
        generate_candidates(generator, inputs, faces, sampling, candidate_count,
                            batching.rows_per_batch, references);
    const double seconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
    summary.generation_seconds += seconds;
    // The samples' metrics are torch-free and independent: scored on every
    // thread (each writes only its own row, files and truth / generation).
    std::vector<double> metric_seconds(static_cast<std::size_t>(n), 0.0);
    std::vector<SampleResult> finished(static_cast<std::size_t>(n));
    parallel_for(static_cast<std::size_t>(n), torch::get_num_threads(), [&](std::size_t j) {
      const auto k = static_cast<std::size_t>(first) + j;
      PendingSample& p = pending[j];
      p.row.seconds = seconds / static_cast<double>(n);  // the batch's time, shared
      finished[j] = finish_sample(p, generated[j], inputs[j], config, o, metric_options, retrieval.get(), &metric_seconds[j],
                                  &truths[k], &generations[k]);
    });
    for (long j = 0; j < n; ++j) {
      const CandidateSet& set = generated[static_cast<std::size_t>(j)];
      summary.metric_seconds += metric_seconds[static_cast<std::size_t>(j)];
      summary.rows.push_back(std::move(finished[static_cast<std::size_t>(j)]));
      for (const MeshGenerationResult& c : set.candidates)
        summary.generated_tokens += static_cast<long>(c.generated.tokens.size());
      if (o.progress)
        print_sample(first + j, count, summary.rows.back(),
                     std::chrono::duration<double>(std::chrono::steady_clock::now() - started).count());
    }
  }
  add_perplexity(&summary, generator, o, retrieval.get(), shown_references);
  match_all_conditions(&summary, truths, generations, o);
  summarize(&summary, o.bootstrap);
  write_eval_report(summary, o);
  move_into_place(work, final_out);
  return summary;
}

}  // namespace meshlm
