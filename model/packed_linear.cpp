#include "model/packed_linear.hpp"

#include <map>
#include <mutex>
#include <thread>
#include <utility>

#include <ATen/autocast_mode.h>
#include <oneapi/dnnl/dnnl.hpp>

#include "core/cpu_features.hpp"
#include "core/error.hpp"
#include "model/onednn_engine.hpp"
#include "model/step_packed_linear.hpp"
#include "model/tile_product.hpp"

namespace meshlm {

namespace {

using dnnl::memory;
using tag = memory::format_tag;
using dt = memory::data_type;

// Packed layouts are read by oneDNN's brgemm kernels only, so on AVX2-only
// CPUs every layer keeps torch::linear. The layout is chosen at this row
// count: a decode step's batch.
constexpr int64_t kLayoutRows = 16;

}  // namespace

struct PackedLinear::Impl {
  int64_t in = 0, out = 0;
  torch::ScalarType type = torch::kFloat32;  // of the packed weights and of the kernel's input
  torch::Tensor weight, bias;  // the layer's, for the fallback and the bias
  memory::desc packed_desc;
  memory packed;  // W^T (in, out) in the kernel's layout
  memory bias_memory;
  struct Kernel {
    bool packed = false;
    dnnl::matmul matmul;
    std::string impl;
  };
  mutable std::mutex mutex;
  // By thread and row count: oneDNN's library scratchpad lets a primitive
  // run only in the thread that made it, and generation decodes batches on
  // several threads at once (model/candidates.cpp).
  mutable std::map<std::pair<std::thread::id, int64_t>, Kernel> kernels;
  // Training's packed rows vary from step to step: past this many row
  // counts the kernels are made again as needed (oneDNN caches their code).
  static constexpr std::size_t kMaxKernels = 64;

  void reorder() {
    // W^T (in, out) row-major first: oneDNN's reorder from W's own layout
    // (W^T column-major) measured 2.4 s for opt-125m's decoder.
    const torch::Tensor transposed = weight.t().contiguous();
    memory plain({{in, out}, dt::f32, tag::ab}, onednn_cpu_engine(), transposed.data_ptr<float>());
    dnnl::stream stream(onednn_cpu_engine());
    dnnl::reorder(plain, packed).execute(stream, plain, packed);
    stream.wait();
  }

  dt kernel_type() const { return type == torch::kBFloat16 ? dt::bf16 : dt::f32; }

  dnnl::matmul::primitive_desc describe(int64_t rows, const memory::desc& weights) const {
    const memory::desc src({rows, in}, kernel_type(), tag::ab), dst({rows, out}, dt::f32, tag::ab);
    const dnnl::matmul::desc d = bias.defined() ? dnnl::matmul::desc(src, weights, memory::desc({1, out}, dt::f32, tag::ab), dst)
                                                : dnnl::matmul::desc(src, weights, dst);
    return dnnl::matmul::primitive_desc(d, onednn_cpu_engine());
  }

