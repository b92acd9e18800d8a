// y = x W^T + b with W reordered once into the layout oneDNN's matmul
// kernel reads (issue 39, part 3). ATen's float32 linear calls BLAS, which
// packs W again at every call: at batch 16 that packing is most of an
// opt-125m decode step (docs/evaluation.md). A PackedLinear holds a packed
// copy of W: it does not follow later changes of the layer's weights, so it
// lives while they stay fixed (one generation, or a loaded model's life;
// PackedWeightsScope in model/opt_decoder.hpp), not across optimizer steps.
#pragma once

#include <memory>
#include <string>

#include <torch/torch.h>

namespace meshlm {

class PackedLinear {
 public:
  // Float32 weights (out, in), packed here as `type` (float32, or bfloat16
  // for CPUs with bfloat16 units: half the bytes, twice the products a
  // cycle), and bias (out) or undefined.
  PackedLinear(const torch::Tensor& weight, const torch::Tensor& bias, torch::ScalarType type = torch::kFloat32);
  ~PackedLinear();
  PackedLinear(const PackedLinear&) = delete;
  PackedLinear& operator=(const PackedLinear&) = delete;

  // x (..., in), float32, no autograd; the result float32. Bfloat16 weights
  // take x rounded to bfloat16 and sum in float32. Rows of a count whose
  // kernel would not read the packed layout (oneDNN's gemm or reference
  // code) go through torch::linear (in bfloat16 for bfloat16 weights), as
  // does every call on a CPU without such a kernel.
  torch::Tensor forward(const torch::Tensor& x) const;
  torch::ScalarType type() const;
  // The oneDNN implementation chosen for `rows` rows ("" when torch::linear is used).
  std::string kernel(int64_t rows) const;
  // The weights changed in place: reorder them into the packed copy again,
  // keeping the layout and the kernels (training: once per optimizer step).
  void repack();

 private:
  struct Impl;
  std::unique_ptr<Impl> impl_;
};

// A snapshot of `layer` packed as `type` (nullptr when packing would not
// help here, or no kernel reads bfloat16 weights on this CPU).
std::shared_ptr<const PackedLinear> pack_linear(const torch::nn::Linear& layer, torch::ScalarType type = torch::kFloat32);
// pack_linear when `on`, else nullptr: a module's set_packed(false) drops its copies.
inline std::shared_ptr<const PackedLinear> pack_linear_if(bool on, const torch::nn::Linear& layer, torch::ScalarType type) {
  return on ? pack_linear(layer, type) : nullptr;
}

// `layer`'s product in float32 without autocast: through `packed` when it
// is set and nothing records gradients, through the step's packed weights
// under autograd while a StepPackedWeights is open
// (model/step_packed_linear.hpp); else, and in any other case, `layer` itself.
torch::Tensor run_linear(const torch::nn::Linear& layer, const std::shared_ptr<const PackedLinear>& packed,
                         const torch::Tensor& x);

// `layer` for an encoder's many rows (a cloud's points or latents, once per
// cloud): without autograd, float32, through `packed` when it is set
// (bfloat16 weights: PackedEncoderScope), else on oneDNN's brgemm against
// the layer's own weights (nothing to pack for float32: its rows dwarf the
// weights) where that kernel runs, not on BLAS's AVX2 kernel; under
// autograd, run_linear.
torch::Tensor rows_linear(const torch::nn::Linear& layer, const torch::Tensor& x,
                          const std::shared_ptr<const PackedLinear>& packed = nullptr);

// a (M, K) times b (K, N), float32, either possibly transposed views, for
// products of two activations (a weight's gradient, dy^T x): on oneDNN's
// brgemm where it runs (model/tile_product.hpp), else torch::mm.
torch::Tensor brgemm_mm(const torch::Tensor& a, const torch::Tensor& b);

// Whether this build and CPU have a kernel that reads packed weights
// (oneDNN's brgemm matmul: AVX-512 or AMX) at a decode step's shape.
bool packed_linear_available();
// The same for bfloat16 weights, on the CPU's own bfloat16 units
// (AVX512_BF16 or AMX; CpuFeatures::native_bf16).
bool packed_bfloat16_available();

}  // namespace meshlm
