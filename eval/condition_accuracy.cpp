#include "eval/condition_accuracy.hpp"

#include <limits>
#include <memory>

#include "core/error.hpp"
#include "data/mesh/chamfer.hpp"
#include "data/mesh/point_cloud.hpp"
#include "data/mesh/point_index.hpp"

namespace meshlm {
namespace {

// A mesh's samples and their k-d tree, built once and queried against every
// other mesh of the set.
struct SampledMesh {
  Points3 points;
  std::unique_ptr<PointIndex> index;
};

SampledMesh sample(const Mesh& mesh, int count, std::uint64_t seed) {
  SampledMesh s;
  s.points = sample_surface(mesh, count, seed).leftCols<3>();
  s.index = std::make_unique<PointIndex>(s.points);
  return s;
}

}  // namespace

std::vector<ConditionMatch> match_conditions(const std::vector<const Mesh*>& generated, const std::vector<Mesh>& truths,
                                             const ConditionOptions& o) {
  MESHLM_CHECK(generated.size() == truths.size(), "condition accuracy: " << generated.size() << " generations for "
                                                                        << truths.size() << " ground truths");
  MESHLM_CHECK(o.samples > 0, "condition accuracy: samples must be positive");
  std::vector<SampledMesh> gt;
  gt.reserve(truths.size());
  for (std::size_t j = 0; j < truths.size(); ++j) {
    MESHLM_CHECK(truths[j].faces.rows() > 0, "condition accuracy: ground truth " << j << " has no faces");
    gt.push_back(sample(truths[j], o.samples, o.seed * 2 + 2 + 7919 * j));
  }
  std::vector<ConditionMatch> out(generated.size());
  for (std::size_t i = 0; i < generated.size(); ++i) {
    if (!generated[i] || generated[i]->faces.rows() == 0) continue;
    const SampledMesh g = sample(*generated[i], o.samples, o.seed * 2 + 1 + 7919 * i);
    ConditionMatch& m = out[i];
    m.nearest_distance = std::numeric_limits<double>::infinity();
    for (std::size_t j = 0; j < gt.size(); ++j) {
      const double d = mean_nearest_distance(g.points, *gt[j].index) + mean_nearest_distance(gt[j].points, *g.index);
      if (j == i) m.own_distance = d;
      if (d < m.nearest_distance) {
        m.nearest_distance = d;
        m.nearest = static_cast<long>(j);
      }
    }
  }
  return out;
}

}  // namespace meshlm
