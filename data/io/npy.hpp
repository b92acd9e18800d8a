// Reading NumPy .npy files of P x 6 points (float16, float32 or float64, C order).
#pragma once

#include <string>

#include "data/mesh/point_cloud.hpp"

namespace meshlm {

// Throws Error naming the file for a bad magic, header, dtype or shape.
PointCloud read_npy_points(const std::string& path);

}  // namespace meshlm
