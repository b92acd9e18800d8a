#include "model/step_packed_linear.hpp"

#include <atomic>
#include <mutex>
#include <unordered_map>

#include "core/error.hpp"
#include "model/packed_linear.hpp"

namespace meshlm {

namespace {

// A weight's packed copies, kept for the run and reordered again in place
// when the weight changes (the layout and kernels stay).
struct StepPacks : torch::CustomClassHolder {
  std::shared_ptr<PackedLinear> product;     // W^T: x W^T + b
  std::shared_ptr<PackedLinear> input_grad;  // W: dy W
  int64_t version = -1;                      // the weight's version they hold
};

struct Entry {
  c10::weak_intrusive_ptr<c10::TensorImpl> weight{c10::intrusive_ptr<c10::TensorImpl>()};
  c10::intrusive_ptr<StepPacks> packs;
};

struct Cache {
  std::mutex mutex;
  std::atomic<int> scopes{0};
  std::atomic<long> packings{0};
  std::unordered_map<const c10::TensorImpl*, Entry> entries;  // by the weight tensor
};

Cache& cache() {
  static Cache c;
  return c;
}

c10::intrusive_ptr<StepPacks> packs_for(const torch::Tensor& weight, const torch::Tensor& bias) {
  Cache& c = cache();
  std::lock_guard<std::mutex> lock(c.mutex);
  Entry& e = c.entries[weight.unsafeGetTensorImpl()];
  // A weight freed and another allocated at its address is a new weight.
  if (e.packs && !e.weight.expired()) {
    if (e.packs->version != weight._version()) {
      e.packs->product->repack();
      e.packs->input_grad->repack();
      e.packs->version = weight._version();
      ++c.packings;
    }
    return e.packs;
  }
  torch::NoGradGuard no_grad;
  auto packs = c10::make_intrusive<StepPacks>();
  const torch::Tensor w = weight.detach();
  packs->product = std::make_shared<PackedLinear>(w, bias.defined() ? bias.detach() : torch::Tensor());
  // dy W is dy (W^T)^T: W^T as a view, which PackedLinear reorders from W's own rows.
  packs->input_grad = std::make_shared<PackedLinear>(w.t(), torch::Tensor());
  packs->version = weight._version();
  e.weight = c10::weak_intrusive_ptr<c10::TensorImpl>(weight.getIntrusivePtr());
  e.packs = packs;
  ++c.packings;
  return packs;
}

class StepPackedLinearFunction : public torch::autograd::Function<StepPackedLinearFunction> {
 public:
  static torch::Tensor forward(torch::autograd::AutogradContext* ctx, const torch::Tensor& x, const torch::Tensor& weight,
                               const c10::optional<torch::Tensor>& bias, const c10::intrusive_ptr<StepPacks>& packs) {
    ctx->save_for_backward({x});
    ctx->saved_data["packs"] = c10::IValue::make_capsule(packs);
    ctx->saved_data["bias"] = bias.has_value();
    ctx->saved_data["version"] = weight._version();
    return packs->product->forward(x);
  }

  static torch::autograd::variable_list backward(torch::autograd::AutogradContext* ctx,
                                                 torch::autograd::variable_list grads) {
    const torch::Tensor x = ctx->get_saved_variables()[0];
    const auto packs = c10::static_intrusive_pointer_cast<StepPacks>(ctx->saved_data["packs"].toCapsule());
    // As ATen refuses a backward through a weight changed after its forward.
    MESHLM_CHECK(packs->version == ctx->saved_data["version"].toInt(),
                 "a linear's weights changed between its forward and its backward (version "
                     << ctx->saved_data["version"].toInt() << ", now " << packs->version << ")");
    const torch::Tensor dy = grads[0].contiguous();
    const torch::Tensor dy_rows = dy.reshape({-1, dy.size(-1)});
    torch::Tensor dx, dw, db;
    if (ctx->needs_input_grad(0)) dx = packs->input_grad->forward(dy);
    if (ctx->needs_input_grad(1)) dw = brgemm_mm(dy_rows.t(), x.reshape({-1, x.size(-1)}));
    if (ctx->saved_data["bias"].toBool() && ctx->needs_input_grad(2)) db = dy_rows.sum(0);
    return {dx, dw, db, torch::Tensor()};
  }
};

}  // namespace

StepPackedWeights::StepPackedWeights(bool enabled) : enabled_(enabled) {
  if (enabled_) ++cache().scopes;
}

StepPackedWeights::~StepPackedWeights() {
  if (!enabled_) return;
  Cache& c = cache();
  if (--c.scopes == 0) {
    std::lock_guard<std::mutex> lock(c.mutex);
    c.entries.clear();
  }
}

bool StepPackedWeights::active() { return cache().scopes > 0 && packed_linear_available(); }

long StepPackedWeights::packings() { return cache().packings; }

torch::Tensor step_packed_linear(const torch::Tensor& x, const torch::Tensor& weight, const torch::Tensor& bias) {
  // An absent bias as nullopt: autograd cannot take an undefined tensor as an input.
  const c10::optional<torch::Tensor> b = bias.defined() ? c10::optional<torch::Tensor>(bias) : c10::nullopt;
  return StepPackedLinearFunction::apply(x, weight, b, packs_for(weight, bias));
}

}  // namespace meshlm
