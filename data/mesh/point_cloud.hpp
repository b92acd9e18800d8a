// Point clouds with normals, the point encoder's input.
#pragma once

#include <Eigen/Core>
#include <cstdint>

#include "data/mesh/mesh.hpp"

namespace meshlm {

// P x 6 rows: x y z nx ny nz.
using PointCloud = Eigen::Matrix<float, Eigen::Dynamic, 6, Eigen::RowMajor>;

// Points sampled and stored per mesh (prepare's data.points.count, generate's
// --num-points), and the first of them fed to the encoder (train.points; eval
// without a run folder): the defaults, said here once.
constexpr int kDefaultStoredPoints = 8192;
constexpr int kDefaultEncoderPoints = 4096;

// `count` points uniformly by area, each with its face's unit normal
// (trimesh's mesh.sample + face_normals, as the reference samples).
PointCloud sample_surface(const Mesh& mesh, int count, std::uint64_t seed);

// As MeshAnything feeds its encoder: centre the points' bounding box, scale
// so that the largest |coordinate| is kEncoderHalfExtent, normals to unit length.
inline constexpr float kEncoderHalfExtent = 0.9995f;
PointCloud normalize_for_encoder(const PointCloud& points);

// The map normalize_for_encoder applies to coordinates, x -> (x - centre) *
// scale, so that other points (occupancy queries) move with the cloud.
struct EncoderFrame {
  Eigen::RowVector3f centre;
  float scale = 1;
};
EncoderFrame encoder_frame(const PointCloud& points);

// What the encoder sees of a stored cloud, in training and in generation
// alike: the whole cloud normalized, then its first `count` points (0: all).
// Normalizing only the subset would move and scale it by a percent or so,
// which the encoder's high Fourier frequencies turn into another shape.
PointCloud encoder_points(const PointCloud& cloud, int count);

}  // namespace meshlm
