#include "eval/snap_fit.hpp"

#include "core/error.hpp"
#include "data/mesh/point_index.hpp"

namespace meshlm {

Mesh snap_to_cloud(const Mesh& mesh, const PointCloud& cloud, const SnapFitOptions& options) {
  MESHLM_CHECK(cloud.rows() > 0, "snap fit: the cloud has no points");
  MESHLM_CHECK(options.max_distance >= 0, "snap fit: max_distance must not be negative (got " << options.max_distance << ")");
  const Points3 points = cloud.leftCols<3>();
  const PointIndex index(points);
  Mesh out = mesh;
  for (Eigen::Index v = 0; v < out.vertices.rows(); ++v) {
    const PointIndex::Nearest n = index.nearest(static_cast<float>(out.vertices(v, 0)), static_cast<float>(out.vertices(v, 1)),
                                                static_cast<float>(out.vertices(v, 2)));
    if (n.distance > options.max_distance) out.vertices.row(v) = points.row(n.index).cast<double>();
  }
  return out;
}

}  // namespace meshlm
