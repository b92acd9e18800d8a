// Normalization and quantization against hand-computed values.
#include <catch2/catch.hpp>

#include "core/error.hpp"
#include "data/mesh/quantize.hpp"

using namespace meshlm;

namespace {
Mesh line_mesh(const std::vector<double>& xs) {
  Mesh m;
  m.vertices = Vertices::Zero(static_cast<Eigen::Index>(xs.size()), 3);
  for (std::size_t i = 0; i < xs.size(); ++i) m.vertices(i, 0) = xs[i];
  m.faces.resize(1, 3);
  m.faces << 0, 1, 2;
  return m;
}
}  // namespace

TEST_CASE("quantize rounds halves to even, as numpy does", "[quantize]") {
  // With 4 bins, t = (v + 0.5) * 4 - 0.5; v = -0.25 gives t = 0.5 -> 0 and
  // v = 0.0 gives t = 1.5 -> 2 and v = 0.25 gives t = 2.5 -> 2.
  Mesh m = line_mesh({-0.25, 0.0, 0.25});
  QuantizedMesh q = quantize(m, 4);
  CHECK(q.vertices(0, 0) == 0);
  CHECK(q.vertices(1, 0) == 2);
  CHECK(q.vertices(2, 0) == 2);
  CHECK(q.vertices(0, 1) == 2);  // y = 0 -> t = 1.5 -> 2
}

TEST_CASE("quantize clips to [0, bins - 1]", "[quantize]") {
  QuantizedMesh q = quantize(line_mesh({-0.5, 0.5, 0.4999}), 128);
  CHECK(q.vertices(0, 0) == 0);
  CHECK(q.vertices(1, 0) == 127);
  CHECK(q.vertices(2, 0) == 127);
}

TEST_CASE("normalize centres the bounding box and scales by the longest extent", "[quantize]") {
  Mesh m;
  m.vertices.resize(4, 3);
  m.vertices << 2, 10, -1,  //
      6, 11, -1,            //
      4, 12, 1,             //
      100, 100, 100;        // unreferenced: must not count in the box
  m.faces.resize(1, 3);
  m.faces << 0, 1, 2;
  const Mesh n = normalize_to_unit_box(m);
  REQUIRE(n.vertices.rows() == 3);
  // Box [2,6] x [10,12] x [-1,1], centre (4, 11, 0), extent 4.
  CHECK(n.vertices(0, 0) == Approx(-0.5));
  CHECK(n.vertices(1, 0) == Approx(0.5));
  CHECK(n.vertices(0, 1) == Approx(-0.25));
  CHECK(n.vertices(2, 2) == Approx(0.25));
}

TEST_CASE("normalize rejects a mesh collapsed to a point", "[quantize]") {
  Mesh m = line_mesh({1, 1, 1});
  CHECK_THROWS_AS(normalize_to_unit_box(m), Error);
}

TEST_CASE("dequantize is the reference's q / bins - 0.5", "[quantize]") {
  QuantizedMesh q;
  q.bins = 128;
  q.vertices.resize(1, 3);
  q.vertices << 0, 64, 127;
  q.faces.resize(0, 3);
  const Mesh m = dequantize(q);
  CHECK(m.vertices(0, 0) == -0.5);
  CHECK(m.vertices(0, 1) == 0.0);
  CHECK(m.vertices(0, 2) == 127.0 / 128 - 0.5);
}
