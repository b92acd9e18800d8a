// Learning rate: linear warmup from warmup_start_lr, then cosine decay to min_lr.
#pragma once

#include "trainer/train_config.hpp"

namespace meshlm {

double learning_rate(const TrainConfig& c, long step);

}  // namespace meshlm
