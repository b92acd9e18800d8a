// train.ema_decay: an exponential moving average of the trained weights.
// The average is what a checkpoint gives evaluation (model.safetensors, so
// eval, generate, the probe and model.encoder.init read it), and what
// validation scores; the live weights, which training continues from, are
// kept beside it (training.safetensors). Motivation: pretraining's held-out
// IoU swung by up to 0.15 between checkpoints a few hundred steps apart.
#pragma once

#include <torch/torch.h>

#include <vector>

namespace meshlm {

class WeightAverage {
 public:
  // `params` are the optimized tensors (shared with the model); the average
  // starts at their current values.
  WeightAverage(std::vector<torch::Tensor> params, double decay);

  // After optimizer step `step` (counted from 1): average = d average +
  // (1 - d) weights with d = min(decay, (1 + step) / (10 + step)), so that
  // the first steps' weights, far from the later ones, fade quickly.
  void update(long step);
  // The average restarts at the current weights (a checkpoint without one).
  void reset();
  // Exchanges the live weights and the average in place.
  void swap();

  static double decay_at(double decay, long step);

 private:
  std::vector<torch::Tensor> params_, average_;
  double decay_;
};

// The average in the model's tensors for a scope (validation, saving), the
// live weights back at its end, also when it ends by an exception.
class AveragedWeights {
 public:
  explicit AveragedWeights(WeightAverage* average) : average_(average) {
    if (average_) average_->swap();
  }
  ~AveragedWeights() {
    if (average_) average_->swap();
  }
  AveragedWeights(const AveragedWeights&) = delete;
  AveragedWeights& operator=(const AveragedWeights&) = delete;

 private:
  WeightAverage* average_;
};

}  // namespace meshlm
