// Time of the evaluation metrics (CD, ECD, NC: sampling both meshes, k-d
// trees, nearest neighbours, edge detection) per mesh pair at 10K and 100K
// samples, on a real mesh pair when given (ground truth and generation OBJ),
// else on a cube against a sphere.
//
//   build/bench/bench_metrics [generated.obj truth.obj]
#include <array>
#include <chrono>
#include <cmath>
#include <cstdio>

#include "data/io/mesh_io.hpp"
#include "data/mesh/quantize.hpp"
#include "eval/metrics.hpp"

using namespace meshlm;

namespace {

Mesh sphere(int rings, int segments) {
  Mesh m;
  m.vertices.resize((rings - 1) * segments + 2, 3);
  int v = 0;
  m.vertices.row(v++) << 0, 0.5, 0;
  for (int r = 1; r < rings; ++r)
    for (int s = 0; s < segments; ++s) {
      const double th = M_PI * r / rings, ph = 2 * M_PI * s / segments;
      m.vertices.row(v++) << 0.5 * std::sin(th) * std::cos(ph), 0.5 * std::cos(th), 0.5 * std::sin(th) * std::sin(ph);
    }
  m.vertices.row(v++) << 0, -0.5, 0;
  std::vector<std::array<int, 3>> f;
  for (int s = 0; s < segments; ++s) f.push_back({0, 1 + (s + 1) % segments, 1 + s});
  for (int r = 0; r + 2 < rings; ++r)
    for (int s = 0; s < segments; ++s) {
      const int a = 1 + r * segments + s, b = 1 + r * segments + (s + 1) % segments;
      f.push_back({a, b, a + segments});
      f.push_back({b, b + segments, a + segments});
    }
  const int last = v - 1, base = 1 + (rings - 2) * segments;
  for (int s = 0; s < segments; ++s) f.push_back({last, base + s, base + (s + 1) % segments});
  m.faces.resize(static_cast<Eigen::Index>(f.size()), 3);
  for (std::size_t i = 0; i < f.size(); ++i) m.faces.row(static_cast<Eigen::Index>(i)) << f[i][0], f[i][1], f[i][2];
  return m;
}

Mesh cube() {
  Mesh m;
  m.vertices.resize(8, 3);
  for (int i = 0; i < 8; ++i) m.vertices.row(i) << ((i & 1) ? 0.5 : -0.5), ((i & 2) ? 0.5 : -0.5), ((i & 4) ? 0.5 : -0.5);
  m.faces.resize(12, 3);
  m.faces << 0, 2, 1, 1, 2, 3, 4, 5, 6, 5, 7, 6, 0, 1, 4, 1, 5, 4, 2, 6, 3, 3, 6, 7, 0, 4, 2, 2, 4, 6, 1, 3, 5, 3, 7, 5;
  return m;
}

}  // namespace

int main(int argc, char** argv) {
  Mesh a = argc > 2 ? normalize_to_unit_box(load_mesh(argv[1])) : cube();
  Mesh b = argc > 2 ? normalize_to_unit_box(load_mesh(argv[2])) : sphere(16, 24);
  std::printf("mesh pair: %s (%ld faces) vs %s (%ld faces), one thread\n", argc > 2 ? argv[1] : "cube",
              static_cast<long>(a.faces.rows()), argc > 2 ? argv[2] : "sphere", static_cast<long>(b.faces.rows()));
  std::printf("%8s %10s %10s %10s %10s %8s\n", "samples", "seconds", "CD e-2", "ECD e-2", "NC", "reps");
  for (int n : {10000, 100000}) {
    MetricOptions o;
    o.samples = n;
    const int reps = n <= 10000 ? 5 : 2;
    double best = 1e30;
    MeshMetrics m;
    for (int r = 0; r < reps; ++r) {
      const auto t0 = std::chrono::steady_clock::now();
      m = compare_meshes(a, b, o);
      best = std::min(best, std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count());
    }
    std::printf("%8d %10.3f %10.3f %10.3f %10.4f %8d\n", n, best, m.cd * 100, m.ecd * 100, m.nc, reps);
  }
  // The sampling floor of the first mesh: it against a resampling of itself.
  for (int n : {10000, 100000}) {
    MetricOptions o;
    o.samples = n;
    const MeshMetrics f = sampling_floor(a, o);
    std::printf("floor of the first mesh at %d samples: CD %.3fe-2  ECD %.3fe-2  NC %.4f\n", n, f.cd * 100, f.ecd * 100, f.nc);
  }
  return 0;
}
