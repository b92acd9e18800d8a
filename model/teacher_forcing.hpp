// Loader samples as model tensors, and the teacher-forced loss over a split:
// what training's validation and the evaluator's perplexity both compute.
#pragma once

#include <torch/torch.h>

#include <string>
#include <vector>

#include "data/loader.hpp"
#include "model/mesh_lm.hpp"

namespace meshlm {

struct SampleBatch {
  torch::Tensor points;  // (B, P, 6), the first `points` of each cloud
  TokenBatch tokens;     // padded rows, unless packed
  PackedTokens packed;   // end to end, when packed
  std::vector<int> faces;
  std::vector<Encoded> references;  // with model.reference, one per sample
};

// `references`: carry each sample's reference (model.reference).
SampleBatch to_sample_batch(const std::vector<Sample>& samples, int points, bool packed = false, bool references = false);

// The batch's loss as the model takes it: packed rows (with references for
// model.reference) or padded ones.
LossOutput sample_batch_loss(MeshLM& model, const SampleBatch& batch, bool packed, const torch::Tensor& face_ids);

struct TeacherForcedLoss {
  double mean_loss = 0;  // per predicted token (NaN when there were none)
  long tokens = 0;
  long samples = 0;
};

// Mean token cross entropy over up to `max_batches` (0: all) batches of
// `data`, without augmentation or shuffling, in eval mode.
TeacherForcedLoss teacher_forced_loss(MeshLM& model, const std::string& data, LoaderConfig loader, long max_batches,
                                      int points, bool bfloat16);

}  // namespace meshlm
