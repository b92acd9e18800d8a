#include "model/kv_cache.hpp"

#include <algorithm>

#include "core/error.hpp"

namespace meshlm {

std::pair<torch::Tensor, torch::Tensor> LayerCache::append(const torch::Tensor& k, const torch::Tensor& v) {
  store(k, v);
  auto [keys, values] = positions();
  if (k.size(2) > 1 && keys.scalar_type() != k.scalar_type()) return {keys.to(k.scalar_type()), values.to(v.scalar_type())};
  return {keys, values};
}

void LayerCache::store(const torch::Tensor& k, const torch::Tensor& v) {
  const int64_t t = k.size(2), needed = length_ + t;
  if (!keys_.defined() || needed > keys_.size(2)) {
    const int64_t capacity = std::max<int64_t>({needed, 2 * (keys_.defined() ? keys_.size(2) : 0), 64});
    const torch::TensorOptions stored = bfloat16_ ? k.options().dtype(torch::kBFloat16) : k.options();
    torch::Tensor keys = torch::empty({k.size(0), k.size(1), capacity, k.size(3)}, stored);
    torch::Tensor values = torch::empty({v.size(0), v.size(1), capacity, v.size(3)}, stored);
    if (length_ > 0) {
      keys.narrow(2, 0, length_).copy_(keys_.narrow(2, 0, length_));
      values.narrow(2, 0, length_).copy_(values_.narrow(2, 0, length_));
    }
    keys_ = keys;
    values_ = values;
  }
  keys_.narrow(2, length_, t).copy_(k);
  values_.narrow(2, length_, t).copy_(v);
  length_ = needed;
}

std::pair<torch::Tensor, torch::Tensor> LayerCache::positions() const {
  if (!shares_rows()) return {own_keys(), own_values()};
  torch::Tensor keys = shared_keys_.index_select(0, shared_of_), values = shared_values_.index_select(0, shared_of_);
  if (length_ == 0) return {keys, values};
  return {torch::cat({keys, own_keys()}, 2), torch::cat({values, own_values()}, 2)};
}

torch::Tensor LayerCache::own_keys() const { return keys_.defined() ? keys_.narrow(2, 0, length_) : keys_; }
torch::Tensor LayerCache::own_values() const { return values_.defined() ? values_.narrow(2, 0, length_) : values_; }

void LayerCache::keep_rows(const torch::Tensor& rows) {
  if (shares_rows()) shared_of_ = shared_of_.index_select(0, rows);
  if (!keys_.defined()) return;
  keys_ = keys_.index_select(0, rows);
  values_ = values_.index_select(0, rows);
}

void LayerCache::share_rows(const torch::Tensor& copy_of) {
  MESHLM_CHECK(!shares_rows(), "LayerCache::share_rows: the rows already share their prefix");
  MESHLM_CHECK(keys_.defined() && length_ > 0, "LayerCache::share_rows: nothing stored to share");
  shared_keys_ = keys_.narrow(2, 0, length_);
  shared_values_ = values_.narrow(2, 0, length_);
  shared_of_ = copy_of.to(torch::kLong).contiguous();
  keys_ = values_ = torch::Tensor();
  length_ = 0;
}

}  // namespace meshlm
