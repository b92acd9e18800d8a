// Several samples per input cloud, and the one whose surface lies nearest
// the input kept: at inference the cloud is known, the ground truth is not,
// so the pick may use the cloud and nothing else.
#pragma once

#include <cstddef>
#include <cstdint>
#include <functional>
#include <vector>

#include "data/mesh/mesh.hpp"
#include "data/mesh/point_cloud.hpp"
#include "model/mesh_generation.hpp"
#include "model/sampling.hpp"

namespace meshlm {

// Candidate c of an input that samples with seed s draws with s + c * stride:
// candidate 0 is what a single sample draws, and no candidate of one input
// meets another input's seeds below 2^24 inputs. The stride stays within 32
// bits because LibTorch's CPU generator keeps only a seed's low 32 bits
// (seeds 2^32 apart drew the same tokens), hence at most kMaxCandidates.
inline constexpr std::uint64_t kCandidateSeedStride = std::uint64_t{1} << 24;
inline constexpr int kMaxCandidates = 256;
inline std::uint64_t candidate_seed(std::uint64_t input_seed, int candidate) {
  return input_seed + static_cast<std::uint64_t>(candidate) * kCandidateSeedStride;
}

// The encoder's input (encoder_points: normalized to a half-extent of
// kEncoderHalfExtent) brought back to the frame of the model's meshes and of stored
// clouds, the unit box (a half-extent of 0.5).
PointCloud cloud_in_mesh_frame(const PointCloud& encoder_input);

// Two-way Chamfer (unsquared, both directions summed) between surface
// samples of `mesh` (in the [-0.5, 0.5] frame the model emits) and the input
// cloud as the encoder saw it (brought back by cloud_in_mesh_frame). As many samples as the cloud has
// points, seeded: the same mesh and cloud always score the same.
double candidate_score(const Mesh& mesh, const PointCloud& encoder_input, std::uint64_t seed = 0);

// The candidate with the lowest finite score (the first of equal ones); -1
// when none has one.
int pick_candidate(const std::vector<double>& scores);

struct CandidateSet {
  std::vector<MeshGenerationResult> candidates;
  std::vector<double> scores;  // candidate_score; NaN where a candidate gave no mesh with faces
  int chosen = -1;             // pick_candidate(scores); -1: no candidate gave a mesh
  // The chosen candidate, or candidate 0 when none gave a mesh (its failure
  // is then the one reported).
  const MeshGenerationResult& best() const { return candidates[chosen >= 0 ? static_cast<std::size_t>(chosen) : 0]; }
};

// decode(b) for b in [0, batches), on `at_once` threads at once
// (batches_at_once), each with an equal share of the intra-op
// threads: a decode step at batch 16 keeps a second thread busy only
// briefly (tiny model: 2609 tokens/s on one thread, 2666 on two), so two
// threads each decoding batches of their own nearly double the rows per
// second. Each b runs once whatever the schedule; the first error is
// rethrown after every thread has stopped.
void decode_in_parallel(std::size_t batches, int at_once, const std::function<void(std::size_t)>& decode);
// How many batches run at once under `options`: parallel_batches, 0 one per
// intra-op thread (callers hand generate_candidates that many batches' inputs per call).
int batches_at_once(const SamplingOptions& options);
// A caller's batching of `rows` decoder rows at options.candidates rows per
// input: inputs per batch (at least one), the rows that makes, and the
// inputs to hand generate_candidates per call (a batch per thread).
struct CandidateBatching {
  long inputs_per_batch = 1;
  int rows_per_batch = 1;
  long inputs_per_call = 1;
};
CandidateBatching candidate_batching(int rows, const SamplingOptions& options);

// `count` candidates for each input (encoder inputs, as generate_batch takes
// them), decoded `rows_per_batch` rows at a time. Input i's candidates draw
// with candidate_seed(options.seed + i, c), so with count 1 the result is
// generate_batch's, and neither the batch size nor the other inputs change
// what a candidate draws. Greedy decoding with count > 1 is refused: its
// candidates would all be the same. `references`: one per input, for a
// model.reference model (every candidate of an input edits the same one).
std::vector<CandidateSet> generate_candidates(MeshGenerator& generator, const std::vector<PointCloud>& encoder_inputs,
                                              const std::vector<int>& faces, const SamplingOptions& options, int count,
                                              int rows_per_batch, const std::vector<QuantizedMesh>& references = {});

}  // namespace meshlm
