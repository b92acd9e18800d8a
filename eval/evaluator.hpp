// Checkpoint evaluation: a generated mesh per eval sample, the paper's
// metrics against the ground truth, perplexity under teacher forcing, and a
// report folder (per-sample CSV, summary.json and .md, report.html).
#pragma once

#include <limits>
#include <map>
#include <string>
#include <vector>

#include "core/checkpoint_folder.hpp"  // resolve_model_file
#include "eval/bootstrap.hpp"
#include "eval/condition_accuracy.hpp"
#include "data/mesh/surface_sampling.hpp"
#include "eval/metrics.hpp"
#include "eval/stretch_fit.hpp"
#include "model/sampling.hpp"

namespace meshlm {

inline constexpr double kNaN = std::numeric_limits<double>::quiet_NaN();

// Generated tokens/s peak there for the tiny model (batch 32 is slower);
// docs/evaluation.md, bench/bench_generation.
inline constexpr int kDefaultEvalBatch = 16;

struct EvalOptions {
  std::string checkpoint;    // model .safetensors, a checkpoint folder, or a run folder (its latest checkpoint)
  std::string model_config;  // for weights without meshlm metadata (the official checkpoint)
  std::string data;          // prepared eval .h5
  std::string out = "eval-out";
  // A training .h5: the retrieval baseline beside the generations (the
  // training mesh whose cloud is nearest each evaluated cloud), and each
  // generation's nearest training mesh. "" : neither.
  std::string retrieval;
  int retrieval_points = 1024;  // per cloud / surface compared
  // "stretch": the retrieved mesh, and a model.reference model's reference,
  // stretched per axis toward the shape's input cloud (eval/stretch_fit.hpp),
  // by factors in [1 / (1 + scale), 1 + scale]; "stretch-snap": then its
  // vertices far from the cloud moved onto it (eval/snap_fit.hpp); "none":
  // as stored.
  std::string retrieval_fit = "none";
  double retrieval_fit_scale = StretchFitOptions{}.max_scale;
  // model.reference: which training mesh each shape edits
  // (core/reference_pick.hpp); "nearest" passes a training shape's own uid over.
  std::string reference = "nearest";
  long limit = 0;            // samples to generate (0: all)
  int samples = 10000;       // metric samples per mesh
  double faces_scale = 1.0;  // face-count condition: scale x ground-truth faces
  int points = 0;            // encoder points per sample; 0: the run's train.points (kDefaultEncoderPoints without a run folder)
  long perplexity_batches = 0;  // 0: the whole split
  int report_samples = 6;    // shown side by side in report.html
  int threads = 0;           // 0: all cores
  // Samples generated together (one decoder batch; finished ones leave it).
  int batch = kDefaultEvalBatch;
  int condition_samples = 2000;  // surface samples per mesh for condition accuracy
  BootstrapOptions bootstrap;    // confidence intervals of the means
  bool progress = true;
  SamplingOptions sampling;
};

// One eval sample: the ground truth's numbers, the generation's, and why a
// sample has no metrics when it has none.
struct SampleResult {
  std::string uid;
  long gt_vertices = 0, gt_faces = 0, gt_tokens = 0;
  double s_ratio = 0;          // gt_tokens / (9 gt_faces), NaN when not encodable
  std::string gt_note;         // why the ground truth cannot be encoded / generated whole
  std::string status;          // eos, length_limit, invalid_token
  long generated_tokens = 0;
  bool decoded = false;
  std::string decode_error;
  long num_v = 0, num_f = 0;
  MeshMetrics metrics, floor;  // generation vs truth, truth vs its resampling
  // Connectivity (data/mesh/mesh_connectivity.hpp) of the generation, the
  // truth and the retrieved mesh: boundary edges over edges, and vertices
  // within one bin of another over vertices. NaN where there is no mesh.
  double boundary_edges = kNaN, gt_boundary_edges = kNaN, retrieval_boundary_edges = kNaN;
  double near_misses = kNaN, gt_near_misses = kNaN, retrieval_near_misses = kNaN;
  double seconds = 0;          // generation time
  // Condition: the evaluated ground truth nearest to the generation (its own
  // target when the model followed the point cloud).
  std::string nearest_uid;
  double nearest_distance = 0, own_distance = 0;
  bool condition_correct = false;
  // Index of the first generated token that differs from the ground truth's
  // tokens; -1 when the generation is token for token the ground truth, -2
  // when the truth is not encodable. 0 means the very first token, which
  // only the point cloud can decide: a model that recalls the wrong
  // memorized sequence goes wrong there.
  long first_difference = -2;
  // With EvalOptions::retrieval: the training mesh retrieved for this cloud
  // and its metrics against the target; and the training mesh nearest to the
  // generation (a copy when that distance is near nearest_train_floor, what a
  // copy of that mesh scores at the same sampling).
  bool has_retrieval = false;
  std::string retrieved_uid;
  double retrieval_distance = 0;
  long retrieved_faces = 0;
  MeshMetrics retrieval;
  // With --retrieval-fit stretch: the factors the retrieved mesh and the
  // reference were stretched by (NaN: not fitted).
  Eigen::Vector3d retrieval_factors = Eigen::Vector3d::Constant(kNaN), reference_factors = Eigen::Vector3d::Constant(kNaN);
  std::string nearest_train_uid;
  double nearest_train_cd = kNaN;
  double nearest_train_floor = kNaN;
  // Candidates (SamplingOptions::candidates): each one's score against the
  // input cloud (NaN: no mesh), the one kept, and the oracle: the candidate
  // nearest the ground truth, an upper bound no user can reach (it needs the
  // truth), computed only when there are several.
  std::vector<double> candidate_scores;
  int chosen_candidate = 0;
  double oracle_cd = kNaN;
  int oracle_candidate = -1;
  // With retrieval: the retrieved mesh scored against the input cloud as one
  // more candidate; the hybrid keeps whichever of it and the chosen
  // generation scores lower (never by the truth).
  double retrieval_score = kNaN;
  bool hybrid_retrieved = false;
  double hybrid_cd = kNaN;
  // model.reference: the training mesh the generation edited, the
  // generation's distance to it (nearest_mesh's sampling) and what a copy of
  // it scores there: a generation near reference_floor copied.
  std::string reference_uid;
  double reference_cd = kNaN, reference_floor = kNaN;
};


struct EvalSummary {
  long samples = 0, decoded = 0, decode_failures = 0, length_limited = 0, not_encodable = 0;
  double cd = 0, cd_precision = 0, cd_completeness = 0, ecd = 0, nc = 0, num_v = 0, num_f = 0, v_ratio = 0, f_ratio = 0, s_ratio = 0, perplexity = 0;
  double floor_cd = 0, floor_ecd = 0, floor_nc = 0;
  // Means of SampleResult's connectivity shares (generations over decoded rows).
  double boundary_edges = 0, near_misses = 0, gt_boundary_edges = 0, gt_near_misses = 0;
  // The retrieval row (has_retrieval): the retrieved training meshes against
  // the targets; nearest_train_cd: generations against their nearest training
  // mesh, nearest_train_floor: what copies of those meshes would score.
  bool has_retrieval = false;
  double retrieval_cd = 0, retrieval_cd_precision = 0, retrieval_cd_completeness = 0, retrieval_ecd = 0, retrieval_nc = 0, retrieval_f_ratio = 0, retrieval_num_f = 0;
  double retrieval_boundary_edges = 0, retrieval_near_misses = 0;
  double nearest_train_cd = 0, nearest_train_floor = 0;
  // Per shape, generation against retrieval (CD; a shape without a
  // generation is no win): the question a user asks of every shape.
  PairedDifference paired_retrieval;
  std::string retrieval_data;
  std::string retrieval_fit = "none";  // EvalOptions::retrieval_fit
  // The hybrid row (generation or retrieved mesh, by the input cloud) and its
  // per-shape comparison with retrieval; the share of shapes it took the
  // retrieved mesh for.
  double hybrid_cd = kNaN, hybrid_retrieved_share = kNaN;
  PairedDifference paired_hybrid;
  int candidates = 1;
  double oracle_cd = kNaN;  // candidates > 1: mean of the oracle's CD (upper bound)
  // model.reference: how references were picked, the means of reference_cd
  // and reference_floor, and of their per-shape ratio (1: a copy).
  bool has_reference = false;
  std::string reference_pick;
  double reference_cd = kNaN, reference_floor = kNaN, reference_ratio = kNaN;
  // Medians over decoded generations (and over all ground truths).
  double median_v_per_f = kNaN, gt_median_v_per_f = kNaN;
  // Share of samples whose generation is nearer its own target than any other
  // evaluated ground truth (a failed generation counts as not following).
  double condition_accuracy = 0;
  long exact = 0;               // generations equal to their ground truth's tokens
  long first_token_wrong = 0;   // first_difference == 0
  double condition_seconds = 0, generation_seconds = 0, metric_seconds = 0;
  long generated_tokens = 0;  // over all samples: generated_tokens / generation_seconds is the throughput
  long perplexity_tokens = 0, ecd_undefined = 0;
  // 95% bootstrap intervals over samples of every mean above, by its
  // summary.json name (cd, ecd, nc, ..., condition_accuracy, floor_cd, ...).
  std::map<std::string, Interval> intervals;
  std::string tokenizer, checkpoint, data;
  std::vector<SampleResult> rows;
};

// SampleResult::first_difference of a generation against its ground truth's
// tokens (empty truth: not encodable).
long first_difference(const std::vector<int>& generated, const std::vector<int>& truth);

EvalSummary run_evaluation(const EvalOptions& options);

// The point count the run behind `checkpoint` trained with (its run folder's
// config.yaml), or `fallback` when the checkpoint is not in a run folder.
int training_points(const std::string& checkpoint, int fallback);

// How the run behind `checkpoint` sampled its training clouds (its dataset's
// attributes), so that a mesh file is sampled the same way; prepare's
// defaults, with a note saying why, when the run or its data is not here.
struct TrainingSampling {
  SurfaceSampling sampling;
  std::string from_dataset;  // the dataset it was read from ("" for the defaults)
  std::string note;
};
TrainingSampling training_sampling(const std::string& checkpoint);

// Throws when `checkpoint` is in a run that trained only its encoder
// (train.objective occupancy): generating from it would score noise.
void require_trained_decoder(const std::string& checkpoint);

}  // namespace meshlm