  // A copy (handles): another thread may clear the map while this one runs it.
  Kernel kernel_for(int64_t rows) const {
    const std::pair<std::thread::id, int64_t> key(std::this_thread::get_id(), rows);
    std::lock_guard<std::mutex> lock(mutex);
    auto it = kernels.find(key);
    if (it != kernels.end()) return it->second;
    if (kernels.size() >= kMaxKernels) kernels.clear();
    Kernel k;
    if (packed_desc) {
      try {
        const dnnl::matmul::primitive_desc pd = describe(rows, packed_desc);
        k.impl = pd.impl_info_str();
        k.packed = is_brgemm(k.impl);
        if (k.packed) k.matmul = dnnl::matmul(pd);
      } catch (const dnnl::error&) {
        k.packed = false;  // no kernel reads this layout at this row count
      }
    }
    if (!k.packed) k.impl.clear();
    return kernels.emplace(key, std::move(k)).first->second;
  }
};

PackedLinear::PackedLinear(const torch::Tensor& weight, const torch::Tensor& bias, torch::ScalarType type)
    : impl_(std::make_unique<Impl>()) {
  MESHLM_CHECK(weight.dim() == 2 && weight.scalar_type() == torch::kFloat32, "PackedLinear: float32 (out, in) weights, got "
                                                                                << weight.sizes() << " " << weight.scalar_type());
  MESHLM_CHECK(type == torch::kFloat32 || type == torch::kBFloat16,
               "PackedLinear: weights packed as float32 or bfloat16, not " << type);
  Impl& m = *impl_;
  m.type = type;
  m.out = weight.size(0);
  m.in = weight.size(1);
  // The fallback and the bias read the layer's own tensors (no copy of the
  // weights, a transposed view too): nothing may change them while they
  // are packed, unless repack() follows.
  m.weight = weight.detach();
  if (bias.defined()) m.bias = bias.detach().contiguous();
  try {
    const dnnl::matmul::primitive_desc pd = m.describe(kLayoutRows, memory::desc({m.in, m.out}, m.kernel_type(), tag::any));
    if (!is_brgemm(pd.impl_info_str())) return;  // torch::linear throughout
    m.packed_desc = pd.weights_desc();
    m.packed = memory(m.packed_desc, onednn_cpu_engine());
    m.reorder();
    if (m.bias.defined()) m.bias_memory = memory({{1, m.out}, dt::f32, tag::ab}, onednn_cpu_engine(), m.bias.data_ptr<float>());
  } catch (const dnnl::error&) {
    m.packed_desc = memory::desc();  // oneDNN has no matmul here: torch::linear throughout
  }
}

PackedLinear::~PackedLinear() = default;

torch::Tensor PackedLinear::forward(const torch::Tensor& x) const {
  const Impl& m = *impl_;
  MESHLM_CHECK(x.size(-1) == m.in, "PackedLinear: input of " << x.size(-1) << " features, the layer takes " << m.in);
  const bool bf16 = m.type == torch::kBFloat16;
  const int64_t rows = x.numel() / m.in;
  const Impl::Kernel k = x.scalar_type() == torch::kFloat32 ? m.kernel_for(rows) : Impl::Kernel{};
  if (!k.packed) {
    if (!bf16) return torch::linear(x, m.weight, m.bias);
    const auto b16 = [](const torch::Tensor& t) { return t.defined() ? t.to(torch::kBFloat16) : t; };
    return torch::linear(b16(x), b16(m.weight), b16(m.bias)).to(torch::kFloat32);
  }
  const torch::Tensor src = bf16 ? x.to(torch::kBFloat16).contiguous() : x.contiguous();
  std::vector<int64_t> shape = x.sizes().vec();
  shape.back() = m.out;
  torch::Tensor dst = torch::empty(shape, x.options());
  memory src_memory({{rows, m.in}, m.kernel_type(), tag::ab}, onednn_cpu_engine(), src.data_ptr());
  memory dst_memory({{rows, m.out}, dt::f32, tag::ab}, onednn_cpu_engine(), dst.data_ptr<float>());
  std::unordered_map<int, memory> args = {{DNNL_ARG_SRC, src_memory}, {DNNL_ARG_WEIGHTS, m.packed}, {DNNL_ARG_DST, dst_memory}};
  if (m.bias.defined()) args.emplace(DNNL_ARG_BIAS, m.bias_memory);
  dnnl::stream stream(onednn_cpu_engine());
  k.matmul.execute(stream, args);
  stream.wait();
  return dst;
}

std::string PackedLinear::kernel(int64_t rows) const { return impl_->kernel_for(rows).impl; }

torch::ScalarType PackedLinear::type() const { return impl_->type; }

void PackedLinear::repack() {
  if (impl_->packed_desc) impl_->reorder();
}

std::shared_ptr<const PackedLinear> pack_linear(const torch::nn::Linear& layer, torch::ScalarType type) {
  const bool available = type == torch::kBFloat16 ? packed_bfloat16_available() : packed_linear_available();
  if (!available || layer->weight.scalar_type() != torch::kFloat32) return nullptr;
  return std::make_shared<const PackedLinear>(layer->weight, layer->bias, type);
}

torch::Tensor run_linear(const torch::nn::Linear& layer, const std::shared_ptr<const PackedLinear>& packed,
                         const torch::Tensor& x) {
  if (at::autocast::is_cpu_enabled() || x.scalar_type() != torch::kFloat32) return layer.ptr()->forward(x);
  if (!torch::GradMode::is_enabled()) return packed ? packed->forward(x) : layer.ptr()->forward(x);
  if (StepPackedWeights::active() && layer->weight.scalar_type() == torch::kFloat32)
    return step_packed_linear(x, layer->weight, layer->bias);
  return layer.ptr()->forward(x);
}

torch::Tensor rows_linear(const torch::nn::Linear& layer, const torch::Tensor& x,
                          const std::shared_ptr<const PackedLinear>& packed) {
  if (packed || torch::GradMode::is_enabled()) return run_linear(layer, packed, x);
  if (at::autocast::is_cpu_enabled() || x.scalar_type() != torch::kFloat32 ||
      layer->weight.scalar_type() != torch::kFloat32 || !packed_linear_available())
    return layer.ptr()->forward(x);
  std::vector<int64_t> shape = x.sizes().vec();
  shape.back() = layer->weight.size(0);
  torch::Tensor y = brgemm_mm(x.reshape({-1, x.size(-1)}).contiguous(), layer->weight.t());
  if (layer->bias.defined()) y.add_(layer->bias);
  return y.view(shape);
}

torch::Tensor brgemm_mm(const torch::Tensor& a, const torch::Tensor& b) {
  MESHLM_CHECK(a.dim() == 2 && b.dim() == 2 && a.size(1) == b.size(0),
               "brgemm_mm: (M, K) times (K, N), got " << a.sizes() << " and " << b.sizes());
  if (a.scalar_type() != torch::kFloat32 || b.scalar_type() != torch::kFloat32) return torch::mm(a, b);
  const int64_t m = a.size(0), k = a.size(1), n = b.size(1);
  torch::Tensor dst = torch::empty({m, n}, a.options());
  // oneDNN reads a view's strides; the primitive is kept per thread and shape.
  if (brgemm_tile_product({a.data_ptr<float>(), a.stride(0), a.stride(1)}, {b.data_ptr<float>(), b.stride(0), b.stride(1)},
                          dst.data_ptr<float>(), n, m, k, n, false))
    return dst;
  return torch::mm(a, b);
}

bool packed_linear_available() {
  static const bool available = [] {
    const PackedLinear probe(torch::zeros({64, 64}), torch::Tensor());
    return !probe.kernel(kLayoutRows).empty();
  }();
  return available;
}

bool packed_bfloat16_available() {
  // oneDNN may also offer bfloat16 brgemm by emulation on plain AVX-512,
  // slower than float32: only the CPU's own units count.
  static const bool available = [] {
    if (!cpu_features().native_bf16()) return false;
    const PackedLinear probe(torch::zeros({64, 64}), torch::Tensor(), torch::kBFloat16);
    return !probe.kernel(kLayoutRows).empty();
  }();
  return available;
}

}  // namespace meshlm
