#include "data/mesh/point_cloud.hpp"

#include <Eigen/Geometry>
#include <algorithm>
#include <cmath>
#include <random>
#include <vector>

#include "core/error.hpp"

namespace meshlm {

PointCloud sample_surface(const Mesh& mesh, int count, std::uint64_t seed) {
  MESHLM_CHECK(count > 0, "point count must be positive, got " << count);
  const Eigen::Index nf = mesh.faces.rows();
  std::vector<double> cumulative(nf);
  std::vector<Eigen::Vector3d> normals(nf);
  double total = 0;
  for (Eigen::Index f = 0; f < nf; ++f) {
    const Eigen::Vector3d a = mesh.vertices.row(mesh.faces(f, 0)), b = mesh.vertices.row(mesh.faces(f, 1)),
                          c = mesh.vertices.row(mesh.faces(f, 2));
    const Eigen::Vector3d n = (b - a).cross(c - a);
    const double area2 = n.norm();
    normals[f] = area2 > 0 ? Eigen::Vector3d(n / area2) : Eigen::Vector3d(0, 0, 1);
    total += area2;
    cumulative[f] = total;
  }
  MESHLM_CHECK(total > 0, "cannot sample points from a mesh with zero surface area");
  std::mt19937_64 rng(seed);
  std::uniform_real_distribution<double> u(0.0, 1.0);
  PointCloud out(count, 6);
  for (int i = 0; i < count; ++i) {
    const double pick = u(rng) * total;
    const Eigen::Index f = std::min<Eigen::Index>(
        nf - 1, std::upper_bound(cumulative.begin(), cumulative.end(), pick) - cumulative.begin());
    double r1 = u(rng), r2 = u(rng);
    if (r1 + r2 > 1) {  // reflect into the triangle: uniform by area
      r1 = 1 - r1;
      r2 = 1 - r2;
    }
    const Eigen::Vector3d a = mesh.vertices.row(mesh.faces(f, 0)), b = mesh.vertices.row(mesh.faces(f, 1)),
                          c = mesh.vertices.row(mesh.faces(f, 2));
    const Eigen::Vector3d p = a + r1 * (b - a) + r2 * (c - a);
    for (int k = 0; k < 3; ++k) {
      out(i, k) = static_cast<float>(p(k));
      out(i, 3 + k) = static_cast<float>(normals[f](k));
    }
  }
  return out;
}

EncoderFrame encoder_frame(const PointCloud& points) {
  MESHLM_CHECK(points.rows() > 0, "empty point cloud");
  MESHLM_CHECK(points.allFinite(), "point cloud has non-finite values");
  const Eigen::RowVector3f lo = points.leftCols<3>().colwise().minCoeff();
  const Eigen::RowVector3f hi = points.leftCols<3>().colwise().maxCoeff();
  EncoderFrame frame;
  frame.centre = (lo + hi) / 2.0f;
  const float extent = (points.leftCols<3>().rowwise() - frame.centre).cwiseAbs().maxCoeff();
  MESHLM_CHECK(extent > 0, "point cloud collapses to a single point");
  frame.scale = kEncoderHalfExtent / extent;
  return frame;
}

PointCloud normalize_for_encoder(const PointCloud& points) {
  const EncoderFrame frame = encoder_frame(points);
  PointCloud out = points;
  out.leftCols<3>().rowwise() -= frame.centre;
  out.leftCols<3>() *= frame.scale;
  for (Eigen::Index i = 0; i < out.rows(); ++i) {
    const float n = out.row(i).rightCols<3>().norm();
    if (n > 0) out.row(i).rightCols<3>() /= n;
  }
  return out;
}

PointCloud encoder_points(const PointCloud& cloud, int count) {
  const PointCloud normalized = normalize_for_encoder(cloud);
  if (count <= 0 || count >= normalized.rows()) return normalized;
  return normalized.topRows(count);
}

}  // namespace meshlm
