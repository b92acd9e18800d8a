// `meshlm eval-occupancy`: a pretrained encoder judged on held-out shapes,
// occupancy IoU per shape with its interval, and the reconstruction
// (marching cubes of the predicted occupancy) beside the ground truth in
// report.html.
#pragma once

#include <string>
#include <vector>

#include "eval/bootstrap.hpp"

namespace meshlm {

struct OccupancyEvalOptions {
  std::string checkpoint;  // a run folder, a checkpoint folder or a model file
  std::string data;        // prepared .h5 with occupancy samples
  std::string out = "eval-occupancy-out";
  int points = 0;          // encoder points; 0: the run's train.points
  long limit = 0;          // shapes scored (0: all)
  int grid = 64;           // reconstruction grid per axis
  int report_samples = 6;  // reconstructed and shown
  int threads = 0;         // 0: all cores
  BootstrapOptions bootstrap;
};

struct OccupancyEvalSummary {
  Interval iou, iou_volume;  // per-shape means with 95% intervals
  double accuracy = 0, loss = 0;
  long shapes = 0;
  std::string checkpoint, data;
  std::vector<std::string> uids;
  std::vector<double> per_shape_iou;
};

// Writes summary.json, shapes.csv, meshes/*.obj and report.html into `out`.
OccupancyEvalSummary run_occupancy_evaluation(const OccupancyEvalOptions& options);

}  // namespace meshlm
