// How much of the retrieval baseline's distance is proportions (issue 41):
// each evaluated shape's retrieved training mesh, stretched per axis by the
// factors (a grid in [1 / (1 + s), 1 + s]) whose surface lies nearest the
// input cloud, chosen without the truth, against the retrieved mesh as
// eval scores it (quantized, cleaned, 10000 samples). A model that learns
// only to stretch its reference reaches about this row. With OUT.h5, each
// stretched mesh is written there as a record of its own (uid: the training
// mesh's, then "~" and the shape's index), with a cloud sampled as prepare
// samples it: `eval --retrieval OUT.h5` then shows the stretched lookup as
// its retrieval row, and gives a model.reference model the stretched mesh
// as its reference.
//   build/bench/retrieval_stretch EVAL.h5 TRAIN.h5 LIMIT [MAX_SCALE=0.25 [OUT.h5]]
#include <cmath>
#include <cstdio>
#include <memory>
#include <string>
#include <vector>

#include "core/error.hpp"
#include "data/dataset.hpp"
#include "data/io/load_quantized.hpp"
#include "data/mesh/point_cloud.hpp"
#include "data/mesh/quantize.hpp"
#include "data/mesh/surface_sampling.hpp"
#include "eval/bootstrap.hpp"
#include "eval/metrics.hpp"
#include "eval/retrieval.hpp"

using namespace meshlm;

namespace {

constexpr int kBins = 128;        // the recipe's quantization
constexpr int kGridSteps = 10;    // factors per axis
constexpr int kScoreSamples = 2000;

Mesh stretched(const Mesh& m, const Eigen::Vector3d& factors) {
  Mesh out = m;
  for (Eigen::Index v = 0; v < out.vertices.rows(); ++v)
    for (int k = 0; k < 3; ++k) out.vertices(v, k) *= factors(k);
  return dequantize(quantize(normalize_to_unit_box(out), kBins));
}

}  // namespace

int main(int argc, char** argv) {
  try {
    MESHLM_CHECK(argc >= 4 && argc <= 6, "usage: retrieval_stretch EVAL.h5 TRAIN.h5 LIMIT [MAX_SCALE [OUT.h5]]");
    const DatasetReader eval(argv[1]);
    const RetrievalIndex index(argv[2]);
    const long limit = std::min(std::stol(argv[3]), eval.size());
    const double max_scale = argc >= 5 ? std::stod(argv[4]) : 0.25;
    MESHLM_CHECK(limit > 0 && max_scale > 0, "LIMIT and MAX_SCALE must be positive");
    DatasetLayout layout = DatasetReader(argv[2]).layout();
    layout.has_occupancy = false;
    std::unique_ptr<DatasetWriter> out;
    if (argc == 6) out = std::make_unique<DatasetWriter>(argv[5], layout);
    std::vector<double> grid;
    for (int i = 0; i < kGridSteps; ++i)
      grid.push_back(std::exp((2.0 * i / (kGridSteps - 1) - 1) * std::log1p(max_scale)));
    MetricOptions metrics;  // eval's: 10000 samples, seed 0
    MetricOptions score;
    score.samples = kScoreSamples;
    std::vector<double> plain, fitted;
    std::printf("shape\tuid\tretrieval_cd\tstretched_cd\tfactors\n");
    for (long i = 0; i < limit; ++i) {
      const DatasetRecord record = eval.read(i);
      const Mesh truth = dequantize(quantize_and_clean(record.mesh, kBins, record.uid));
      const RetrievalMatch match = index.nearest_cloud(record.points);
      const Mesh retrieved = dequantize(quantize_and_clean(index.mesh(match.index), kBins, match.uid));
      double best = INFINITY;
      Eigen::Vector3d best_factors = Eigen::Vector3d::Ones();
      Mesh best_mesh = retrieved;
      for (double x : grid)
        for (double y : grid)
          for (double z : grid) {
            const Eigen::Vector3d f(x, y, z);
            const Mesh s = stretched(retrieved, f);
            const double d = compare_samples(sample_surface(s, kScoreSamples, 1), record.points, score).cd;
            if (d < best) best = d, best_factors = f, best_mesh = s;
          }
      if (out) {
        DatasetRecord r;
        r.uid = match.uid + "~" + std::to_string(i);
        r.source = "retrieval_stretch";
        r.mesh = best_mesh;
        r.points = round_to_half(stored_cloud(best_mesh, r.uid, layout.sampling));
        out->append(r);
      }
      plain.push_back(compare_meshes(retrieved, truth, metrics).cd);
      fitted.push_back(compare_meshes(best_mesh, truth, metrics).cd);
      std::printf("%ld\t%s\t%.4f\t%.4f\t%.3f,%.3f,%.3f\n", i, record.uid.c_str(), 100 * plain.back(), 100 * fitted.back(),
                  best_factors(0), best_factors(1), best_factors(2));
      std::fflush(stdout);
    }
    if (out) out->close();
    const PairedDifference d = paired_difference(fitted, plain);
    double mp = 0, mf = 0;
    for (std::size_t i = 0; i < plain.size(); ++i) mp += plain[i], mf += fitted[i];
    std::printf("# %ld shapes, CD x10^-2: retrieval %.3f, stretched by the cloud %.3f; stretched minus retrieval %.3f [%.3f, %.3f], "
                "%ld shapes nearer\n",
                limit, 100 * mp / limit, 100 * mf / limit, 100 * d.difference.mean, 100 * d.difference.lo, 100 * d.difference.hi, d.wins);
    return 0;
  } catch (const std::exception& e) {
    std::fprintf(stderr, "retrieval_stretch: %s\n", e.what());
    return 1;
  }
}
