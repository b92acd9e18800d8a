// Cleaning and canonical sorting of quantized meshes.
#include <catch2/catch.hpp>

#include "core/error.hpp"
#include "data/mesh/clean.hpp"
#include "data/mesh/sort.hpp"
#include "tests/test_meshes.hpp"

using namespace meshlm;
using test::make_mesh;

TEST_CASE("clean merges, drops degenerate and duplicate faces, keeps file order", "[clean]") {
  const auto m = make_mesh({{0, 0, 0}, {1, 0, 0}, {0, 1, 0}, {0, 0, 0}, {2, 0, 0}, {9, 9, 9}, {1, 1, 0}},
                           {
                               {2, 1, 0},  // kept
                               {0, 1, 4},  // collinear: zero area
                               {3, 1, 2},  // same vertex set as the first once 3 merges into 0
                               {0, 0, 1},  // repeated vertex
                               {1, 6, 2},  // kept
                           });
  const QuantizedMesh c = clean(m);
  REQUIRE(c.faces.rows() == 2);
  REQUIRE(c.vertices.rows() == 4);  // (9,9,9) and (2,0,0) unreferenced, duplicate (0,0,0) merged
  // The first kept face keeps its vertex order: (0,1,0), (1,0,0), (0,0,0).
  CHECK(c.vertices.row(c.faces(0, 0)) == Eigen::RowVector3i(0, 1, 0));
  CHECK(c.vertices.row(c.faces(0, 1)) == Eigen::RowVector3i(1, 0, 0));
  CHECK(c.vertices.row(c.faces(0, 2)) == Eigen::RowVector3i(0, 0, 0));
  CHECK(c.vertices.row(c.faces(1, 1)) == Eigen::RowVector3i(1, 1, 0));
}

TEST_CASE("sort orders vertices by (z, y, x) and faces lexicographically", "[sort]") {
  const auto m = make_mesh({{5, 0, 1}, {0, 3, 0}, {9, 0, 0}, {1, 3, 0}}, {{0, 1, 2}, {3, 2, 1}});
  const QuantizedMesh s = sort_mesh(m);
  // Keys (z, y, x): (1,0,5) (0,3,0) (0,0,9) (0,3,1) -> order 2, 1, 3, 0.
  CHECK(s.vertices.row(0) == Eigen::RowVector3i(9, 0, 0));
  CHECK(s.vertices.row(1) == Eigen::RowVector3i(0, 3, 0));
  CHECK(s.vertices.row(2) == Eigen::RowVector3i(1, 3, 0));
  CHECK(s.vertices.row(3) == Eigen::RowVector3i(5, 0, 1));
  // Faces {0,1,2}->{3,1,0}->(0,1,3); {3,2,1}->{2,0,1}->(0,1,2).
  CHECK(s.faces.row(0) == Eigen::RowVector3i(0, 1, 2));
  CHECK(s.faces.row(1) == Eigen::RowVector3i(0, 1, 3));
}

TEST_CASE("sort axis order is configurable", "[sort]") {
  const auto m = make_mesh({{5, 0, 1}, {0, 3, 0}, {9, 0, 0}}, {{0, 1, 2}});
  const QuantizedMesh s = sort_mesh(m, parse_axis_order("xyz"));
  CHECK(s.vertices.row(0) == Eigen::RowVector3i(0, 3, 0));
  CHECK(s.vertices.row(2) == Eigen::RowVector3i(9, 0, 0));
  CHECK(parse_axis_order("zyx") == kReferenceAxisOrder);
  CHECK_THROWS_WITH(parse_axis_order("zzx"), Catch::Contains("twice"));
  CHECK_THROWS_WITH(parse_axis_order("ab"), Catch::Contains("x, y and z"));
}
