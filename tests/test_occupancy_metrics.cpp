// The occupancy measures eval-occupancy reports, on shapes whose answers are
// known in closed form: IoU of a sphere against itself and against a
// shifted copy (the volume of the lens two balls share), and marching cubes
// of a sphere's field (radius, area, outward normals).
#include <catch2/catch.hpp>

#include <torch/torch.h>

#include <Eigen/Geometry>

#include <algorithm>
#include <cmath>

#include "data/mesh/iso_surface.hpp"
#include "data/mesh/surface_sampling.hpp"
#include "data/mesh/watertight.hpp"
#include "model/occupancy.hpp"
#include "tests/test_assets.hpp"

using namespace meshlm;

namespace {

// 0/1 labels of the points of an n^3 grid over [-1, 1]^3 inside the ball of
// radius r centred at (cx, 0, 0), i slowest.
torch::Tensor ball_labels(int n, double r, double cx) {
  torch::Tensor labels = torch::zeros({n * n * n});
  auto a = labels.accessor<float, 1>();
  for (int i = 0; i < n; ++i)
    for (int j = 0; j < n; ++j)
      for (int k = 0; k < n; ++k) {
        const double x = -1 + 2.0 * i / (n - 1) - cx, y = -1 + 2.0 * j / (n - 1), z = -1 + 2.0 * k / (n - 1);
        a[(i * n + j) * n + k] = x * x + y * y + z * z < r * r ? 1.f : 0.f;
      }
  return labels;
}

}  // namespace

TEST_CASE("occupancy IoU: a ball against itself is 1, against a shifted ball the lens over the union", "[occupancy][metrics]") {
  const int n = 101;
  const double r = 0.45;  // the shifted balls stay inside the grid's box
  const torch::Tensor ball = ball_labels(n, r, 0);
  CHECK(occupancy_iou(ball, ball) == 1.0);
  CHECK(occupancy_iou(torch::zeros({8}), torch::zeros({8})) == 1.0);   // both empty
  CHECK(occupancy_iou(ball_labels(n, 0.3, -0.5), ball_labels(n, 0.3, 0.5)) == 0.0);  // apart
  for (const double d : {0.1, 0.25, 0.45}) {
    INFO("shift " << d);
    // Two balls of radius r, centres d apart, share a lens of volume
    // pi (4r + d) (2r - d)^2 / 12.
    const double volume = 4.0 / 3.0 * M_PI * r * r * r, lens = M_PI * (4 * r + d) * (2 * r - d) * (2 * r - d) / 12;
    const double want = lens / (2 * volume - lens);
    CHECK(occupancy_iou(ball_labels(n, r, d), ball) == Approx(want).epsilon(0.02));
  }
}

TEST_CASE("marching cubes of a ball's field: vertices on the sphere, its area, normals outward", "[occupancy][iso-surface]") {
  const int n = 48;
  const double r = 0.6, cell = 2.0 / (n - 1);
  std::vector<float> field(static_cast<std::size_t>(n) * n * n);
  for (int i = 0; i < n; ++i)
    for (int j = 0; j < n; ++j)
      for (int k = 0; k < n; ++k) {
        const double x = -1 + i * cell, y = -1 + j * cell, z = -1 + k * cell;
        field[(static_cast<std::size_t>(i) * n + j) * n + k] = static_cast<float>(r - std::sqrt(x * x + y * y + z * z));
      }
  const Mesh m = iso_surface(field, n, -1, 1, 0.0);
  REQUIRE(m.faces.rows() > 1000);
  for (Eigen::Index v = 0; v < m.vertices.rows(); ++v) REQUIRE(std::abs(m.vertices.row(v).norm() - r) < 0.5 * cell);
  double area = 0;
  long outward = 0;
  for (Eigen::Index f = 0; f < m.faces.rows(); ++f) {
    const Eigen::Vector3d a = m.vertices.row(m.faces(f, 0)).cast<double>(), b = m.vertices.row(m.faces(f, 1)).cast<double>(),
                          c = m.vertices.row(m.faces(f, 2)).cast<double>();
    const Eigen::Vector3d normal = (b - a).cross(c - a);
    area += 0.5 * normal.norm();
    outward += normal.dot((a + b + c) / 3) > 0;
  }
  CHECK(area == Approx(4 * M_PI * r * r).epsilon(0.02));
  CHECK(outward == m.faces.rows());
  // A field that never crosses the level gives no surface.
  CHECK(iso_surface(std::vector<float>(field.size(), -1.f), n, -1, 1, 0.0).faces.rows() == 0);
}

// The shell prepare samples its clouds from is wound outward, as the
// reference's (skimage's marching cubes of |sdf|): the normals of every
// cloud sampled from it depend on this. It was wound inward before.
TEST_CASE("the watertight shell is wound outward, as the reference's", "[occupancy][iso-surface]") {
  auto signed_volume = [](const Mesh& m) {
    double v = 0;
    for (Eigen::Index f = 0; f < m.faces.rows(); ++f)
      v += m.vertices.row(m.faces(f, 0)).dot(m.vertices.row(m.faces(f, 1)).cross(m.vertices.row(m.faces(f, 2)))) / 6;
    return v;
  };
  Mesh sphere = test::icosphere();
  sphere.vertices *= 0.5 / sphere.vertices.rowwise().norm().maxCoeff();
  CHECK(signed_volume(sphere) > 0);  // the input, wound outward
  CHECK(signed_volume(WatertightVolume(sphere, 32).surface()) > 0);
}

// The watertight surface is the iso-surface of the unsigned distance, so a
// closed ball gives two shells, as the reference's (marching cubes of
// |sdf|): the outer one's normals point away from the ball, the inner
// one's toward its centre (both away from the surface between them).
TEST_CASE("a ball's cloud: outward normals from the mesh, and from the watertight shells away from the surface", "[occupancy][points]") {
  Mesh sphere = test::icosphere();
  sphere.vertices *= 0.5 / sphere.vertices.rowwise().norm().maxCoeff();
  SurfaceSampling s;
  s.resolution = 32;
  s.points = 500;
  s.source = "mesh";
  const PointCloud on_mesh = stored_cloud(sphere, "ball", s);
  for (Eigen::Index i = 0; i < on_mesh.rows(); ++i) REQUIRE(on_mesh.row(i).head<3>().dot(on_mesh.row(i).tail<3>()) > 0);
  s.source = "watertight";
  const PointCloud shells = stored_cloud(sphere, "ball", s);
  double outward_min = 1e9, inward_max = 0;
  long outward = 0;
  for (Eigen::Index i = 0; i < shells.rows(); ++i) {
    const double radius = shells.row(i).head<3>().norm();
    if (shells.row(i).head<3>().dot(shells.row(i).tail<3>()) > 0) {
      ++outward;
      outward_min = std::min(outward_min, radius);
    } else {
      inward_max = std::max(inward_max, radius);
    }
  }
  INFO(outward << " of " << shells.rows() << " outward; outward from radius " << outward_min << ", inward up to " << inward_max);
  CHECK(outward > shells.rows() / 2);  // the outer shell is the larger
  CHECK(outward < shells.rows());
  CHECK(inward_max < outward_min);    // outward normals exactly on the outer shell
}
