// Occupancy labels against shapes whose inside is known exactly, their
// storage in the dataset (schema 2), the loader moving queries with the
// cloud, and the one path from a mesh file to the encoder's input.
#include <H5Cpp.h>

#include <Eigen/Geometry>
#include <Eigen/QR>

#include <catch2/catch.hpp>

#include <filesystem>
#include <random>

#include "data/dataset.hpp"
#include "data/io/mesh_io.hpp"
#include "data/loader.hpp"
#include "data/mesh/surface_sampling.hpp"
#include "data/mesh/watertight.hpp"
#include "data/prepare/prepare.hpp"
#include "tests/sphere_assets.hpp"
#include "tests/temp_dir.hpp"
#include "tests/test_assets.hpp"

using namespace meshlm;
using test::TempDir;

namespace {

// Signed distance-like value of a convex mesh with outward faces: the
// largest plane distance. Inside it is minus the distance to the boundary;
// outside it is at most the distance, so "> t" there means farther than t.
double convex_plane_distance(const Mesh& m, const Eigen::Vector3d& x) {
  double best = -1e300;
  for (Eigen::Index f = 0; f < m.faces.rows(); ++f) {
    const Eigen::Vector3d a = m.vertices.row(m.faces(f, 0)), b = m.vertices.row(m.faces(f, 1)), c = m.vertices.row(m.faces(f, 2));
    const Eigen::Vector3d n = (b - a).cross(c - a).normalized();
    best = std::max(best, n.dot(x - a));
  }
  return best;
}

QueryPoints random_points(int n, double box, unsigned seed) {
  std::mt19937 rng(seed);
  std::uniform_real_distribution<double> u(-box, box);
  QueryPoints q(n, 3);
  for (int i = 0; i < n; ++i)
    for (int c = 0; c < 3; ++c) q(i, c) = static_cast<float>(u(rng));
  return q;
}

// Inside exactly where the convex shape grown by the iso distance is, for
// every point more than two voxels from that boundary.
void check_convex_labels(const Mesh& shape, int resolution) {
  const WatertightVolume volume(shape, resolution);
  const QueryPoints q = random_points(6000, 0.55, 7);
  const std::vector<std::uint8_t> labels = volume.inside(q);
  const double margin = 2 * volume.voxel_size(), iso = volume.iso_distance();
  long inside = 0, outside = 0;
  for (Eigen::Index i = 0; i < q.rows(); ++i) {
    const double d = convex_plane_distance(shape, q.row(i).transpose().cast<double>());
    INFO("point " << q.row(i) << ", plane distance " << d);
    if (d < -margin) {
      CHECK(labels[static_cast<std::size_t>(i)] == 1);
      ++inside;
    } else if (d > iso + margin) {
      CHECK(labels[static_cast<std::size_t>(i)] == 0);
      ++outside;
    }
  }
  CHECK(inside > 300);   // both sides were tested
  CHECK(outside > 300);
}

}  // namespace

TEST_CASE("occupancy labels: a sphere, inside and outside exact away from the surface", "[occupancy]") {
  Mesh sphere = test::icosphere();
  sphere.vertices *= 0.45 / sphere.vertices.rowwise().norm().maxCoeff();
  check_convex_labels(sphere, 64);
}

TEST_CASE("occupancy labels: a box, inside and outside exact away from the surface", "[occupancy]") {
  Mesh box = test::cube(0.8);
  box.vertices.col(1) *= 0.5;  // not a cube: the frame is not symmetric
  check_convex_labels(box, 48);
}

TEST_CASE("occupancy labels: an open square is a thin shell, outside away from it", "[occupancy]") {
  const Mesh square = test::square();
  const WatertightVolume volume(square, 64);
  QueryPoints q(4, 3);
  q << 0, 0, 0.2f, 0.1f, -0.1f, -0.3f, 0, 0, 0, 0.2f, 0.2f, 0.001f;
  const std::vector<std::uint8_t> labels = volume.inside(q);
  CHECK(labels == std::vector<std::uint8_t>{0, 0, 1, 1});
  // Beyond the grid: outside.
  QueryPoints far(1, 3);
  far << 5, 5, 5;
  CHECK(volume.inside(far) == std::vector<std::uint8_t>{0});
}

