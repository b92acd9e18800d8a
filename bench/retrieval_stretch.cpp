// How much of the retrieval baseline's distance is proportions (issue 41):
// each evaluated shape's retrieved training mesh, stretched per axis toward
// the input cloud (factors in [1 / (1 + s), 1 + s], chosen without the
// truth), against the retrieved mesh as eval scores it (quantized, cleaned,
// 10000 samples). The stretch is eval's (`eval --retrieval-fit stretch`,
// eval/stretch_fit.hpp); --grid instead tries ten factors per axis, every
// combination, the exhaustive search that fit is checked against. With
// --out OUT.h5 each stretched mesh is written there as a record of its own
// (uid: the training mesh's, then "~" and the shape's index), with a cloud
// sampled as prepare samples it.
//   build/bench/retrieval_stretch EVAL.h5 TRAIN.h5 LIMIT [MAX_SCALE=0.25] [--grid] [--out OUT.h5]
#include <chrono>
#include <cmath>
#include <cstdio>
#include <cstring>
#include <memory>
#include <string>
#include <vector>

#include "core/error.hpp"
#include "data/dataset.hpp"
#include "data/io/load_quantized.hpp"
#include "data/mesh/chamfer.hpp"
#include "data/mesh/quantize.hpp"
#include "data/mesh/surface_sampling.hpp"
#include "eval/bootstrap.hpp"
#include "eval/metrics.hpp"
#include "eval/retrieval.hpp"
#include "eval/stretch_fit.hpp"

using namespace meshlm;

namespace {

constexpr int kGridSteps = 10;  // factors per axis

StretchFit grid_fit(const Mesh& retrieved, const PointCloud& cloud, const StretchFitOptions& o, const std::string& uid) {
  std::vector<double> grid;
  for (int i = 0; i < kGridSteps; ++i) grid.push_back(std::exp((2.0 * i / (kGridSteps - 1) - 1) * std::log1p(o.max_scale)));
  const Points3 target = cloud.topRows(std::min<Eigen::Index>(o.samples, cloud.rows())).leftCols<3>();
  StretchFit best;
  best.score = INFINITY;
  for (double x : grid)
    for (double y : grid)
      for (double z : grid) {
        const Eigen::Vector3d f(x, y, z);
        const Mesh s = dequantize(stretch_mesh(retrieved, f, o.bins, uid));
        const double d = chamfer_distance(sample_surface(s, static_cast<int>(target.rows()), o.seed).leftCols<3>(), target);
        ++best.evaluations;
        if (d < best.score) best.score = d, best.factors = f, best.mesh = s;
      }
  return best;
}

}  // namespace

int main(int argc, char** argv) {
  try {
    std::vector<std::string> positional;
    bool grid = false;
    std::string out_path;
    for (int a = 1; a < argc; ++a) {
      if (std::strcmp(argv[a], "--grid") == 0) grid = true;
      else if (std::strcmp(argv[a], "--out") == 0 && a + 1 < argc) out_path = argv[++a];
      else positional.push_back(argv[a]);
    }
    MESHLM_CHECK(positional.size() == 3 || positional.size() == 4,
                 "usage: retrieval_stretch EVAL.h5 TRAIN.h5 LIMIT [MAX_SCALE] [--grid] [--out OUT.h5]");
    const DatasetReader eval(positional[0]);
    const RetrievalIndex index(positional[1]);
    const long limit = std::min(std::stol(positional[2]), eval.size());
    StretchFitOptions fit;
    if (positional.size() == 4) fit.max_scale = std::stod(positional[3]);
    MESHLM_CHECK(limit > 0 && fit.max_scale > 0, "LIMIT and MAX_SCALE must be positive");
    DatasetLayout layout = DatasetReader(positional[1]).layout();
    layout.has_occupancy = false;
    std::unique_ptr<DatasetWriter> out;
    if (!out_path.empty()) out = std::make_unique<DatasetWriter>(out_path, layout);
    MetricOptions metrics;  // eval's: 10000 samples, seed 0
    std::vector<double> plain, fitted;
    double seconds = 0;
    long evaluations = 0;
    std::printf("shape\tuid\tretrieval_cd\tstretched_cd\tfactors\tevaluations\n");
    for (long i = 0; i < limit; ++i) {
      const DatasetRecord record = eval.read(i);
      const Mesh truth = dequantize(quantize_and_clean(record.mesh, fit.bins, record.uid));
      const RetrievalMatch match = index.nearest_cloud(record.points);
      const Mesh retrieved = dequantize(quantize_and_clean(index.mesh(match.index), fit.bins, match.uid));
      const auto t0 = std::chrono::steady_clock::now();
      const StretchFit s = grid ? grid_fit(retrieved, record.points, fit, match.uid) : fit_stretch(retrieved, record.points, fit, match.uid);
      seconds += std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
      evaluations += s.evaluations;
      if (out) {
        DatasetRecord r;
        r.uid = match.uid + "~" + std::to_string(i);
        r.source = "retrieval_stretch";
        r.mesh = s.mesh;
        r.points = round_to_half(stored_cloud(s.mesh, r.uid, layout.sampling));
        out->append(r);
      }
      plain.push_back(compare_meshes(retrieved, truth, metrics).cd);
      fitted.push_back(compare_meshes(s.mesh, truth, metrics).cd);
      std::printf("%ld\t%s\t%.4f\t%.4f\t%.3f,%.3f,%.3f\t%d\n", i, record.uid.c_str(), 100 * plain.back(), 100 * fitted.back(),
                  s.factors(0), s.factors(1), s.factors(2), s.evaluations);
      std::fflush(stdout);
    }
    if (out) out->close();
    const PairedDifference d = paired_difference(fitted, plain);
    double mp = 0, mf = 0;
    for (std::size_t i = 0; i < plain.size(); ++i) mp += plain[i], mf += fitted[i];
    std::printf("# %ld shapes, CD x10^-2: retrieval %.3f, stretched by the cloud (%s, max scale %.2f) %.3f; stretched minus "
                "retrieval %.3f [%.3f, %.3f], %ld shapes nearer; fit %.2f s and %.0f meshes scored a shape\n",
                limit, 100 * mp / limit, grid ? "grid" : "search", fit.max_scale, 100 * mf / limit, 100 * d.difference.mean,
                100 * d.difference.lo, 100 * d.difference.hi, d.wins, seconds / limit, static_cast<double>(evaluations) / limit);
    return 0;
  } catch (const std::exception& e) {
    std::fprintf(stderr, "retrieval_stretch: %s\n", e.what());
    return 1;
  }
}
