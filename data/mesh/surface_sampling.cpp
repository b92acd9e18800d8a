#include "data/mesh/surface_sampling.hpp"

#include <Eigen/Core>
#include <random>

#include "core/error.hpp"
#include "core/fnv1a.hpp"
#include "data/mesh/clean.hpp"
#include "data/mesh/quantize.hpp"

namespace meshlm {

std::uint64_t asset_seed(const std::string& uid, std::uint64_t seed) {
  return Fnv1a(Fnv1a::kOffset ^ seed).add(uid).value();
}

PointCloud round_to_half(const PointCloud& points) {
  return points.cast<Eigen::half>().cast<float>();
}

PointCloud stored_cloud(const Mesh& normalized, const std::string& uid, const SurfaceSampling& s, const Mesh* watertight) {
  MESHLM_CHECK(s.source == "watertight" || s.source == "mesh",
               "points source must be 'watertight' or 'mesh', got '" << s.source << "'");
  // Seeds +0 and +1 are prepare's SDF check; the cloud has always been +2.
  const std::uint64_t seed = asset_seed(uid, s.seed) + 2;
  if (s.source == "mesh") return sample_surface(normalized, s.points, seed);
  if (watertight) return sample_surface(*watertight, s.points, seed);
  return sample_surface(watertight_surface(normalized, s.resolution), s.points, seed);
}

OccupancySamples sample_occupancy(const WatertightVolume& volume, const Mesh& watertight, const std::string& uid,
                                  const OccupancySampling& o, std::uint64_t seed) {
  MESHLM_CHECK(o.uniform >= 0 && o.near >= 0 && o.count() > 0, "occupancy: uniform and near counts must be non-negative, not both 0");
  std::mt19937_64 rng(asset_seed(uid, seed) + 3);
  std::uniform_real_distribution<double> u(-o.box, o.box);
  std::normal_distribution<double> noise(0.0, o.near_sigma);
  OccupancySamples out;
  out.points.resize(o.count(), 3);
  for (int i = 0; i < o.uniform; ++i)
    for (int c = 0; c < 3; ++c) out.points(i, c) = static_cast<float>(u(rng));
  if (o.near > 0) {
    const PointCloud on_surface = sample_surface(watertight, o.near, rng());
    for (int i = 0; i < o.near; ++i)
      for (int c = 0; c < 3; ++c) out.points(o.uniform + i, c) = static_cast<float>(on_surface(i, c) + noise(rng));
  }
  // Labels of the coordinates as stored (float16), so that a point rounded
  // across the surface keeps the label of where it ended up.
  out.points = out.points.cast<Eigen::half>().cast<float>();
  out.labels = volume.inside(out.points);
  return out;
}

PointCloud encoder_input_from_mesh(const Mesh& raw, const std::string& uid, const SurfaceSampling& sampling,
                                   int encoder_points) {
  const Mesh normalized = normalize_to_unit_box(clean(raw));
  return meshlm::encoder_points(round_to_half(stored_cloud(normalized, uid, sampling)), encoder_points);
}

}  // namespace meshlm