TEST_CASE("occupancy samples: seeded, uniform then near, near points close to the surface", "[occupancy]") {
  Mesh sphere = test::icosphere();
  sphere.vertices *= 0.5 / sphere.vertices.rowwise().norm().maxCoeff();
  const WatertightVolume volume(sphere, 32);
  const Mesh surface = volume.surface();
  OccupancySampling o;
  o.uniform = 500;
  o.near = 300;
  const OccupancySamples a = sample_occupancy(volume, surface, "ball", o, 0);
  const OccupancySamples b = sample_occupancy(volume, surface, "ball", o, 0);
  const OccupancySamples c = sample_occupancy(volume, surface, "ball", o, 1);
  REQUIRE(a.points.rows() == 800);
  CHECK(a.points == b.points);
  CHECK(a.labels == b.labels);
  CHECK(a.points != c.points);
  CHECK(a.points.topRows(500).cwiseAbs().maxCoeff() <= 0.55f);
  // Near points: within a few sigma (0.01) of the watertight surface, which
  // lies between the polyhedron's inradius (0.47) and 0.5, grown by the iso distance.
  for (Eigen::Index i = 500; i < 800; ++i) {
    const double norm = a.points.row(i).norm();
    CHECK(norm > 0.45 - 0.05);
    CHECK(norm < 0.5 + volume.iso_distance() + 0.05);
  }
  long inside_near = 0;
  for (int i = 500; i < 800; ++i) inside_near += a.labels[static_cast<std::size_t>(i)];
  CHECK(inside_near > 60);  // the near band straddles the surface
  CHECK(inside_near < 240);
}

namespace {

std::string prepare_spheres(const TempDir& dir, bool occupancy) {
  PrepareConfig c;
  c.inputs = {test::write_squashed_spheres(dir, 4, 0.5, 0.1)};
  c.output = dir.path("data");
  c.sdf_resolution = 32;
  c.sdf_threshold = 0.2;
  c.points = 300;
  c.occupancy_enabled = occupancy;
  c.occupancy.uniform = 100;
  c.occupancy.near = 60;
  c.eval_size = 0;
  c.progress = false;
  c.seed = 5;
  run_prepare(c);
  return dir.path("data/train.h5");
}

}  // namespace

TEST_CASE("dataset schema 2: occupancy and sampling settings stored, labels those of the watertight volume", "[occupancy][prepare]") {
  TempDir dir;
  const DatasetReader reader(prepare_spheres(dir, true));
  REQUIRE(reader.size() == 4);
  const DatasetLayout& l = reader.layout();
  CHECK(l.sampling.source == "watertight");
  CHECK(l.sampling.resolution == 32);
  CHECK(l.sampling.points == 300);
  CHECK(l.sampling.seed == 5);
  CHECK(l.occupancy_per_mesh() == 160);
  CHECK(l.occupancy.uniform == 100);
  reader.verify();
  for (long i = 0; i < reader.size(); ++i) {
    const DatasetRecord r = reader.read(i);
    REQUIRE(r.occupancy.points.rows() == 160);
    // The labels are the volume's answers for the stored coordinates.
    const WatertightVolume volume(r.mesh, 32);
    const std::vector<std::uint8_t> again = volume.inside(r.occupancy.points);
    long differ = 0;
    for (std::size_t k = 0; k < again.size(); ++k) differ += again[k] != r.occupancy.labels[k];
    // The stored mesh is float32 of the float64 one: a point on the surface may flip.
    CHECK(differ <= 2);
  }
}

