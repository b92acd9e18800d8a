// A dataset of many records (synthetic: bumpy 4 x 4 grids, 18 faces, 64
// points each), written through DatasetWriter, against a small one of the
// same records: how long opening takes, what an epoch's shuffled order costs
// in memory, and whether samples load at the small dataset's rate.
//   build/bench/bench_large_dataset [RECORDS=200000] [SMALL=2000] [WORK_DIR=/tmp/meshlm-bench-large]
#include <sys/resource.h>

#include <chrono>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <random>
#include <string>

#include "core/error.hpp"
#include "data/dataset.hpp"
#include "data/loader.hpp"

using namespace meshlm;

namespace {

using Clock = std::chrono::steady_clock;

double since(Clock::time_point t0) { return std::chrono::duration<double>(Clock::now() - t0).count(); }

// Resident memory now and at its peak, in MB (Linux /proc/self/status).
std::pair<double, double> rss_mb() {
  std::ifstream in("/proc/self/status");
  double now = 0, peak = 0;
  for (std::string line; std::getline(in, line);) {
    if (line.rfind("VmRSS:", 0) == 0) now = std::stod(line.substr(6)) / 1024;
    if (line.rfind("VmHWM:", 0) == 0) peak = std::stod(line.substr(6)) / 1024;
  }
  return {now, peak};
}

void write_dataset(const std::string& path, long records) {
  DatasetLayout layout;
  layout.sampling.points = 64;
  layout.sampling.source = "mesh";
  layout.has_occupancy = false;
  DatasetWriter writer(path, layout);
  std::mt19937 rng(7);
  std::uniform_real_distribution<double> height(-0.1, 0.1);
  DatasetRecord r;
  r.mesh.vertices.resize(16, 3);
  r.mesh.faces.resize(18, 3);
  for (int j = 0, f = 0; j < 3; ++j)
    for (int i = 0; i < 3; ++i) {
      const int a = j * 4 + i;
      r.mesh.faces.row(f++) << a, a + 1, a + 5;
      r.mesh.faces.row(f++) << a, a + 5, a + 4;
    }
  r.points.resize(64, 6);
  for (long k = 0; k < records; ++k) {
    r.uid = "synthetic-" + std::to_string(k);
    r.source = r.uid;
    for (int v = 0; v < 16; ++v) r.mesh.vertices.row(v) << (v % 4) / 3.0 - 0.5, height(rng), (v / 4) / 3.0 - 0.5;
    for (int p = 0; p < 64; ++p) r.points.row(p) << static_cast<float>((p % 8) / 7.0 - 0.5), static_cast<float>(height(rng)),
                                     static_cast<float>((p / 8) / 7.0 - 0.5), 0.f, 1.f, 0.f;
    writer.append(r);
  }
  writer.close();
}

// Samples/s of the loader (augment + tokenize) over the first `count`
// samples of a shuffled epoch.
double sample_rate(Loader& loader, long count) {
  loader.start_epoch(0);
  const auto t0 = Clock::now();
  long n = 0;
  std::vector<Sample> batch;
  while (n < count && loader.next(&batch)) n += static_cast<long>(batch.size());
  return static_cast<double>(n) / since(t0);
}

}  // namespace

int main(int argc, char** argv) {
  try {
    const long records = argc > 1 ? std::stol(argv[1]) : 200000, small = argc > 2 ? std::stol(argv[2]) : 2000;
    const std::string work = argc > 3 ? argv[3] : "/tmp/meshlm-bench-large";
    std::filesystem::create_directories(work);
    const std::string big_path = work + "/large.h5", small_path = work + "/small.h5";
    auto t0 = Clock::now();
    if (!std::filesystem::exists(big_path)) write_dataset(big_path, records);
    std::printf("written %ld records in %.1f s (%.0f MB) [kept between runs]\n", records, since(t0),
                static_cast<double>(std::filesystem::file_size(big_path)) / 1e6);
    if (!std::filesystem::exists(small_path)) write_dataset(small_path, small);
    const auto [rss_start, unused] = rss_mb();
    (void)unused;
    LoaderConfig lc;
    lc.batch_size = 8;
    lc.augment = true;
    for (const std::string& path : {small_path, big_path}) {
      t0 = Clock::now();
      DatasetReader reader(path);
      reader.verify();
      const double open_s = since(t0);
      t0 = Clock::now();
      Loader loader(path, lc);
      loader.start_epoch(0);
      const double order_s = since(t0);
      const auto [rss_now, rss_peak] = rss_mb();
      const double rate = sample_rate(loader, 4000);
      std::printf("%-8s %8ld records: open + verify %.3f s, loader + shuffled epoch %.3f s, RSS %.0f MB (peak %.0f, %.0f at start), "
                  "%.0f samples/s over 4000\n",
                  path == big_path ? "large" : "small", reader.size(), open_s, order_s, rss_now, rss_peak, rss_start, rate);
      std::fflush(stdout);
    }
  } catch (const Error& e) {
    std::fprintf(stderr, "error: %s\n", e.what());
    return 1;
  }
  return 0;
}
