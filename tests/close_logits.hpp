// Logits of an approximate path (bfloat16 rounding somewhere) against the
// float32 path's: near them, within `share` of their largest magnitude, and
// not equal to them, so that the approximation is known to have run.
#pragma once

#include <catch2/catch.hpp>
#include <torch/torch.h>

namespace meshlm::test {

inline void check_near_not_equal(const torch::Tensor& approximate, const torch::Tensor& exact, double share) {
  const double gap = (approximate - exact).abs().max().item<double>(), scale = exact.abs().max().item<double>();
  INFO("largest logit difference " << gap << " of logits up to " << scale);
  CHECK(gap > 0);
  CHECK(gap < share * scale);
}

}  // namespace meshlm::test