TEST_CASE("prepare: data.occupancy.resolution labels from its own grid, which a coarse grid fattens", "[occupancy][prepare]") {
  // An open square: at a fine grid a thin shell, at a coarse one a thicker slab.
  TempDir dir;
  dir.file("assets/.keep", "");
  Mesh plate = test::square();
  plate.vertices.col(2).setZero();
  write_obj(dir.path("assets/plate.obj"), plate);
  auto inside_share = [&](int resolution) {
    PrepareConfig c;
    c.inputs = {dir.path("assets")};
    c.output = dir.path("data" + std::to_string(resolution));
    c.sdf_enabled = false;
    c.sdf_resolution = 64;
    c.min_faces = 1;
    c.min_vertex_ratio = 0;
    c.max_vertex_ratio = 3;
    c.points = 64;
    c.occupancy.uniform = 4000;
    c.occupancy.near = 10;
    c.occupancy.resolution = resolution;
    c.eval_size = 0;
    c.progress = false;
    run_prepare(c);
    const DatasetReader reader(dir.path("data" + std::to_string(resolution) + "/train.h5"));
    CHECK(reader.layout().occupancy.resolution == resolution);
    const DatasetRecord r = reader.read(0);
    double inside = 0;
    for (int i = 0; i < 4000; ++i) inside += r.occupancy.labels[static_cast<std::size_t>(i)];
    return inside / 4000;
  };
  const double fine = inside_share(0), coarse = inside_share(16);
  INFO("fine " << fine << ", coarse " << coarse);
  CHECK(fine > 0);
  CHECK(coarse > 2.5 * fine);  // the slab is 4x thicker (2/16 vs 2/64 of the grid)
}

TEST_CASE("dataset: prepared without occupancy, the loader's occupancy mode names the file", "[occupancy][prepare]") {
  TempDir dir;
  const std::string train = prepare_spheres(dir, false);
  const DatasetReader reader(train);
  CHECK(reader.layout().occupancy_per_mesh() == 0);
  CHECK(reader.read(0).occupancy.labels.empty());
  LoaderConfig lc;
  lc.occupancy = true;
  const Loader loader(train, lc);
  Sample s;
  CHECK_THROWS_WITH(loader.make_sample(0, 0, &s), Catch::Contains(train) && Catch::Contains("no occupancy samples"));
}

TEST_CASE("dataset: a schema 1 file is refused with the command that rebuilds it", "[occupancy][prepare]") {
  TempDir dir;
  const std::string path = dir.path("old.h5");
  {
    H5::H5File f(path, H5F_ACC_TRUNC);
    const int one = 1;
    f.createAttribute("meshlm_schema", H5::PredType::STD_I32LE, H5::DataSpace(H5S_SCALAR)).write(H5::PredType::NATIVE_INT, &one);
  }
  CHECK_THROWS_WITH(DatasetReader(path), Catch::Contains(path) && Catch::Contains("schema version 1") &&
                                             Catch::Contains("meshlm prepare"));
}

TEST_CASE("loader: occupancy queries move with the cloud (same augmentation, same encoder frame)", "[occupancy][loader]") {
  TempDir dir;
  const std::string train = prepare_spheres(dir, true);
  const DatasetReader reader(train);
  LoaderConfig lc;
  lc.occupancy = true;
  lc.augment = true;
  lc.rotate = true;
  const Loader loader(train, lc);
  for (long i = 0; i < reader.size(); ++i) {
    Sample s;
    REQUIRE(loader.make_sample(i, 3, &s));
    const DatasetRecord r = reader.read(i);
    REQUIRE(s.queries.rows() == r.occupancy.points.rows());
    CHECK(s.labels == r.occupancy.labels);
    CHECK(s.uniform_queries == 100);
    CHECK(s.encoded.tokens.empty());  // pretraining does not tokenize
    // An affine map carries the stored cloud onto the fed one; the same map
    // must carry the stored queries onto the fed queries. Fit it on the cloud.
    const Eigen::Index n = r.points.rows();
    Eigen::MatrixXd a(n, 4), b(n, 3);
    a << r.points.leftCols<3>().cast<double>(), Eigen::VectorXd::Ones(n);
    b = s.points.leftCols<3>().cast<double>();
    const Eigen::MatrixXd map = a.colPivHouseholderQr().solve(b);
    Eigen::MatrixXd qa(r.occupancy.points.rows(), 4);
    qa << r.occupancy.points.cast<double>(), Eigen::VectorXd::Ones(r.occupancy.points.rows());
    const Eigen::MatrixXd predicted = qa * map;
    CHECK((predicted - s.queries.cast<double>()).cwiseAbs().maxCoeff() < 1e-4);
    // And the map is not the identity: the augmentation did move them.
    CHECK((s.queries - r.occupancy.points).cwiseAbs().maxCoeff() > 1e-2f);
  }
}

