// Formats read through Assimp: tiny Collada, 3DS and FBX files written here
// load to the expected triangles, node transforms applied parent first,
// polygons triangulated, lines left out; a corrupt file is refused with the
// reason.
#include <catch2/catch.hpp>

#include <algorithm>
#include <array>
#include <cmath>
#include <cstdint>
#include <cstring>
#include <set>
#include <string>

#include "core/error.hpp"
#include "data/io/mesh_io.hpp"
#include "tests/temp_dir.hpp"

using namespace meshlm;
using test::TempDir;

namespace {

using Point = std::array<long, 3>;
using Triangle = std::array<Point, 3>;

// Faces as sets of vertex positions (rounded to 1e-6), independent of
// vertex order, rotation of a face and face order.
std::multiset<Triangle> triangles(const Mesh& m) {
  std::multiset<Triangle> out;
  for (Eigen::Index f = 0; f < m.faces.rows(); ++f) {
    Triangle t;
    for (int k = 0; k < 3; ++k)
      for (int c = 0; c < 3; ++c) t[k][c] = std::lround(m.vertices(m.faces(f, k), c) * 1e6);
    const std::size_t first = static_cast<std::size_t>(std::min_element(t.begin(), t.end()) - t.begin());
    std::rotate(t.begin(), t.begin() + static_cast<long>(first), t.end());
    out.insert(t);
  }
  return out;
}

Triangle tri(std::array<double, 9> v) {
  Mesh m;
  m.vertices.resize(3, 3);
  for (int i = 0; i < 9; ++i) m.vertices(i / 3, i % 3) = v[static_cast<std::size_t>(i)];
  m.faces.resize(1, 3);
  m.faces << 0, 1, 2;
  return *triangles(m).begin();
}

// A unit quad (0,0,0)-(1,1,0) under a parent node translated by (10, 0, 0)
// and a child node scaled by 2, plus a line that must not become a face.
const char* kCollada = R"(<?xml version="1.0" encoding="utf-8"?>
<COLLADA xmlns="http://www.collada.org/2005/11/COLLADASchema" version="1.4.1">
  <asset><unit name="meter" meter="1"/><up_axis>Y_UP</up_axis></asset>
  <library_geometries>
    <geometry id="g" name="g">
      <mesh>
        <source id="g-pos">
          <float_array id="g-pos-array" count="12">0 0 0 1 0 0 1 1 0 0 1 0</float_array>
          <technique_common><accessor source="#g-pos-array" count="4" stride="3">
            <param name="X" type="float"/><param name="Y" type="float"/><param name="Z" type="float"/>
          </accessor></technique_common>
        </source>
        <vertices id="g-vtx"><input semantic="POSITION" source="#g-pos"/></vertices>
        <polylist count="1"><input semantic="VERTEX" source="#g-vtx" offset="0"/><vcount>4</vcount><p>0 1 2 3</p></polylist>
        <lines count="1"><input semantic="VERTEX" source="#g-vtx" offset="0"/><p>0 2</p></lines>
      </mesh>
    </geometry>
  </library_geometries>
  <library_visual_scenes>
    <visual_scene id="s">
      <node id="parent"><translate>10 0 0</translate>
        <node id="child"><scale>2 2 2</scale><instance_geometry url="#g"/></node>
      </node>
    </visual_scene>
  </library_visual_scenes>
  <scene><instance_visual_scene url="#s"/></scene>
</COLLADA>
)";

// 3DS chunks: id (u16), length including the 6-byte header (u32), payload.
std::string chunk(std::uint16_t id, const std::string& payload) {
  std::string out;
  auto put = [&](std::uint64_t v, int bytes) {
    for (int i = 0; i < bytes; ++i) out.push_back(static_cast<char>((v >> (8 * i)) & 0xff));
  };
  put(id, 2);
  put(payload.size() + 6, 4);
  return out + payload;
}

std::string u16(std::uint16_t v) { return std::string{static_cast<char>(v & 0xff), static_cast<char>(v >> 8)}; }

std::string f32(float f) {
  std::uint32_t bits;
  std::memcpy(&bits, &f, 4);
  std::string out;
  for (int i = 0; i < 4; ++i) out.push_back(static_cast<char>((bits >> (8 * i)) & 0xff));
  return out;
}

