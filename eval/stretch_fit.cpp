#include "eval/stretch_fit.hpp"

#include <algorithm>
#include <cmath>
#include <limits>

#include "core/error.hpp"
#include "data/io/load_quantized.hpp"
#include "data/mesh/chamfer.hpp"
#include "data/mesh/quantize.hpp"
#include "data/mesh/surface_sampling.hpp"

namespace meshlm {

namespace {

constexpr double kInf = std::numeric_limits<double>::infinity();

// Extents of the vertices faces use (what normalize_to_unit_box measures).
Eigen::Vector3d used_extent(const Mesh& mesh) {
  Eigen::Vector3d lo = Eigen::Vector3d::Constant(kInf), hi = -lo;
  for (Eigen::Index f = 0; f < mesh.faces.rows(); ++f)
    for (int c = 0; c < 3; ++c) {
      const Eigen::Vector3d v = mesh.vertices.row(mesh.faces(f, c)).cast<double>().transpose();
      lo = lo.cwiseMin(v);
      hi = hi.cwiseMax(v);
    }
  return hi - lo;
}

Eigen::Vector3d cloud_extent(const Points3& cloud) {
  return (cloud.colwise().maxCoeff() - cloud.colwise().minCoeff()).cast<double>().transpose();
}

}  // namespace

QuantizedMesh stretch_mesh(const Mesh& mesh, const Eigen::Vector3d& factors, int bins, const std::string& source) {
  Mesh out = mesh;
  for (Eigen::Index v = 0; v < out.vertices.rows(); ++v)
    for (int k = 0; k < 3; ++k) out.vertices(v, k) = static_cast<float>(out.vertices(v, k) * factors(k));
  return quantize_and_clean(out, bins, source);
}

StretchFit fit_stretch(const Mesh& mesh, const PointCloud& cloud, const StretchFitOptions& o, const std::string& source) {
  MESHLM_CHECK(o.max_scale > 0, "stretch fit: max_scale must be positive (got " << o.max_scale << ")");
  MESHLM_CHECK(o.samples > 0 && o.max_evaluations > 0, "stretch fit: samples and max_evaluations must be positive");
  MESHLM_CHECK(mesh.faces.rows() > 0, "stretch fit: " << source << " has no faces");
  MESHLM_CHECK(cloud.rows() > 0, "stretch fit: the input cloud for " << source << " is empty");
  const Points3 target = cloud.topRows(std::min<Eigen::Index>(o.samples, cloud.rows())).leftCols<3>();
  const double bound = std::log1p(o.max_scale);
  StretchFit best;
  auto score = [&](Eigen::Vector3d log_f, StretchFit* into) {
    log_f = log_f.cwiseMax(-bound).cwiseMin(bound);
    ++best.evaluations;
    QuantizedMesh q;
    try {
      q = stretch_mesh(mesh, log_f.array().exp().matrix(), o.bins, source);
    } catch (const Error&) {
      return kInf;  // the stretch collapsed every face at this quantization
    }
    Mesh m = dequantize(q);
    // The same samples' seed for every stretch: scores differ by the stretch, not by the draw.
    const double d = chamfer_distance(sample_surface(m, static_cast<int>(target.rows()), o.seed).leftCols<3>(), target);
    if (into && d < into->score) {
      into->score = d;
      into->factors = log_f.array().exp().matrix();
      into->mesh = std::move(m);
      into->quantized = std::move(q);
    }
    return d;
  };
  best.score = kInf;
  best.unstretched_score = score(Eigen::Vector3d::Zero(), &best);
  MESHLM_CHECK(std::isfinite(best.unstretched_score), "stretch fit: " << source << " has no faces left at " << o.bins << " bins");
  // Start where the bounding boxes agree, if that is nearer.
  const Eigen::Vector3d box = cloud_extent(target).cwiseQuotient(used_extent(mesh).cwiseMax(1e-9)).cwiseMax(1e-9);
  Eigen::Vector3d start = box.array().log().matrix();
  // A stretch equal on all axes is undone by the unit box: centred so that
  // the clamp to the range cuts as little as it can.
  start = (start.array() - start.mean()).matrix();
  score(start, &best);
  Eigen::Vector3d at = best.factors.array().log().matrix();
  double step = bound / 4;
  while (step > bound / 64 && best.evaluations < o.max_evaluations) {
    bool moved = false;
    for (int axis = 0; axis < 3 && best.evaluations < o.max_evaluations; ++axis)
      for (double sign : {1.0, -1.0}) {
        Eigen::Vector3d trial = at;
        trial(axis) += sign * step;
        const double before = best.score;
        score(trial, &best);
        if (best.score < before) {
          at = best.factors.array().log().matrix();
          moved = true;
          break;
        }
      }
    if (!moved) step /= 2;
  }
  return best;
}

}  // namespace meshlm
