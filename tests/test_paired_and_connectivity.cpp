// Issue 38, part 1: per-shape paired comparisons (with retrieval and between
// eval folders), CD split into its two directions, and the connectivity
// shares of a mesh, on cases whose answers are known by hand.
#include <catch2/catch.hpp>

#include <cmath>
#include <limits>
#include <random>

#include "core/csv_table.hpp"
#include "data/mesh/mesh_connectivity.hpp"
#include "data/mesh/surface_sampling.hpp"
#include "eval/bootstrap.hpp"
#include "eval/metrics.hpp"
#include "eval/summary_compare.hpp"
#include "tests/temp_dir.hpp"

using namespace meshlm;
using test::TempDir;

namespace {

const double kNan = std::numeric_limits<double>::quiet_NaN();

Mesh mesh_of(std::vector<std::array<double, 3>> v, std::vector<std::array<int, 3>> f) {
  Mesh m;
  m.vertices.resize(static_cast<Eigen::Index>(v.size()), 3);
  for (std::size_t i = 0; i < v.size(); ++i)
    for (int c = 0; c < 3; ++c) m.vertices(static_cast<Eigen::Index>(i), c) = v[i][c];
  m.faces.resize(static_cast<Eigen::Index>(f.size()), 3);
  for (std::size_t i = 0; i < f.size(); ++i)
    for (int c = 0; c < 3; ++c) m.faces(static_cast<Eigen::Index>(i), c) = f[i][c];
  return m;
}

}  // namespace

TEST_CASE("paired difference: a row that wins on every shape, a row equal to retrieval, failures", "[metrics][paired]") {
  const std::vector<double> retrieval = {0.10, 0.30, 0.05, 0.20};
  SECTION("every shape 0.01 nearer: the difference is -0.01 in every resample") {
    std::vector<double> row;
    for (double r : retrieval) row.push_back(r - 0.01);
    const PairedDifference p = paired_difference(row, retrieval);
    CHECK(p.wins == 4);
    CHECK(p.shapes == 4);
    CHECK(p.difference.n == 4);
    CHECK(p.difference.mean == Approx(-0.01));
    CHECK(p.difference.lo == Approx(-0.01));
    CHECK(p.difference.hi == Approx(-0.01));
  }
  SECTION("equal to retrieval: no win, difference 0 exactly") {
    const PairedDifference p = paired_difference(retrieval, retrieval);
    CHECK(p.wins == 0);
    CHECK(p.difference.mean == 0.0);
    CHECK(p.difference.lo == 0.0);
    CHECK(p.difference.hi == 0.0);
  }
  SECTION("differences 1, 2, 3; a shape without a generation is neither paired nor a win") {
    const PairedDifference p = paired_difference({1, 2, 3, kNan}, {0, 0, 0, 5});
    CHECK(p.shapes == 4);
    CHECK(p.difference.n == 3);
    CHECK(p.wins == 0);
    CHECK(p.difference.mean == Approx(2.0));
    CHECK(p.difference.lo >= 1.0);
    CHECK(p.difference.hi <= 3.0);
    CHECK(p.difference.lo < 2.0);
    CHECK(p.difference.hi > 2.0);
  }
  SECTION("against a row that has no mesh for a shape, a mesh wins it") {
    const PairedDifference p = paired_difference({0.5, 0.1}, {kNan, 0.2});
    CHECK(p.wins == 2);
    CHECK(p.difference.n == 1);
  }
  CHECK_THROWS_WITH(paired_difference({1, 2}, {1}), Catch::Contains("2 values against 1"));
}

TEST_CASE("paired difference separates rows whose unpaired intervals overlap", "[metrics][paired]") {
  // Shapes differ a lot in difficulty (sd 0.05), the row is 0.005 better on
  // each up to small noise: only pairing sees it.
  std::mt19937_64 rng(3);
  std::normal_distribution<double> hardness(0.15, 0.05), noise(0, 0.002);
  std::vector<double> retrieval, row;
  for (int i = 0; i < 64; ++i) {
    retrieval.push_back(hardness(rng));
    row.push_back(retrieval.back() - 0.005 + noise(rng));
  }
  CHECK_FALSE(intervals_separate(bootstrap_mean(row), bootstrap_mean(retrieval)));
  const PairedDifference p = paired_difference(row, retrieval);
  CHECK(p.difference.hi < 0);
  CHECK(p.difference.lo > -0.01);
  CHECK(p.wins >= 60);
}

TEST_CASE("CD split: strays raise precision only, a missing part completeness only", "[metrics][paired]") {
  MetricOptions o;
  o.samples = 4000;
  const Mesh square = mesh_of({{-0.4, -0.4, 0}, {0.4, -0.4, 0}, {0.4, 0.4, 0}, {-0.4, 0.4, 0}}, {{0, 1, 2}, {0, 2, 3}});
  const PointCloud truth = sample_surface(square, o.samples, 1);
  // A generation with a stray quarter of its samples 0.3 above the square.
  PointCloud strays = truth;
  for (Eigen::Index i = 0; i < strays.rows(); i += 4) strays(i, 2) = 0.3f;
  const MeshMetrics s = compare_samples(strays, truth, o);
  CHECK(s.cd_precision == Approx(0.25 * 0.3).epsilon(0.05));
  CHECK(s.cd_completeness < 0.01);
  CHECK(s.cd == Approx(s.cd_precision + s.cd_completeness));
  // A generation that covers only one triangle: the other half is missing.
  const PointCloud half = sample_surface(mesh_of({{-0.4, -0.4, 0}, {0.4, -0.4, 0}, {0.4, 0.4, 0}}, {{0, 1, 2}}), o.samples, 2);
  const MeshMetrics h = compare_samples(half, truth, o);
  CHECK(h.cd_precision < 0.01);
  CHECK(h.cd_completeness > 0.05);
  CHECK(h.cd == Approx(h.cd_precision + h.cd_completeness));
}

