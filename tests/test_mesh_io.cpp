// Loading every supported format, and clear errors for bad files.
#include <catch2/catch.hpp>

#include <cstring>

#include "core/error.hpp"
#include "data/io/load_quantized.hpp"
#include "data/io/mesh_io.hpp"
#include "tests/temp_dir.hpp"

using namespace meshlm;
using test::TempDir;

namespace {
const char* kQuadObj =
    "# a unit quad and a triangle\n"
    "v 0 0 0\nv 1 0 0\nv 1 1 0\nv 0 1 0\nv 0 0 1\n"
    "vt 0 0\n"
    "f 1/1 2/1 3/1 4/1\n"
    "f -5 -4 -1\n";

std::string binary_ply(bool truncated) {
  std::string s =
      "ply\nformat binary_little_endian 1.0\nelement vertex 3\nproperty float x\nproperty float y\n"
      "property float z\nelement face 1\nproperty list uchar int vertex_indices\nend_header\n";
  const float v[9] = {0, 0, 0, 1, 0, 0, 0, 1, 0};
  s.append(reinterpret_cast<const char*>(v), sizeof(v));
  const unsigned char n = 3;
  const int idx[3] = {0, 1, 2};
  if (!truncated) {
    s.push_back(static_cast<char>(n));
    s.append(reinterpret_cast<const char*>(idx), sizeof(idx));
  }
  return s;
}
}  // namespace

TEST_CASE("OBJ: polygons are fan-triangulated, relative indices work", "[io]") {
  TempDir dir;
  const Mesh m = load_mesh(dir.file("quad.obj", kQuadObj));
  REQUIRE(m.faces.rows() == 3);
  CHECK(m.vertices.rows() == 5);
  CHECK(m.faces.row(0) == Eigen::RowVector3i(0, 1, 2));
  CHECK(m.faces.row(1) == Eigen::RowVector3i(0, 2, 3));
  CHECK(m.faces.row(2) == Eigen::RowVector3i(0, 1, 4));
}

TEST_CASE("OBJ coordinates keep double precision", "[io]") {
  TempDir dir;
  const Mesh m = load_mesh(dir.file("p.obj", "v 0.1234567890123 0 0\nv 1 0 0\nv 0 1 0\nf 1 2 3\n"));
  CHECK(m.vertices(0, 0) == 0.1234567890123);
}

TEST_CASE("load merges vertices equal to 8 decimals and drops unreferenced ones", "[io]") {
  TempDir dir;
  const Mesh m = load_mesh(dir.file("m.obj",
                                    "v 0 0 0\nv 1 0 0\nv 0 1 0\nv 1.000000000001 0 0\nv 1 1 0\nv 7 7 7\n"
                                    "f 1 2 3\nf 4 5 3\n"));
  CHECK(m.vertices.rows() == 4);
  CHECK(m.faces(1, 0) == 1);
}

TEST_CASE("huge but finite coordinates load, and a box of infinite extent is refused", "[io]") {
  TempDir dir;
  const Mesh m = load_mesh(dir.file("huge.obj", "v -1.01e30 0 0\nv 1e30 0 0\nv 0 1 0\nf 1 2 3\n"));
  CHECK(m.vertices.rows() == 3);
  CHECK_THROWS_WITH(load_quantized(dir.file("wide.obj", "v -1e308 0 0\nv 1e308 0 0\nv 0 1 0\nf 1 2 3\n"), 128),
                    Catch::Contains("extent"));
}

