// The retrieval baseline: a planted copy of a training mesh (another file,
// so other point samples) is found by its shape.
#include <catch2/catch.hpp>

#include "data/dataset.hpp"
#include "data/io/mesh_io.hpp"
#include "data/mesh/quantize.hpp"
#include "data/prepare/prepare.hpp"
#include "eval/retrieval.hpp"
#include "tests/temp_dir.hpp"
#include "tests/test_assets.hpp"

using namespace meshlm;
using test::TempDir;

namespace {

Mesh shape(int i) {
  Mesh m = i % 2 ? test::cube() : test::icosphere();
  m.vertices.col(i % 3) *= 0.35 + 0.12 * i;
  return m;
}

PrepareConfig quick(const std::string& in, const std::string& out) {
  PrepareConfig c;
  c.inputs = {in};
  c.output = out;
  c.sdf_enabled = false;
  c.points_source = "mesh";
  c.occupancy_enabled = false;
  c.points = 1024;
  c.min_faces = 4;
  c.min_vertex_ratio = 0;
  c.max_vertex_ratio = 1;
  c.eval_size = 0;
  c.progress = false;
  return c;
}

}  // namespace

TEST_CASE("retrieval finds a planted copy of a training mesh, by cloud and by surface", "[retrieval]") {
  TempDir dir;
  dir.file("train/.keep", "");
  dir.file("query/.keep", "");
  for (int i = 0; i < 6; ++i) write_obj(dir.path("train/t" + std::to_string(i) + ".obj"), shape(i));
  for (int k : {1, 4}) write_obj(dir.path("query/copy_of_" + std::to_string(k) + ".obj"), shape(k));
  run_prepare(quick(dir.path("train"), dir.path("train_data")));
  run_prepare(quick(dir.path("query"), dir.path("query_data")));
  const RetrievalIndex index(dir.path("train_data/train.h5"), RetrievalOptions{512, 0, 1});
  REQUIRE(index.size() == 6);
  const DatasetReader queries(dir.path("query_data/train.h5"));
  REQUIRE(queries.size() == 2);
  for (long q = 0; q < queries.size(); ++q) {
    const DatasetRecord r = queries.read(q);
    const std::string want = "t" + r.uid.substr(std::string("copy_of_").size());
    INFO(r.uid);
    const RetrievalMatch by_cloud = index.nearest_cloud(r.points);
    CHECK(by_cloud.uid == want);
    CHECK(by_cloud.distance > 0);  // two samplings of one surface: near, not equal
    const RetrievalMatch by_surface = index.nearest_mesh(r.mesh);
    CHECK(by_surface.uid == want);
    CHECK(index.mesh(by_surface.index).faces.rows() == r.mesh.faces.rows());
    // A copy scores about its floor (what the training mesh itself scores).
    const double floor = index.copy_floor(by_surface.index);
    CHECK(by_surface.distance > 0.5 * floor);
    CHECK(by_surface.distance < 1.5 * floor);
  }
  CHECK_THROWS_WITH(RetrievalIndex(dir.path("none.h5")), Catch::Contains("none.h5"));
}
