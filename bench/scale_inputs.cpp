// Many prepare inputs from a few meshes: copy k of a dataset's record r is
// its mesh sheared (x += 0.02 (c + 1) y, c = k / records), written as OBJ
// under its own name. Each copy keeps the record's face and vertex counts, so
// prepare's filters keep what they kept before, and no two copies are within
// dedup's tolerance of each other, so dedup keeps them all.
//   build/bench/scale_inputs DATASET.h5 COUNT OUT_DIR
#include <cstdio>
#include <filesystem>
#include <string>

#include "core/error.hpp"
#include "data/dataset.hpp"
#include "data/io/mesh_io.hpp"

using namespace meshlm;

int main(int argc, char** argv) {
  try {
    MESHLM_CHECK(argc == 4, "usage: scale_inputs DATASET.h5 COUNT OUT_DIR");
    const DatasetReader reader(argv[1]);
    const long count = std::stol(argv[2]);
    const std::string out = argv[3];
    MESHLM_CHECK(reader.size() > 0 && count > 0, argv[1] << ": no records to copy, or COUNT is not positive");
    std::filesystem::create_directories(out);
    for (long k = 0; k < count; ++k) {
      DatasetRecord r = reader.read(k % reader.size());
      const double shear = 0.02 * static_cast<double>(k / reader.size() + 1);
      r.mesh.vertices.col(0) += shear * r.mesh.vertices.col(1);
      char name[32];
      std::snprintf(name, sizeof name, "copy%06ld-", k);
      write_obj(out + "/" + name + r.uid + ".obj", r.mesh);
    }
    std::printf("%ld meshes from %ld records of %s in %s\n", count, reader.size(), argv[1], out.c_str());
    return 0;
  } catch (const std::exception& e) {
    std::fprintf(stderr, "scale_inputs: %s\n", e.what());
    return 1;
  }
}
