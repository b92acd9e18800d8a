// Data pipeline throughput, printed as a table:
//   - prepare on a folder (default: ../shared/corpus/dev) at the configured
//     SDF resolution, in assets/s and assets/s/core;
//   - the loader over the prepared train.h5: samples/s with augmentation and
//     tokenization, next to what a training step consumes.
//
//   build/bench/bench_data [ASSET_DIR] [WORK_DIR]
#include <chrono>
#include <cstdio>
#include <filesystem>
#include <string>
#include <thread>

#include "data/loader.hpp"
#include "data/prepare/prepare.hpp"

using namespace meshlm;

int main(int argc, char** argv) {
  const std::string assets = argc > 1 ? argv[1] : std::string(MESHLM_SOURCE_DIR) + "/../shared/corpus/dev";
  const std::string work = argc > 2 ? argv[2] : "/tmp/meshlm-bench-data";
  std::filesystem::remove_all(work);
  const int cores = static_cast<int>(std::thread::hardware_concurrency());
  PrepareConfig c;
  c.inputs = {assets};
  c.output = work;
  c.eval_size = 20;
  c.progress = false;
  const PrepareReport r = run_prepare(c);
  std::printf("prepare: %ld assets in %.2f s with %d workers (SDF %d^3, %d points): %.1f assets/s, %.1f assets/s/core\n",
              r.seen, r.seconds, cores, c.sdf_resolution, c.points, r.seen / r.seconds, r.seen / r.seconds / cores);
  long checked = static_cast<long>(r.sdf_chamfer.size());
  std::printf("         %ld reached the SDF check (%.1f of them/s/core); kept %ld\n", checked, checked / r.seconds / cores, r.kept);

  for (const char* tokenizer : {"amt", "naive"}) {
    LoaderConfig lc;
    lc.tokenizer = tokenizer;
    lc.batch_size = 4;
    lc.max_seq_ratio = std::string(tokenizer) == "naive" ? 1.01 : 0.70;  // naive is 9 tokens per face by design
    Loader loader(work + "/train.h5", lc);
    const auto t0 = std::chrono::steady_clock::now();
    long samples = 0;
    for (int epoch = 0; epoch < 3; ++epoch) {
      loader.start_epoch(epoch);
      std::vector<Sample> batch;
      while (loader.next(&batch)) samples += static_cast<long>(batch.size());
    }
    const double s = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
    std::printf("loader (%s, augment + tokenize, 1 producer thread): %.0f samples/s (%ld samples, %ld dropped by ratio)\n",
                tokenizer, samples / s, samples, loader.stats().dropped);
  }
  return 0;
}
