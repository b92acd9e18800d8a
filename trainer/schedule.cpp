#include "trainer/schedule.hpp"

#include <algorithm>
#include <cmath>

namespace meshlm {

double learning_rate(const TrainConfig& c, long step, long tokens) {
  if (c.max_tokens > 0)
    step = std::max(step, static_cast<long>(static_cast<double>(c.steps) * static_cast<double>(tokens) /
                                            static_cast<double>(c.max_tokens)));
  if (step < c.warmup_steps) return c.warmup_start_lr + (c.lr - c.warmup_start_lr) * static_cast<double>(step) / c.warmup_steps;
  const double span = std::max<long>(1, c.steps - c.warmup_steps);
  const double progress = std::min(1.0, static_cast<double>(step - c.warmup_steps) / span);
  return c.min_lr + 0.5 * (c.lr - c.min_lr) * (1 + std::cos(M_PI * progress));
}

}  // namespace meshlm
