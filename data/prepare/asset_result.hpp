// What prepare learned about one asset, and its file in `output`/work: the
// journal that lets a rerun skip finished assets.
#pragma once

#include <string>

#include "data/mesh/mesh.hpp"
#include "data/mesh/point_cloud.hpp"
#include "data/mesh/surface_sampling.hpp"

namespace meshlm {

struct AssetResult {
  std::string uid, source;
  bool kept = false;
  std::string reason, detail;  // why it was rejected
  Mesh mesh;                   // normalized, when kept
  PointCloud points;
  OccupancySamples occupancy;  // empty when data.occupancy is off
  float sdf_chamfer = -1;
  bool sdf_checked = false;

  AssetResult& reject(const std::string& why, const std::string& what) {
    kept = false;
    reason = why;
    detail = what;
    return *this;
  }
};

// Written to `path`.tmp and renamed, so a crash leaves the old file or none.
void write_asset_result(const std::string& path, const AssetResult& result);

// False when the file is missing, truncated or from another format version.
bool read_asset_result(const std::string& path, AssetResult* result);

}  // namespace meshlm
