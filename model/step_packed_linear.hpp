// Training with weights packed once per optimizer step (issue 39, part 3).
// ATen's float32 linear calls BLAS, which packs the weights again at every
// product: the forward one (x W^T) and the input's gradient (dy W). While a
// StepPackedWeights lives, run_linear (model/packed_linear.hpp) does both
// on copies of W packed into oneDNN's brgemm layout, kept until the
// weight's version counter moves (every in-place change: an optimizer
// step, a load), so each weight is packed once per step however many
// micro-batches use it. The weights' gradient (dy^T x) holds no weights to
// pack; it runs on oneDNN's brgemm too (brgemm_mm), not on OpenBLAS. Only float32 under autograd without autocast, and only
// where packed_linear_available(); elsewhere nothing changes.
#pragma once

#include <torch/torch.h>

namespace meshlm {

class StepPackedWeights {
 public:
  // enabled = false changes nothing (ATen throughout, today's path).
  explicit StepPackedWeights(bool enabled);
  // The last scope to end drops every packed copy.
  ~StepPackedWeights();
  StepPackedWeights(const StepPackedWeights&) = delete;
  StepPackedWeights& operator=(const StepPackedWeights&) = delete;

  // Whether some scope is open and this CPU has the kernel.
  static bool active();
  // Packings done so far (tests: once per weight per step).
  static long packings();

 private:
  bool enabled_;
};

// x W^T + b with autograd, through the step's packed copies of `weight`.
torch::Tensor step_packed_linear(const torch::Tensor& x, const torch::Tensor& weight, const torch::Tensor& bias);

}  // namespace meshlm
