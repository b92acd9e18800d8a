// The retrieval baseline: a planted copy of a training mesh (another file,
// so other point samples) is found by its shape.
#include <catch2/catch.hpp>

#include <map>

#include "data/dataset.hpp"
#include "data/io/mesh_io.hpp"
#include "data/mesh/quantize.hpp"
#include "data/prepare/prepare.hpp"
#include "data/reference_neighbours.hpp"
#include "eval/retrieval.hpp"
#include "eval/shown_mesh.hpp"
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

// model.reference's training references (issue 41): leave-one-out, nearest
// first, never the mesh itself or a held-out uid.
TEST_CASE("reference neighbours: the nearest other training meshes, never itself or a held-out uid", "[retrieval][reference]") {
  TempDir dir;
  dir.file("train/.keep", "");
  dir.file("held/.keep", "");
  for (int i = 0; i < 6; ++i) write_obj(dir.path("train/t" + std::to_string(i) + ".obj"), shape(i));
  // A near twin of t3 (5% longer along x, which prepare's normalization
  // keeps: not a duplicate): each other's nearest.
  Mesh twin = shape(3);
  twin.vertices.col(0) *= 1.05;
  write_obj(dir.path("train/twin_of_3.obj"), twin);
  write_obj(dir.path("held/h0.obj"), shape(0));
  run_prepare(quick(dir.path("train"), dir.path("train_data")));
  run_prepare(quick(dir.path("held"), dir.path("held_data")));
  const std::string train = dir.path("train_data/train.h5");
  const RetrievalOptions options{512, 0, 1};
  const RetrievalIndex index(train, options);
  REQUIRE(index.size() == 7);
  for (long i = 0; i < index.size(); ++i) {
    INFO(index.uid(i));
    const std::vector<RetrievalMatch> near = index.nearest_other_clouds(i, 3);
    REQUIRE(near.size() == 3);
    for (const RetrievalMatch& m : near) {
      CHECK(m.index != i);
      CHECK(m.uid != index.uid(i));
      CHECK(m.uid == index.uid(m.index));
    }
    CHECK(near[0].distance <= near[1].distance);
    CHECK(near[1].distance <= near[2].distance);
    // Nearest first means no other record is nearer than the third.
    const RetrievalMatch best = index.nearest_cloud(DatasetReader(train).read(i).points);
    CHECK(best.index == i);  // a record's own cloud is its nearest, which leave-one-out leaves out
    if (index.uid(i) == "t3") CHECK(near[0].uid == "twin_of_3");
    if (index.uid(i) == "twin_of_3") CHECK(near[0].uid == "t3");
  }
  CHECK_THROWS_WITH(index.nearest_other_clouds(0, 7), Catch::Contains("6 other records"));

  // The file: every training uid once, k neighbours each, read back equal.
  const ReferenceNeighbours table = find_reference_neighbours(train, {dir.path("held_data/train.h5")}, 2, options);
  REQUIRE(table.rows.size() == 7);
  table.write(dir.path("train.neighbours.tsv"));
  const ReferenceNeighbours back = ReferenceNeighbours::read(dir.path("train.neighbours.tsv"));
  REQUIRE(back.rows.size() == 7);
  for (std::size_t r = 0; r < back.rows.size(); ++r) {
    CHECK(back.rows[r].uid == table.rows[r].uid);
    CHECK(back.rows[r].neighbours == table.rows[r].neighbours);
    CHECK(back.rows[r].distances[0] == Approx(table.rows[r].distances[0]).epsilon(1e-8));
    CHECK(back.rows[r].neighbours.size() == 2);
  }

  // --retrieval-fit stretch: each row's neighbours fitted to that row's own cloud, in a dataset the
  // loader reads (their uids name neighbour and row), and a table naming them there.
  ShowOptions show;
  show.fit = "stretch";
  const ReferenceNeighbours fitted = write_fitted_neighbours(table, train, index, show, dir.path("refs.h5"), 1);
  const DatasetReader refs(dir.path("refs.h5"));
  REQUIRE(refs.size() == 14);
  std::map<std::string, long> ref_at;
  for (long i = 0; i < refs.size(); ++i) ref_at.emplace(refs.read(i).uid, i);
  REQUIRE(fitted.rows.size() == table.rows.size());
  bool some_stretched = false;
  for (std::size_t r = 0; r < fitted.rows.size(); ++r) {
    INFO(table.rows[r].uid);
    CHECK(fitted.rows[r].uid == table.rows[r].uid);
    CHECK(fitted.rows[r].distances == table.rows[r].distances);
    const PointCloud own = DatasetReader(train).read(static_cast<long>(r)).points;
    for (std::size_t k = 0; k < 2; ++k) {
      const std::string& n = fitted.rows[r].neighbours[k];
      CHECK(n == fitted_uid(table.rows[r].neighbours[k], static_cast<long>(r)));
      REQUIRE(ref_at.count(n) == 1);
      // What was written is that neighbour as shown to this row: fitted to its cloud.
      const ShownMesh expect = shown_mesh(index, [&] {
        for (long i = 0; i < index.size(); ++i)
          if (index.uid(i) == table.rows[r].neighbours[k]) return i;
        return -1L;
      }(), own, show);
      const Mesh got = refs.read(ref_at[n]).mesh;
      REQUIRE(got.vertices.rows() == expect.mesh.vertices.rows());
      CHECK(got.vertices.isApprox(expect.mesh.vertices, 1e-6));
      if ((expect.factors.array() - expect.factors(0)).abs().maxCoeff() > 0.02) some_stretched = true;
    }
  }
  CHECK(some_stretched);  // the shapes differ in proportions, so some fits must stretch

  // A training split that holds a held-out uid is refused, naming it.
  dir.file("leak/.keep", "");
  write_obj(dir.path("leak/t1.obj"), shape(1));
  run_prepare(quick(dir.path("leak"), dir.path("leak_data")));
  CHECK_THROWS_WITH(find_reference_neighbours(train, {dir.path("leak_data/train.h5")}, 2, options),
                    Catch::Contains("'t1'") && Catch::Contains("held-out"));
}

TEST_CASE("a neighbours file that is not one is refused by file and line", "[retrieval][reference][bad-input]") {
  TempDir dir;
  const std::string header = "uid\tneighbours\tdistances\n";
  auto refused = [&](const std::string& text, const std::string& want) {
    dir.file("n.tsv", text);
    CHECK_THROWS_WITH(ReferenceNeighbours::read(dir.path("n.tsv")), Catch::Contains(want));
  };
  refused("uid,neighbours\n", "n.tsv:1: not a neighbours file");
  refused(header + "a\tb;c\t0.1\n", "n.tsv:2: 2 neighbours and 1 distances");
  refused(header + "a\tb\t0.1\nc\tc\t0.2\n", "n.tsv:3: 'c' names itself");
  refused(header + "a\tb\tnear\n", "n.tsv:2: distance 'near' is not a number");
  refused(header + "a\tb\n", "n.tsv:2: expected 3 tab-separated fields");
  CHECK_THROWS_WITH(ReferenceNeighbours::read(dir.path("missing.tsv")), Catch::Contains("missing.tsv"));
}
