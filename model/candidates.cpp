#include "model/candidates.hpp"

#include <ATen/Parallel.h>
#include <omp.h>

#include <algorithm>
#include <cmath>
#include <limits>

#include "core/error.hpp"
#include "core/parallel_for.hpp"
#include "data/mesh/chamfer.hpp"
#include "data/mesh/quantize.hpp"

namespace meshlm {

PointCloud cloud_in_mesh_frame(const PointCloud& encoder_input) {
  PointCloud out = encoder_input;
  out.leftCols<3>() *= 0.5f / kEncoderHalfExtent;
  return out;
}

double candidate_score(const Mesh& mesh, const PointCloud& encoder_input, std::uint64_t seed) {
  MESHLM_CHECK(mesh.faces.rows() > 0, "candidate_score: the mesh has no faces");
  MESHLM_CHECK(encoder_input.rows() > 0, "candidate_score: the input cloud is empty");
  const Points3 cloud = cloud_in_mesh_frame(encoder_input).leftCols<3>();
  const PointCloud surface = sample_surface(mesh, static_cast<int>(encoder_input.rows()), seed);
  return chamfer_distance(surface.leftCols<3>(), cloud);
}

int pick_candidate(const std::vector<double>& scores) {
  int best = -1;
  for (std::size_t i = 0; i < scores.size(); ++i)
    if (std::isfinite(scores[i]) && (best < 0 || scores[i] < scores[static_cast<std::size_t>(best)])) best = static_cast<int>(i);
  return best;
}

int batches_at_once(const SamplingOptions& options) {
  return std::max(1, options.parallel_batches > 0 ? options.parallel_batches : at::get_num_threads());
}

CandidateBatching candidate_batching(int rows, const SamplingOptions& options) {
  CandidateBatching b;
  b.inputs_per_batch = std::max<long>(1, rows / options.candidates);
  b.rows_per_batch = static_cast<int>(b.inputs_per_batch) * options.candidates;
  b.inputs_per_call = b.inputs_per_batch * batches_at_once(options);
  return b;
}

void decode_in_parallel(std::size_t batches, int at_once, const std::function<void(std::size_t)>& decode) {
  const int threads = at::get_num_threads();
  const int workers = static_cast<int>(std::min<std::size_t>(batches, static_cast<std::size_t>(std::max(1, at_once))));
  const int each = std::max(1, threads / workers);
  // One worker runs on the calling thread, whose count `each` then keeps.
  parallel_for(batches, workers, [&](std::size_t b) {
    // ATen sets a new thread's OpenMP threads to the process's count at its
    // first parallel call; after that, this thread's own share.
    at::internal::lazy_init_num_threads();
    omp_set_num_threads(each);
    decode(b);
  });
}

std::vector<CandidateSet> generate_candidates(MeshGenerator& generator, const std::vector<PointCloud>& inputs,
                                              const std::vector<int>& faces, const SamplingOptions& options, int count,
                                              int rows_per_batch, const std::vector<QuantizedMesh>& references) {
  MESHLM_CHECK(count >= 1 && count <= kMaxCandidates,
               "--candidates must lie in 1.." << kMaxCandidates << " (got " << count << ")");
  MESHLM_CHECK(rows_per_batch >= 1, "--batch must be positive (got " << rows_per_batch << ")");
  MESHLM_CHECK(!(options.greedy && count > 1),
               "--candidates " << count << " with --greedy: greedy decoding draws the same mesh every time");
  MESHLM_CHECK(inputs.size() == faces.size(), "generate_candidates: " << inputs.size() << " inputs, " << faces.size() << " face counts");
  MESHLM_CHECK(references.empty() || references.size() == inputs.size(),
               "generate_candidates: " << references.size() << " references for " << inputs.size() << " inputs");
  std::vector<CandidateSet> sets(inputs.size());
  // Row r of the whole job is candidate r % count of input r / count.
  const std::size_t rows = inputs.size() * static_cast<std::size_t>(count);
  const std::size_t batches = (rows + static_cast<std::size_t>(rows_per_batch) - 1) / static_cast<std::size_t>(rows_per_batch);
  std::vector<std::vector<MeshGenerationResult>> results(batches);
  auto decode = [&](std::size_t b) {
    const std::size_t first = b * static_cast<std::size_t>(rows_per_batch);
    const std::size_t n = std::min(rows - first, static_cast<std::size_t>(rows_per_batch));
    std::vector<PointCloud> batch;
    std::vector<int> batch_faces;
    std::vector<QuantizedMesh> batch_references;
    SamplingOptions sampling = options;
    sampling.row_seeds.clear();
    for (std::size_t r = first; r < first + n; ++r) {
      const std::size_t input = r / static_cast<std::size_t>(count);
      batch.push_back(inputs[input]);
      batch_faces.push_back(faces[input]);
      if (!references.empty()) batch_references.push_back(references[input]);
      sampling.row_seeds.push_back(candidate_seed(options.seed + input, static_cast<int>(r % static_cast<std::size_t>(count))));
    }
    results[b] = generator.generate_batch(batch, batch_faces, sampling, batch_references);
  };
  generator.pack_for(options);  // with every intra-op thread, before the decoding threads split them
  decode_in_parallel(batches, batches_at_once(options), decode);
  for (std::size_t b = 0; b < batches; ++b)
    for (std::size_t j = 0; j < results[b].size(); ++j)
      sets[(b * static_cast<std::size_t>(rows_per_batch) + j) / static_cast<std::size_t>(count)].candidates.push_back(
          std::move(results[b][j]));
  // Scoring is torch-free (surface sampling, k-d trees): a thread per core.
  parallel_for(sets.size(), at::get_num_threads(), [&](std::size_t i) {
    CandidateSet& s = sets[i];
    for (const MeshGenerationResult& c : s.candidates)
      s.scores.push_back(c.mesh && c.mesh->faces.rows() > 0 ? candidate_score(dequantize(*c.mesh), inputs[i], options.seed + i)
                                                            : std::numeric_limits<double>::quiet_NaN());
    s.chosen = pick_candidate(s.scores);
  });
  return sets;
}

}  // namespace meshlm
