#include "data/mesh/chamfer.hpp"

#include "core/error.hpp"
#include "data/mesh/point_index.hpp"

namespace meshlm {

double mean_nearest_distance(const Points3& from, const PointIndex& to) {
  MESHLM_CHECK(from.rows() > 0 && to.size() > 0, "nearest distances of an empty point set");
  double sum = 0;
  for (Eigen::Index i = 0; i < from.rows(); ++i) sum += to.nearest(from(i, 0), from(i, 1), from(i, 2)).distance;
  return sum / static_cast<double>(from.rows());
}

double chamfer_distance(const Points3& a, const Points3& b) {
  MESHLM_CHECK(a.rows() > 0 && b.rows() > 0, "chamfer distance of an empty point set");
  return mean_nearest_distance(a, PointIndex(b)) + mean_nearest_distance(b, PointIndex(a));
}

}  // namespace meshlm
