// eval --retrieval-fit stretch (and stretch-snap): a retrieved mesh stretched per axis toward
// the input cloud, and the file that hands the stretched meshes to the
// loader as references.
#include <catch2/catch.hpp>

#include <cmath>

#include "data/dataset.hpp"
#include "data/io/load_quantized.hpp"
#include "data/mesh/quantize.hpp"
#include "data/mesh/surface_sampling.hpp"
#include "data/mesh/point_index.hpp"
#include "eval/shown_mesh.hpp"
#include "eval/snap_fit.hpp"
#include "eval/stretch_fit.hpp"
#include "tests/temp_dir.hpp"
#include "tests/test_assets.hpp"

using namespace meshlm;
using test::TempDir;

namespace {

Mesh unit_box(const Mesh& m) { return dequantize(quantize_and_clean(m, 128, "test mesh")); }

Mesh scaled(Mesh m, double x, double y, double z) {
  m.vertices.col(0) *= x;
  m.vertices.col(1) *= y;
  m.vertices.col(2) *= z;
  return m;
}

}  // namespace

TEST_CASE("stretch fit: a relative of other proportions is stretched back toward the cloud", "[retrieval][stretch]") {
  const Mesh truth = unit_box(scaled(test::icosphere(), 1.0, 1.3, 0.8));
  const PointCloud cloud = sample_surface(truth, 2048, 3);
  const Mesh relative = unit_box(test::icosphere());
  StretchFitOptions o;
  o.max_scale = 0.5;
  const StretchFit fit = fit_stretch(relative, cloud, o, "relative");
  INFO(fit.factors.transpose() << ", score " << fit.score << ", unstretched " << fit.unstretched_score);
  CHECK(fit.score < 0.6 * fit.unstretched_score);
  // Only the ratios count: the unit box undoes a stretch equal on all axes.
  CHECK(fit.factors(1) / fit.factors(0) == Approx(1.3).epsilon(0.05));
  CHECK(fit.factors(2) / fit.factors(0) == Approx(0.8).epsilon(0.05));
  for (int k = 0; k < 3; ++k) CHECK((fit.factors(k) >= 1 / 1.5 - 1e-9 && fit.factors(k) <= 1.5 + 1e-9));
  CHECK(fit.mesh.vertices.isApprox(dequantize(fit.quantized).vertices));
  CHECK(fit.evaluations <= o.max_evaluations + 1);

  SECTION("the mesh the cloud came from keeps its proportions") {
    const StretchFit self = fit_stretch(truth, cloud, o, "truth");
    CHECK(self.score <= self.unstretched_score);
    CHECK(self.factors(1) / self.factors(0) == Approx(1.0).epsilon(0.03));
    CHECK(self.factors(2) / self.factors(0) == Approx(1.0).epsilon(0.03));
  }
  SECTION("a narrow range bounds the factors, and the fit still does no worse than none") {
    o.max_scale = 0.1;
    const StretchFit narrow = fit_stretch(relative, cloud, o, "relative");
    for (int k = 0; k < 3; ++k) CHECK((narrow.factors(k) >= 1 / 1.1 - 1e-9 && narrow.factors(k) <= 1.1 + 1e-9));
    CHECK(narrow.score <= narrow.unstretched_score);
    CHECK(narrow.score > fit.score);
  }
  SECTION("bad input is refused by name") {
    o.max_scale = 0;
    CHECK_THROWS_WITH(fit_stretch(relative, cloud, o, "relative"), Catch::Contains("max_scale"));
    o.max_scale = 0.5;
    CHECK_THROWS_WITH(fit_stretch(Mesh{}, cloud, o, "empty.obj"), Catch::Contains("empty.obj"));
    CHECK_THROWS_WITH(fit_stretch(relative, PointCloud(), o, "relative"), Catch::Contains("cloud"));
  }
}

TEST_CASE("stretch fit: the references file gives the loader back the bins the model was shown", "[retrieval][stretch]") {
  TempDir dir;
  std::vector<ShownMesh> shown;
  for (int i = 0; i < 3; ++i) {
    const Mesh truth = unit_box(scaled(i % 2 ? test::cube() : test::icosphere(), 1.0, 0.7 + 0.2 * i, 1.1));
    const StretchFit fit = fit_stretch(unit_box(test::icosphere()), sample_surface(truth, 1024, i), {}, "relative");
    ShownMesh s;
    s.index = i;
    s.uid = "train-" + std::to_string(i);
    s.quantized = fit.quantized;
    s.mesh = fit.mesh;
    s.fitted = true;
    shown.push_back(s);
  }
  DatasetLayout layout;
  layout.sampling.points = 256;
  const std::string path = dir.path("references.h5");
  write_shown_meshes(path, shown, {fitted_uid("train-0", 0), fitted_uid("train-1", 1), fitted_uid("train-2", 2)}, layout);
  const DatasetReader reader(path);
  REQUIRE(reader.size() == 3);
  for (long i = 0; i < 3; ++i) {
    const DatasetRecord r = reader.read(i);
    CHECK(r.uid == fitted_uid(shown[i].uid, i));
    const QuantizedMesh again = quantize_and_clean(r.mesh, 128, r.uid);
    CHECK(again.vertices == shown[i].quantized.vertices);
    CHECK(again.faces == shown[i].quantized.faces);
  }
}

TEST_CASE("snap fit: vertices far from the cloud move onto it, the rest and the faces stay", "[retrieval][stretch]") {
  const Mesh truth = unit_box(test::icosphere());
  const PointCloud cloud = sample_surface(truth, 4096, 5);
  Mesh displaced = truth;
  displaced.vertices.row(0) *= 1.3;  // pushed off the surface, 0.1 or more away
  const Eigen::RowVector3d home = truth.vertices.row(0);
  SnapFitOptions o;
  o.max_distance = 0.01;
  const Mesh snapped = snap_to_cloud(displaced, cloud, o);
  const Points3 points = cloud.leftCols<3>();
  const PointIndex index(points);
  CHECK(snapped.faces == displaced.faces);
  CHECK((snapped.vertices.row(0) - home).norm() < 0.05);
  CHECK((displaced.vertices.row(0) - home).norm() > 0.1);
  auto to_cloud = [&](const Mesh& m, Eigen::Index v) {
    const Eigen::RowVector3f p = m.vertices.row(v).cast<float>();
    return index.nearest(p(0), p(1), p(2)).distance;
  };
  for (Eigen::Index v = 0; v < displaced.vertices.rows(); ++v) {
    const double before = to_cloud(displaced, v), after = to_cloud(snapped, v);
    INFO("vertex " << v << ": " << before << " -> " << after);
    if (before <= o.max_distance)
      CHECK(snapped.vertices.row(v) == displaced.vertices.row(v));
    else
      CHECK(after == Approx(0.0).margin(1e-6));
  }
  SECTION("bad input is refused by name") {
    CHECK_THROWS_WITH(snap_to_cloud(displaced, PointCloud(), o), Catch::Contains("cloud"));
    o.max_distance = -1;
    CHECK_THROWS_WITH(snap_to_cloud(displaced, cloud, o), Catch::Contains("max_distance"));
  }
}
