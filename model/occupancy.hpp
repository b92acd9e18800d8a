// Encoder pretraining as Michelangelo's ShapeVAE: the point encoder's latents
// through the KL bottleneck and the geometry decoder predict whether query
// points lie inside the shape. The loss, and the scores (IoU) that training's
// validation and `meshlm eval-occupancy` report.
#pragma once

#include <torch/torch.h>

#include <string>
#include <vector>

#include "data/loader.hpp"
#include "model/mesh_lm.hpp"

namespace meshlm {

struct OccupancyBatch {
  torch::Tensor points;   // (B, P, 6), the first `points` of each cloud
  torch::Tensor queries;  // (B, Q, 3), the encoder's frame
  torch::Tensor labels;   // (B, Q) float32, 1 inside
  int uniform = 0;        // the first `uniform` queries of a row are the volume ones, the rest near the surface
};

OccupancyBatch to_occupancy_batch(const std::vector<Sample>& samples, int points);

struct OccupancyWeights {
  double near = 0.1;   // Michelangelo's near_weight
  double kl = 1e-3;    // shapevae-256's kl_weight
};

struct OccupancyLoss {
  torch::Tensor loss;  // BCE(volume) + near * BCE(near) + kl * KL (per latent element, mean over shapes)
  torch::Tensor logits;  // (B, Q)
  double far_bce = 0, near_bce = 0, kl = 0;
  long queries = 0;
};

// `sample_posterior`: training draws the latents from the posterior; scoring
// uses its mean (what MeshAnything feeds the decoder).
OccupancyLoss occupancy_loss(ShapePerceiver& shape, const OccupancyBatch& batch, const OccupancyWeights& weights,
                             bool sample_posterior);

// Logits (B, Q) of queries for clouds (B, P, 6), from the posterior mean.
torch::Tensor occupancy_logits(ShapePerceiver& shape, const torch::Tensor& points, const torch::Tensor& queries);

struct OccupancyScores {
  double loss = 0;         // mean over shapes
  double iou = 0;          // mean per-shape IoU of all queries (logit > 0 vs label)
  double iou_volume = 0;   // of the uniform queries alone
  double accuracy = 0;     // share of queries labelled right
  long shapes = 0;
  std::vector<std::string> uids;
  std::vector<double> per_shape_iou, per_shape_iou_volume;
};

// Scores over up to `max_batches` (0: all) batches of `data`, in eval mode,
// without augmentation.
OccupancyScores score_occupancy(MeshLM& model, const std::string& data, LoaderConfig loader, long max_batches, int points,
                                const OccupancyWeights& weights);

// Intersection over union of two 0/1 label rows (1 when both are empty).
double occupancy_iou(const torch::Tensor& predicted, const torch::Tensor& labels);

}  // namespace meshlm