// A tetrahedron as one 3DS object; 3DS stores vertices in world coordinates.
std::string tetrahedron_3ds() {
  std::string vertices = u16(4);
  for (float v : {0.f, 0.f, 0.f, 2.f, 0.f, 0.f, 0.f, 3.f, 0.f, 0.f, 0.f, 4.f}) vertices += f32(v);
  std::string faces = u16(4);
  for (std::uint16_t v : {0, 2, 1, 0, 0, 1, 3, 0, 0, 3, 2, 0, 1, 2, 3, 0}) faces += u16(v);
  std::string matrix;
  for (float v : {1.f, 0.f, 0.f, 0.f, 1.f, 0.f, 0.f, 0.f, 1.f, 0.f, 0.f, 0.f}) matrix += f32(v);
  const std::string trimesh = chunk(0x4100, chunk(0x4110, vertices) + chunk(0x4120, faces) + chunk(0x4160, matrix));
  const std::string object = chunk(0x4000, std::string("tetra") + '\0' + trimesh);
  return chunk(0x4D4D, chunk(0x0002, std::string("\x03\x00\x00\x00", 4)) + chunk(0x3D3D, object));
}

// ASCII FBX 7.4: one quad geometry under a model translated by (0, 0, 5).
const char* kFbx = R"(; FBX 7.4.0 project file
FBXHeaderExtension:  {
	FBXHeaderVersion: 1003
	FBXVersion: 7400
}
GlobalSettings:  {
	Version: 1000
	Properties70:  {
		P: "UpAxis", "int", "Integer", "",1
		P: "UpAxisSign", "int", "Integer", "",1
		P: "FrontAxis", "int", "Integer", "",2
		P: "FrontAxisSign", "int", "Integer", "",1
		P: "CoordAxis", "int", "Integer", "",0
		P: "CoordAxisSign", "int", "Integer", "",1
		P: "UnitScaleFactor", "double", "Number", "",1
	}
}
Objects:  {
	Geometry: 100, "Geometry::quad", "Mesh" {
		Vertices: *12 {
			a: 0,0,0,1,0,0,1,1,0,0,1,0
		}
		PolygonVertexIndex: *4 {
			a: 0,1,2,-4
		}
		GeometryVersion: 124
	}
	Model: 200, "Model::quad", "Mesh" {
		Version: 232
		Properties70:  {
			P: "Lcl Translation", "Lcl Translation", "", "A",0,0,5
		}
	}
}
Connections:  {
	C: "OO",200,0
	C: "OO",100,200
}
)";

}  // namespace

TEST_CASE("Collada through Assimp: nested node transforms, polygons triangulated, lines dropped", "[mesh_io][assimp]") {
  TempDir dir;
  const Mesh m = load_mesh(dir.file("quad.dae", kCollada));
  // parent translate after child scale: (1, 0, 0) -> (2, 0, 0) -> (12, 0, 0).
  const std::multiset<Triangle> want_a = {tri({10, 0, 0, 12, 0, 0, 12, 2, 0}), tri({10, 0, 0, 12, 2, 0, 10, 2, 0})};
  const std::multiset<Triangle> want_b = {tri({10, 0, 0, 12, 0, 0, 10, 2, 0}), tri({12, 0, 0, 12, 2, 0, 10, 2, 0})};
  CHECK(m.faces.rows() == 2);
  CHECK(m.vertices.rows() == 4);
  const auto got = triangles(m);
  CHECK((got == want_a || got == want_b));  // either diagonal splits the quad
}

// 3DS is Z-up; Assimp turns it to Y-up as glTF is, (x, y, z) -> (x, z, -y),
// which meshlm keeps.
TEST_CASE("3DS through Assimp: a tetrahedron's four triangles, Z-up turned Y-up", "[mesh_io][assimp]") {
  TempDir dir;
  const Mesh m = load_mesh(dir.file("tetra.3ds", tetrahedron_3ds()));
  // Stored (0,0,0) (2,0,0) (0,3,0) (0,0,4); read (0,0,0) (2,0,0) (0,0,-3) (0,4,0).
  const std::multiset<Triangle> want = {tri({0, 0, 0, 0, 0, -3, 2, 0, 0}), tri({0, 0, 0, 2, 0, 0, 0, 4, 0}),
                                        tri({0, 0, 0, 0, 4, 0, 0, 0, -3}), tri({2, 0, 0, 0, 0, -3, 0, 4, 0})};
  CHECK(m.vertices.rows() == 4);
  CHECK(triangles(m) == want);
}

