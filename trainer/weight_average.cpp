#include "trainer/weight_average.hpp"

#include <algorithm>

#include "core/error.hpp"

namespace meshlm {

WeightAverage::WeightAverage(std::vector<torch::Tensor> params, double decay) : params_(std::move(params)), decay_(decay) {
  MESHLM_CHECK(decay_ > 0 && decay_ < 1, "weight average: decay " << decay_ << " is not in (0, 1)");
  reset();
}

double WeightAverage::decay_at(double decay, long step) {
  return std::min(decay, (1.0 + static_cast<double>(step)) / (10.0 + static_cast<double>(step)));
}

void WeightAverage::update(long step) {
  torch::NoGradGuard no_grad;
  const double d = decay_at(decay_, step);
  for (std::size_t i = 0; i < params_.size(); ++i) average_[i].mul_(d).add_(params_[i].detach(), 1.0 - d);
}

void WeightAverage::reset() {
  torch::NoGradGuard no_grad;
  average_.clear();
  for (const torch::Tensor& p : params_) average_.push_back(p.detach().clone());
}

void WeightAverage::swap() {
  torch::NoGradGuard no_grad;
  for (std::size_t i = 0; i < params_.size(); ++i) {
    const torch::Tensor live = params_[i].detach().clone();
    params_[i].detach().copy_(average_[i]);
    average_[i].copy_(live);
  }
}

}  // namespace meshlm
