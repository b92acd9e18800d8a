#include "data/reference_corruption.hpp"

#include <Eigen/Geometry>
#include <cmath>

namespace meshlm {

Mesh corrupt_reference(const Mesh& mesh, std::mt19937_64& rng, const ReferenceCorruption& how) {
  std::uniform_real_distribution<double> u(0.0, 1.0);
  std::normal_distribution<double> noise(0.0, how.jitter);
  Mesh out;
  std::vector<Eigen::Index> kept;
  for (Eigen::Index f = 0; f < mesh.faces.rows(); ++f)
    if (u(rng) >= how.drop_faces) kept.push_back(f);
  if (kept.empty() && mesh.faces.rows() > 0)
    kept.push_back(static_cast<Eigen::Index>(u(rng) * static_cast<double>(mesh.faces.rows())) % mesh.faces.rows());
  out.faces.resize(static_cast<Eigen::Index>(kept.size()), 3);
  for (std::size_t i = 0; i < kept.size(); ++i) out.faces.row(static_cast<Eigen::Index>(i)) = mesh.faces.row(kept[i]);
  const double angle = (2 * u(rng) - 1) * how.max_degrees * M_PI / 180.0;
  const Eigen::Matrix3d rotation = Eigen::AngleAxisd(angle, Eigen::Vector3d::UnitY()).toRotationMatrix();
  Eigen::Vector3d shift;
  for (int k = 0; k < 3; ++k) shift(k) = (2 * u(rng) - 1) * how.max_shift;
  Eigen::Vector3d stretch = Eigen::Vector3d::Ones();
  if (how.max_scale > 0)
    for (int k = 0; k < 3; ++k) stretch(k) = std::exp((2 * u(rng) - 1) * std::log1p(how.max_scale));
  out.vertices.resize(mesh.vertices.rows(), 3);
  for (Eigen::Index v = 0; v < mesh.vertices.rows(); ++v) {
    Eigen::Vector3d x = mesh.vertices.row(v).transpose();
    for (int k = 0; k < 3; ++k) x(k) = x(k) * stretch(k) + noise(rng);
    out.vertices.row(v) = (rotation * x + shift).transpose();
  }
  return out;
}

}  // namespace meshlm
