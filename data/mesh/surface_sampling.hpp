// How a mesh becomes its stored point cloud and occupancy samples: one
// function for prepare, and for generate and eval when they start from a
// mesh file, so that a model is used with the points it was trained on.
// The settings travel with the dataset (its attributes).
#pragma once

#include <cstdint>
#include <string>
#include <vector>

#include "data/mesh/mesh.hpp"
#include "data/mesh/point_cloud.hpp"
#include "data/mesh/watertight.hpp"

namespace meshlm {

struct SurfaceSampling {
  std::string source = "watertight";  // or "mesh": the artist surface itself
  int resolution = 128;               // the watertight surface's grid
  int points = kDefaultStoredPoints;  // stored per mesh
  std::uint64_t seed = 0;             // prepare's data.seed
};

// Occupancy queries: `uniform` in the cube [-box, box]^3 around the mesh's
// unit box, then `near` on the watertight surface moved by a normal
// N(0, near_sigma^2) offset per axis (Michelangelo's volume and near points).
struct OccupancySampling {
  int uniform = 2048, near = 2048;
  double near_sigma = 0.01;
  double box = 0.55;
  // The watertight grid the labels come from; 0: the surface's (data.sdf.
  // resolution). A coarser grid grows thin parts into solids: the corpus's
  // open surfaces are otherwise shells ~0.016 thick.
  int resolution = 0;
  int count() const { return uniform + near; }
};

struct OccupancySamples {
  QueryPoints points;                // uniform rows first, then near
  std::vector<std::uint8_t> labels;  // 1 inside the watertight surface
};

// Each asset's random streams derive from its uid (file stem) and data.seed.
std::uint64_t asset_seed(const std::string& uid, std::uint64_t seed);

// The values a float16 column stores (the dataset's points).
PointCloud round_to_half(const PointCloud& points);

// The cloud prepare stores for `normalized` (normalize_to_unit_box of the
// cleaned mesh), before half rounding. `watertight`: its watertight surface
// when the caller has it already (prepare does), else built here if needed.
PointCloud stored_cloud(const Mesh& normalized, const std::string& uid, const SurfaceSampling& sampling,
                        const Mesh* watertight = nullptr);

OccupancySamples sample_occupancy(const WatertightVolume& volume, const Mesh& watertight, const std::string& uid,
                                  const OccupancySampling& occupancy, std::uint64_t seed);

// What the encoder sees of a mesh file's mesh (`raw` as loaded): cleaned,
// normalized, sampled as prepare samples it, rounded as the dataset stores
// it, normalized for the encoder, the first `encoder_points` (0: all). For a
// mesh prepare kept under `uid`, exactly the rows training fed (without
// augmentation).
PointCloud encoder_input_from_mesh(const Mesh& raw, const std::string& uid, const SurfaceSampling& sampling,
                                   int encoder_points);

}  // namespace meshlm
