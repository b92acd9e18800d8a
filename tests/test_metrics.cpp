// The evaluation metrics on cases with known answers.
#include <catch2/catch.hpp>

#include <cmath>

#include "eval/metrics.hpp"
#include "tests/test_assets.hpp"

using namespace meshlm;
using test::cube;
using test::square;

namespace {

// Distance from a point on the cube's surface to its nearest cube edge.
double distance_to_cube_edge(double x, double y, double z) {
  const double h = 0.5;
  const double a[3] = {std::abs(x), std::abs(y), std::abs(z)};
  // On a face the point has one coordinate at +-h; the nearest edge is where
  // one of the other two reaches h as well.
  double best = 1e9;
  for (int face = 0; face < 3; ++face) {
    if (std::abs(a[face] - h) > 1e-5) continue;
    for (int other = 0; other < 3; ++other)
      if (other != face) best = std::min(best, h - a[other]);
  }
  return best;
}

}  // namespace

TEST_CASE("identical samples give CD 0, ECD 0 and NC 1", "[metrics]") {
  MetricOptions o;
  o.samples = 4000;
  const PointCloud a = sample_surface(cube(), o.samples, 7);
  const MeshMetrics m = compare_samples(a, a, o);
  CHECK(m.cd == 0.0);
  CHECK(m.ecd == 0.0);
  CHECK(m.nc == Approx(1.0).epsilon(1e-6));
  CHECK(m.edge_samples_a > 0);
}

TEST_CASE("a copy shifted along its normal gives CD = 2 x shift", "[metrics]") {
  MetricOptions o;
  o.samples = 2000;
  PointCloud a = sample_surface(square(), o.samples, 3);
  PointCloud b = a;
  const double shift = 0.003;
  b.col(2).array() += static_cast<float>(shift);
  const MeshMetrics m = compare_samples(a, b, o);
  CHECK(m.cd == Approx(2 * shift).epsilon(1e-4));
  CHECK(m.nc == Approx(1.0).epsilon(1e-6));
  CHECK(m.edge_samples_a == 0);  // a flat square has no sharp edge
  CHECK(m.ecd == 0.0);
}

TEST_CASE("a cube's edge samples lie on its edges, at the expected rate", "[metrics]") {
  MetricOptions o;
  o.samples = 10000;
  const double r = o.edge_radius();
  CHECK(r == Approx(0.004 * std::sqrt(10.0)).epsilon(1e-9));
  const PointCloud c = sample_surface(cube(), o.samples, 11);
  const auto edges = edge_samples(c, r, o.cos_threshold);
  REQUIRE(!edges.empty());
  std::vector<bool> is_edge(static_cast<std::size_t>(c.rows()), false);
  for (Eigen::Index i : edges) {
    is_edge[static_cast<std::size_t>(i)] = true;
    CHECK(distance_to_cube_edge(c(i, 0), c(i, 1), c(i, 2)) <= r + 1e-6);  // never far from an edge
  }
  long near = 0, near_found = 0;
  for (Eigen::Index i = 0; i < c.rows(); ++i) {
    if (distance_to_cube_edge(c(i, 0), c(i, 1), c(i, 2)) < 0.3 * r) {
      ++near;
      near_found += is_edge[static_cast<std::size_t>(i)];
    }
  }
  REQUIRE(near > 20);
  // Right at an edge the other face's half-disc of radius r holds on average
  // pi r^2 / 2 x N / 6 = 0.42 samples at any N (r scales with 1/sqrt(N)), so
  // about 1 - exp(-0.42) = 34% of such samples have a partner to be found by.
  const double found = static_cast<double>(near_found) / static_cast<double>(near);
  CHECK(found > 0.2);
  CHECK(found < 0.5);
}

TEST_CASE("the sampling floor of a unit cube at 10K samples is near the paper's values", "[metrics]") {
  MetricOptions o;  // 10K samples
  const MeshMetrics floor = sampling_floor(cube(), o);
  // About half the mean spacing each way, sqrt(6 / 10000) / 2 ~ 0.012.
  CHECK(floor.cd * 100 > 2.0);
  CHECK(floor.cd * 100 < 3.0);
  CHECK(std::isfinite(floor.ecd));
  CHECK(floor.ecd > floor.cd);  // edge samples are sparser than the surface
  CHECK(floor.nc > 0.95);
}

TEST_CASE("compare_meshes: a sphere against a cube is far, against itself near the floor", "[metrics]") {
  MetricOptions o;
  o.samples = 3000;
  Mesh sphere = test::icosphere();
  sphere.vertices *= 0.5;
  const MeshMetrics self = compare_meshes(sphere, sphere, o);
  const MeshMetrics other = compare_meshes(sphere, cube(), o);
  CHECK(other.cd > 3 * self.cd);
  CHECK(other.nc < self.nc);
  Mesh empty;
  CHECK_THROWS_WITH(compare_meshes(empty, sphere, o), Catch::Contains("no faces"));
}
