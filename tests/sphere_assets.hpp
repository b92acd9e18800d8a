// A folder of squashed icospheres: the prepare input several tests share.
#pragma once

#include <string>

#include "data/io/mesh_io.hpp"
#include "tests/temp_dir.hpp"
#include "tests/test_assets.hpp"

namespace meshlm::test {

// dir/assets/s<i>.obj for i < count, sphere i squashed along axis i % 3 to
// first + step * i of its size: distinct shapes, which dedup keeps apart.
// Returns the folder.
inline std::string write_squashed_spheres(const TempDir& dir, int count, double first, double step) {
  dir.file("assets/.keep", "");
  for (int i = 0; i < count; ++i) {
    Mesh m = icosphere();
    m.vertices.col(i % 3) *= first + step * i;
    write_obj(dir.path("assets/s" + std::to_string(i) + ".obj"), m);
  }
  return dir.path("assets");
}

}  // namespace meshlm::test