TEST_CASE("FBX through Assimp: the model's translation applied", "[mesh_io][assimp]") {
  TempDir dir;
  const Mesh m = load_mesh(dir.file("quad.fbx", kFbx));
  REQUIRE(m.faces.rows() == 2);
  CHECK(m.vertices.rows() == 4);
  CHECK(m.vertices.col(2).minCoeff() == Approx(5.0));
  CHECK(m.vertices.col(2).maxCoeff() == Approx(5.0));
  CHECK(m.vertices.col(0).maxCoeff() == Approx(1.0));
  CHECK(m.vertices.col(1).maxCoeff() == Approx(1.0));
}

TEST_CASE("Assimp formats: corrupt and empty files are refused with the reason", "[mesh_io][assimp][bad-input]") {
  TempDir dir;
  std::string cut(kCollada);
  cut.resize(cut.size() / 2);
  CHECK_THROWS_WITH(load_mesh(dir.file("cut.dae", cut)), Catch::Contains("cut.dae") && Catch::Contains("not a readable mesh"));
  CHECK_THROWS_WITH(load_mesh(dir.file("junk.fbx", "this is not an fbx file\n")), Catch::Contains("junk.fbx"));
  const std::string tetra = tetrahedron_3ds();
  CHECK_THROWS_AS(load_mesh(dir.file("cut.3ds", tetra.substr(0, 40))), Error);
  CHECK(is_mesh_file("model.FBX"));
  CHECK(is_mesh_file("a/b.dae"));
  CHECK_FALSE(is_mesh_file("notes.xml"));  // Assimp would claim it; a folder scan must not
}

namespace {

// A 0 A.D. PMD model: `uv_sets` texture coordinate sets (version 4; version
// 3 has one and no count), a triangle and a second one sharing an edge.
std::string pmd(std::uint32_t version, std::uint32_t uv_sets) {
  std::string out = "PSMD";
  auto u32 = [&](std::uint32_t v) {
    for (int i = 0; i < 4; ++i) out.push_back(static_cast<char>((v >> (8 * i)) & 0xff));
  };
  u32(version);
  u32(0);  // data size, unused by the reader
  u32(4);
  if (version >= 4) u32(uv_sets);
  const float xyz[4][3] = {{0, 0, 0}, {1, 0, 0}, {0, 2, 0}, {1, 2, 3}};
  for (const auto& p : xyz) {
    for (float c : p) out += f32(c);
    for (int k = 0; k < 3; ++k) out += f32(0.5f);                            // normal
    for (std::uint32_t k = 0; k < 2 * (version >= 4 ? uv_sets : 1); ++k) out += f32(0.25f);  // uv
    out += std::string("\x01\x02\xff\xff", 4);                               // bone ids
    for (int k = 0; k < 4; ++k) out += f32(0.25f);                           // weights
  }
  u32(2);
  for (std::uint16_t i : {0, 1, 2, 1, 3, 2}) out += u16(i);
  u32(0);  // bones
  u32(0);  // props
  return out;
}

}  // namespace

TEST_CASE("0 A.D. PMD models: positions and triangles of versions 3 and 4, damage refused", "[mesh_io][pmd]") {
  TempDir dir;
  const std::multiset<Triangle> want = {tri({0, 0, 0, 1, 0, 0, 0, 2, 0}), tri({1, 0, 0, 1, 2, 3, 0, 2, 0})};
  for (const auto& [version, uvs] : {std::pair<std::uint32_t, std::uint32_t>{3, 1}, {4, 2}}) {
    INFO("version " << version << ", " << uvs << " uv sets");
    const Mesh m = load_mesh(dir.file("m" + std::to_string(version) + ".pmd", pmd(version, uvs)));
    CHECK(m.vertices.rows() == 4);
    CHECK(triangles(m) == want);
  }
  const std::string whole = pmd(4, 2);
  CHECK_THROWS_WITH(load_mesh(dir.file("cut.pmd", whole.substr(0, whole.size() - 20))), Catch::Contains("cut.pmd") && Catch::Contains("ends early"));
  std::string bad = whole;
  bad[0] = 'X';
  CHECK_THROWS_WITH(load_mesh(dir.file("magic.pmd", bad)), Catch::Contains("PSMD"));
  std::string index = whole;
  index[index.size() - 8 - 2] = 9;  // the last face's last index: vertex 9 of 4
  CHECK_THROWS_WITH(load_mesh(dir.file("index.pmd", index)), Catch::Contains("refers to vertex 9"));
}
