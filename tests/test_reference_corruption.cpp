#include <catch2/catch.hpp>

#include <random>

#include "data/reference_corruption.hpp"

using namespace meshlm;

namespace {

Mesh random_mesh(int vertices, int faces, std::uint64_t seed) {
  std::mt19937_64 rng(seed);
  std::uniform_real_distribution<double> u(-0.5, 0.5);
  Mesh m;
  m.vertices.resize(vertices, 3);
  for (int v = 0; v < vertices; ++v)
    for (int k = 0; k < 3; ++k) m.vertices(v, k) = u(rng);
  m.faces.resize(faces, 3);
  for (int f = 0; f < faces; ++f)
    for (int k = 0; k < 3; ++k) m.faces(f, k) = (f + k) % vertices;
  return m;
}

}  // namespace

TEST_CASE("reference corruption: a stretch scales each axis by one factor in its range and keeps every coordinate's order",
          "[data][reference]") {
  const Mesh mesh = random_mesh(40, 30, 1);
  ReferenceCorruption stretch_only{0, 0, 0, 0, 0.25};
  bool any_stretched = false;
  for (std::uint64_t seed = 0; seed < 20; ++seed) {
    std::mt19937_64 rng(seed);
    const Mesh out = corrupt_reference(mesh, rng, stretch_only);
    REQUIRE(out.faces == mesh.faces);
    for (int k = 0; k < 3; ++k) {
      const double factor = out.vertices(0, k) / mesh.vertices(0, k);
      INFO("seed " << seed << " axis " << k << " factor " << factor);
      CHECK(factor >= 1 / 1.25 - 1e-12);
      CHECK(factor <= 1.25 + 1e-12);
      if (std::abs(factor - 1) > 1e-3) any_stretched = true;
      for (Eigen::Index v = 0; v < mesh.vertices.rows(); ++v) {
        CHECK(out.vertices(v, k) == Approx(mesh.vertices(v, k) * factor).margin(1e-12));
        for (Eigen::Index w = 0; w < mesh.vertices.rows(); ++w)
          if (mesh.vertices(v, k) < mesh.vertices(w, k)) CHECK(out.vertices(v, k) < out.vertices(w, k));
      }
    }
  }
  CHECK(any_stretched);
}

TEST_CASE("reference corruption: without a stretch, the draws are those of a run that had no such setting", "[data][reference]") {
  const Mesh mesh = random_mesh(40, 60, 2);
  ReferenceCorruption plain{0.3, 0.01, 10, 0.05, 0};
  std::mt19937_64 rng(7);
  const Mesh out = corrupt_reference(mesh, rng, plain);
  // The stream a run before the setting drew, replayed: a draw per face,
  // the angle, the shift per axis, then the noise per coordinate in order.
  // y is the rotation's axis, so out.y = y + noise + shift.y exactly.
  std::mt19937_64 replay(7);
  std::uniform_real_distribution<double> u(0.0, 1.0);
  std::normal_distribution<double> noise(0.0, plain.jitter);
  long kept = 0;
  for (Eigen::Index f = 0; f < mesh.faces.rows(); ++f) kept += u(replay) >= plain.drop_faces;
  CHECK(out.faces.rows() == kept);
  u(replay);
  double shift[3];
  for (double& s : shift) s = (2 * u(replay) - 1) * plain.max_shift;
  for (Eigen::Index v = 0; v < mesh.vertices.rows(); ++v) {
    double n[3];
    for (double& x : n) x = noise(replay);
    CHECK(out.vertices(v, 1) == Approx(mesh.vertices(v, 1) + n[1] + shift[1]).margin(1e-12));
  }
  // With a stretch the same faces are dropped: the stretch is drawn after them.
  ReferenceCorruption stretched = plain;
  stretched.max_scale = 0.25;
  std::mt19937_64 again(7);
  const Mesh with = corrupt_reference(mesh, again, stretched);
  CHECK(with.faces == out.faces);
  CHECK(with.vertices != out.vertices);
}
