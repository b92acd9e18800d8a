// Learning rate: linear warmup from warmup_start_lr, then cosine decay to min_lr.
#pragma once

#include "trainer/train_config.hpp"

namespace meshlm {

// With a token budget (train.max_tokens) the step is read as the larger of
// the step and the same share of steps as `tokens` is of the budget.
double learning_rate(const TrainConfig& c, long step, long tokens = 0);

}  // namespace meshlm
