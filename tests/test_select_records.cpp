// select-records: a face-count subset of a prepared file, same layout, in
// file order, and the bad cases named.
#include <catch2/catch.hpp>

#include <filesystem>

#include "core/error.hpp"
#include "data/dataset.hpp"
#include "data/prepare/select_records.hpp"
#include "tests/temp_dir.hpp"

using namespace meshlm;

namespace {
// A strip of `faces` triangles: its face count is what the filter reads.
DatasetRecord strip_record(const std::string& uid, int faces, int points) {
  DatasetRecord r;
  r.uid = uid;
  r.source = uid + ".obj";
  r.mesh.vertices.resize(faces + 2, 3);
  for (int i = 0; i < faces + 2; ++i) r.mesh.vertices.row(i) << 0.01 * i, 0.02 * (i % 2), 0;
  r.mesh.faces.resize(faces, 3);
  for (int f = 0; f < faces; ++f) r.mesh.faces.row(f) << f, f + 1, f + 2;
  r.points = PointCloud::Constant(points, 6, 0.1f * faces);
  return r;
}
}  // namespace

TEST_CASE("select-records keeps the records within the face range, in order, with their layout", "[prepare][select]") {
  test::TempDir dir;
  DatasetLayout layout;
  layout.has_occupancy = false;
  layout.sampling.points = 8;
  {
    DatasetWriter w(dir.path("all.h5"), layout);
    for (int faces : {10, 50, 100, 150, 60}) w.append(strip_record("m" + std::to_string(faces), faces, 8));
    w.close();
  }
  RecordFilter f;
  f.min_faces = 40;
  f.max_faces = 100;
  const SelectReport r = select_records(dir.path("all.h5"), dir.path("sub/mid.h5"), f);
  CHECK(r.read == 5);
  CHECK(r.kept == 3);
  const DatasetReader sub(dir.path("sub/mid.h5"));
  REQUIRE(sub.size() == 3);
  CHECK(sub.layout() == layout);
  CHECK(sub.read(0).uid == "m50");
  CHECK(sub.read(1).uid == "m100");
  CHECK(sub.read(2).uid == "m60");
  CHECK(sub.read(2).points(0, 0) == Approx(6.0f));
  f.limit = 2;
  CHECK(select_records(dir.path("all.h5"), dir.path("two.h5"), f).kept == 2);

  // Nothing in range, the input as output, a reversed range: errors, and no file.
  RecordFilter none;
  none.min_faces = 1000;
  CHECK_THROWS_WITH(select_records(dir.path("all.h5"), dir.path("none.h5"), none),
                    Catch::Contains("no record has 1000..any faces"));
  CHECK_FALSE(std::filesystem::exists(dir.path("none.h5")));
  CHECK_THROWS_WITH(select_records(dir.path("all.h5"), dir.path("all.h5"), f), Catch::Contains("is the input file"));
  CHECK(DatasetReader(dir.path("all.h5")).size() == 5);
  RecordFilter reversed;
  reversed.min_faces = 100;
  reversed.max_faces = 50;
  CHECK_THROWS_WITH(select_records(dir.path("all.h5"), dir.path("r.h5"), reversed), Catch::Contains("below --min-faces"));
  CHECK_THROWS_WITH(select_records(dir.path("missing.h5"), dir.path("m.h5"), f), Catch::Contains("missing.h5"));
}