TEST_CASE("loader: a seeded subset of the queries per epoch, half uniform, half near", "[occupancy][loader]") {
  TempDir dir;
  const std::string train = prepare_spheres(dir, true);
  const DatasetReader reader(train);
  LoaderConfig lc;
  lc.occupancy = true;
  lc.augment = false;
  lc.occupancy_queries = 40;
  const Loader loader(train, lc), again(train, lc);
  Sample a, b, c;
  REQUIRE(loader.make_sample(0, 0, &a));
  REQUIRE(again.make_sample(0, 0, &b));
  REQUIRE(loader.make_sample(0, 1, &c));
  REQUIRE(a.queries.rows() == 40);
  CHECK(a.uniform_queries == 20);
  CHECK(a.queries == b.queries);  // a rerun takes the same subset
  CHECK(a.queries != c.queries);  // another epoch another one
  // Each taken query keeps its own label: find it among the stored ones.
  lc.occupancy_queries = 0;
  const Loader whole(train, lc);
  Sample all;
  REQUIRE(whole.make_sample(0, 0, &all));
  for (Eigen::Index k = 0; k < a.queries.rows(); ++k) {
    Eigen::Index found = -1;
    for (Eigen::Index i = 0; i < all.queries.rows() && found < 0; ++i)
      if (all.queries.row(i) == a.queries.row(k)) found = i;
    REQUIRE(found >= 0);
    CHECK(a.labels[static_cast<std::size_t>(k)] == all.labels[static_cast<std::size_t>(found)]);
    CHECK((k < 20) == (found < all.uniform_queries));  // uniform ones first
  }
}

TEST_CASE("encoder input from a mesh file: exactly the points training fed for it", "[occupancy][points]") {
  TempDir dir;
  const std::string train = prepare_spheres(dir, true);
  const DatasetReader reader(train);
  const SurfaceSampling sampling = reader.layout().sampling;
  for (long i = 0; i < reader.size(); ++i) {
    const DatasetRecord r = reader.read(i);
    for (int count : {64, 0}) {
      const PointCloud from_file = encoder_input_from_mesh(load_mesh(r.source), r.uid, sampling, count);
      const PointCloud trained = encoder_points(r.points, count);
      REQUIRE(from_file.rows() == trained.rows());
      CHECK(from_file == trained);  // bit for bit
    }
    // Another seed or surface would feed other points.
    SurfaceSampling other = sampling;
    other.seed += 1;
    CHECK(encoder_input_from_mesh(load_mesh(r.source), r.uid, other, 64) != encoder_points(r.points, 64));
    other = sampling;
    other.source = "mesh";
    CHECK(encoder_input_from_mesh(load_mesh(r.source), r.uid, other, 64) != encoder_points(r.points, 64));
  }
}

TEST_CASE("prepare: two files with one stem are two assets, each with its own journal", "[prepare]") {
  TempDir dir;
  dir.file("assets/.keep", "");
  Mesh a = test::icosphere(), b = test::icosphere();
  b.vertices.col(0) *= 0.5;
  write_obj(dir.path("assets/twin.obj"), a);
  write_mesh(dir.path("assets/twin.ply"), b);
  PrepareConfig c;
  c.inputs = {dir.path("assets")};
  c.output = dir.path("data");
  c.sdf_enabled = false;
  c.occupancy_enabled = false;
  c.points_source = "mesh";
  c.points = 64;
  c.eval_size = 0;
  c.workers = 2;
  c.progress = false;
  const PrepareReport r = run_prepare(c);
  CHECK(r.kept == 2);
  long journals = 0;
  for (const auto& e : std::filesystem::directory_iterator(dir.path("data/work")))
    journals += e.path().extension() == ".result";
  CHECK(journals == 2);  // one name for both raced on its temporary file
}