TEST_CASE("OFF, PLY (ascii and binary) and STL load", "[io]") {
  TempDir dir;
  const Mesh off = load_mesh(dir.file("a.off", "OFF\n# c\n4 1 0\n0 0 0\n1 0 0\n1 1 0\n0 1 0\n4 0 1 2 3\n"));
  CHECK(off.faces.rows() == 2);
  const Mesh ply = load_mesh(dir.file("a.ply",
                                      "ply\nformat ascii 1.0\nelement vertex 3\nproperty float x\nproperty float y\n"
                                      "property float z\nelement face 1\nproperty list uchar int vertex_indices\n"
                                      "end_header\n0 0 0\n1 0 0\n0 1 0\n3 0 1 2\n"));
  CHECK(ply.faces.rows() == 1);
  const Mesh bply = load_mesh(dir.file("b.ply", binary_ply(false)));
  CHECK(bply.faces.rows() == 1);
  CHECK(bply.vertices(1, 0) == 1.0);
  const Mesh stl = load_mesh(dir.file("a.stl",
                                      "solid t\nfacet normal 0 0 1\nouter loop\nvertex 0 0 0\nvertex 1 0 0\n"
                                      "vertex 0 1 0\nendloop\nendfacet\nfacet normal 0 0 1\nouter loop\n"
                                      "vertex 1 0 0\nvertex 1 1 0\nvertex 0 1 0\nendloop\nendfacet\nendsolid t\n"));
  CHECK(stl.faces.rows() == 2);
  CHECK(stl.vertices.rows() == 4);
}

TEST_CASE("bad files get an error naming the file and the reason", "[io][bad-input]") {
  TempDir dir;
  auto message = [](const std::string& path) {
    try {
      load_quantized(path, 128);
    } catch (const Error& e) {
      return std::string(e.what());
    }
    return std::string("no error");
  };
  const std::string missing = dir.path("missing.obj");
  CHECK_THAT(message(missing), Catch::Contains(missing) && Catch::Contains("no such file"));
  CHECK_THAT(message(dir.file("empty.obj", "")), Catch::Contains("empty"));
  CHECK_THAT(message(dir.file("x.txt", "hello")), Catch::Contains("unsupported extension"));
  CHECK_THAT(message(dir.file("nan.obj", "v nan 0 0\nv 1 0 0\nv 0 1 0\nf 1 2 3\n")), Catch::Contains("non-finite"));
  CHECK_THAT(message(dir.file("inf.off", "OFF\n3 1 0\ninf 0 0\n1 0 0\n0 1 0\n3 0 1 2\n")), Catch::Contains("non-finite"));
  CHECK_THAT(message(dir.file("range.obj", "v 0 0 0\nv 1 0 0\nv 0 1 0\nf 1 2 9\n")),
             Catch::Contains("range.obj:4") && Catch::Contains("vertex 9 of 3"));
  CHECK_THAT(message(dir.file("word.obj", "v 0 zero 0\n")), Catch::Contains("word.obj:1") && Catch::Contains("not a number"));
  CHECK_THAT(message(dir.file("noface.obj", "v 0 0 0\nv 1 0 0\n")), Catch::Contains("no faces"));
  CHECK_THAT(message(dir.file("flat.obj", "v 0 0 0\nv 1 0 0\nv 2 0 0\nf 1 2 3\n")), Catch::Contains("no face left"));
  CHECK_THAT(message(dir.file("trunc.off", "OFF\n4 2 0\n0 0 0\n1 0 0\n")), Catch::Contains("truncated"));
  CHECK_THAT(message(dir.file("trunc.ply", binary_ply(true))), Catch::Contains("trunc.ply"));
  CHECK_THAT(message(dir.file("junk.ply", std::string("\x01\x02garbage\xff", 11))), Catch::Contains("junk.ply"));
  CHECK_THAT(message(dir.file("junk.stl", "solid\nnot really\n")), Catch::Contains("junk.stl"));
}

TEST_CASE("written OBJ and PLY files load back to the same mesh", "[io]") {
  TempDir dir;
  Mesh m;
  m.vertices.resize(4, 3);
  m.vertices << 0, 0, 0, 0.25, 0, 0, 0, 0.5, 0, 0, 0, -0.125;
  m.faces.resize(2, 3);
  m.faces << 0, 1, 2, 0, 2, 3;
  for (const char* name : {"m.obj", "m.ply"}) {
    INFO(name);
    write_mesh(dir.path(name), m);
    const Mesh back = load_mesh(dir.path(name));
    CHECK(back.vertices.isApprox(m.vertices));
    CHECK(back.faces == m.faces);
  }
  CHECK_THROWS_WITH(write_mesh(dir.path("m.stl"), m), Catch::Contains(".obj or .ply"));
}