TEST_CASE("connectivity: boundary edges and near misses on hand-made meshes", "[metrics][connectivity]") {
  const Mesh tetrahedron = mesh_of({{0, 0, 0}, {1, 0, 0}, {0, 1, 0}, {0, 0, 1}}, {{0, 2, 1}, {0, 1, 3}, {0, 3, 2}, {1, 2, 3}});
  CHECK(boundary_edge_share(tetrahedron.faces) == 0.0);
  // Two triangles sharing an edge: 5 edges, 4 on the boundary.
  const Mesh pair = mesh_of({{0, 0, 0}, {1, 0, 0}, {1, 1, 0}, {0, 1, 0}}, {{0, 1, 2}, {0, 2, 3}});
  CHECK(boundary_edge_share(pair.faces) == Approx(0.8));
  // The same two as a soup: the shared corners written twice, no shared edge.
  const Mesh soup = mesh_of({{0, 0, 0}, {1, 0, 0}, {1, 1, 0}, {0, 0, 0}, {1, 1, 0}, {0, 1, 0}}, {{0, 1, 2}, {3, 4, 5}});
  CHECK(boundary_edge_share(soup.faces) == 1.0);
  CHECK(std::isnan(boundary_edge_share(Faces(0, 3))));
  // Near misses at 128 bins: one bin apart along an axis counts, a diagonal
  // step (sqrt(2) bins) and two bins do not; a duplicate counts.
  const double b = 1.0 / 128;
  Mesh grid = mesh_of({{0, 0, 0}, {b, 0, 0}, {0.25, 0.25, 0.25}, {0.25 + b, 0.25 + b, 0.25}, {-0.3, 0, 0}, {-0.3 + 2 * b, 0, 0}},
                      {{0, 1, 2}});
  CHECK(near_miss_share(grid, 128) == Approx(2.0 / 6));
  CHECK(near_miss_share(soup, 128) == Approx(4.0 / 6));  // the four copies of the two shared corners
  CHECK(near_miss_share(pair, 128) == 0.0);
  CHECK(near_miss_share(grid, 64) == Approx(6.0 / 6));  // at 64 bins every step here is within one bin
  CHECK_THROWS_WITH(near_miss_share(grid, 0), Catch::Contains("bins must be positive"));
}

TEST_CASE("CsvTable: quoted fields, columns by name, errors name the file", "[core][csv]") {
  const CsvTable t = CsvTable::from_text("uid,cd,note\na,0.5,\"x, \"\"y\"\"\"\nb,,plain\n", "s.csv");
  REQUIRE(t.rows() == 2);
  CHECK(t.at(0, "note") == "x, \"y\"");
  CHECK(t.number(0, "cd") == 0.5);
  CHECK(std::isnan(t.number(1, "cd")));
  CHECK(std::isnan(t.number(1, "note")));
  CHECK(t.has_column("uid"));
  CHECK_THROWS_WITH(t.at(0, "missing"), Catch::Contains("s.csv: no column 'missing'"));
  CHECK_THROWS_WITH(CsvTable::from_text("a,b\n1\n", "bad.csv"), Catch::Contains("bad.csv: record 2 has 1 fields"));
  CHECK_THROWS_WITH(CsvTable::from_file("/nonexistent/x.csv"), Catch::Contains("/nonexistent/x.csv"));
}

TEST_CASE("compare: rows paired per shape with their retrieval and with the first row", "[eval][paired]") {
  TempDir dir;
  // Two evaluations of the same three shapes; B is nearer than A on two of
  // them by 0.01 and has no mesh for the third.
  const std::string header = "uid,decoded,cd\n";
  dir.file("a/samples.csv", header + "s0,1,0.05\ns1,1,0.07\ns2,1,0.09\n");
  dir.file("b/samples.csv", header + "s0,1,0.04\ns1,1,0.06\ns2,0,\n");
  dir.file("c/samples.csv", header + "t0,1,0.04\n");
  const std::string summary =
      "{\"cd\": 0.07, \"samples\": 3, \"retrieval\": {\"cd\": 0.06, \"paired\": {\"cd_difference\": 0.01, \"ci95\": [0.005, 0.02], "
      "\"n\": 3, \"wins\": 1, \"shapes\": 3}}}";
  dir.file("a/summary.json", summary);
  dir.file("b/summary.json", "{\"cd\": 0.05, \"samples\": 3}");
  dir.file("c/summary.json", "{\"cd\": 0.04, \"samples\": 1}");
  const std::string table = compare_evaluations({{"A", dir.path("a")}, {"B", dir.path("b")}, {"C", dir.path("c")}});
  INFO(table);
  CHECK_THAT(table, Catch::Contains("| A | its retrieval | 1 of 3 | 1.000 [0.500, 2.000] | 3 |"));
  // B against A: differences -0.01 and -0.01 on the two shapes both have.
  CHECK_THAT(table, Catch::Contains("| B | A | 2 of 3 | -1.000 [-1.000, -1.000] | 2 |"));
  CHECK_THAT(table, Catch::Contains("| C | A | not paired: other shapes |"));
}
