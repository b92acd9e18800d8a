// Useful training tokens per second on real data, padded batches against the
// same samples packed into one row (train.pack): full training steps
// (encoder, decoder forward and backward, AdamW) of a run config over the
// first batches of its training split, timed alternately, medians.
//
//   build/bench/bench_packing [RUN_CONFIG] [BATCHES] [REPS]
//   (default configs/train/tokenization-cpu.yaml: the CPU study, batch 4;
//    needs `make sweep-cpu-data CORPUS=../shared/corpus/dev`)
#include <torch/torch.h>

#include <algorithm>
#include <chrono>
#include <cstdio>
#include <cstdlib>
#include <string>
#include <thread>
#include <vector>

#include "core/statistics.hpp"
#include "data/loader.hpp"
#include "model/mesh_lm.hpp"
#include "model/teacher_forcing.hpp"
#include "trainer/train_config.hpp"

using namespace meshlm;
using Clock = std::chrono::steady_clock;

int main(int argc, char** argv) {
  const std::string config = argc > 1 ? argv[1] : std::string(MESHLM_SOURCE_DIR) + "/configs/train/tokenization-cpu.yaml";
  const int batches = argc > 2 ? std::atoi(argv[2]) : 20;
  const int reps = argc > 3 ? std::atoi(argv[3]) : 5;
  const char* threads = std::getenv("MESHLM_THREADS");
  torch::set_num_threads(threads ? std::atoi(threads) : static_cast<int>(std::thread::hardware_concurrency()));
  const char* coretype = std::getenv("OPENBLAS_CORETYPE");
  const RunConfig c = RunConfig::from_file(config, {});

  Loader loader(c.train.train_data, c.loader);
  loader.start_epoch(0);
  std::vector<std::vector<Sample>> data;
  long useful = 0, padded_positions = 0;
  const long prefix = c.model.prefix_length();
  for (std::vector<Sample> b; static_cast<int>(data.size()) < batches && loader.next(&b);) {
    long longest = 0;
    for (const auto& s : b) {
      useful += static_cast<long>(s.encoded.tokens.size()) + 2;
      longest = std::max(longest, static_cast<long>(s.encoded.tokens.size()) + 2);
    }
    padded_positions += static_cast<long>(b.size()) * (prefix + longest);
    data.push_back(b);
  }
  const long packed_positions = useful + static_cast<long>(data.size()) * c.train.batch_size * prefix;

  torch::manual_seed(0);
  MeshLM model(c.model);
  model->train();
  torch::optim::AdamW optimizer(model->parameters(), torch::optim::AdamWOptions(1e-4));
  auto epoch = [&](bool packed) {
    const auto t0 = Clock::now();
    for (const auto& b : data) {
      optimizer.zero_grad();
      const SampleBatch sb = to_sample_batch(b, c.train.points, packed);
      const LossOutput out = packed ? model->forward_packed(sb.points, sb.packed) : model->forward(sb.points, sb.tokens);
      out.loss.backward();
      optimizer.step();
    }
    return std::chrono::duration<double>(Clock::now() - t0).count();
  };
  epoch(false);  // warm-up of both paths
  epoch(true);
  std::vector<double> padded_s, packed_s;
  for (int r = 0; r < reps; ++r) {
    padded_s.push_back(epoch(false));
    packed_s.push_back(epoch(true));
  }
  const double tp = useful / median(padded_s), tk = useful / median(packed_s);
  std::printf("threads: %d   OPENBLAS_CORETYPE: %s   config: %s\n", torch::get_num_threads(), coretype ? coretype : "(unset)",
              config.c_str());
  std::printf("%zu batches of %d (%ld useful tokens; positions: padded %ld, packed %ld, useful share of padded %.2f)\n",
              data.size(), c.train.batch_size, useful, padded_positions, packed_positions,
              static_cast<double>(useful + static_cast<long>(data.size()) * c.train.batch_size * prefix) / padded_positions);
  std::printf("padded: %.0f useful tok/s   packed: %.0f useful tok/s   speedup %.2fx   (medians of %d alternating runs)\n",
              tp, tk, tk / tp, reps);
  return 0;
}
