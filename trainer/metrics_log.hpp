// RUN/metrics.jsonl (one JSON object per logged step), RUN/loss.svg, a
// loss curve a person can open without a notebook, and the same scalars as
// a TensorBoard event file (RUN/events.out.tfevents.*; tags in
// tensorboard_scalars).
#pragma once

#include <memory>
#include <string>
#include <utility>
#include <vector>

#include "core/tfevents.hpp"

namespace meshlm {

struct MetricsLine {
  long step = 0;
  double loss = 0, lr = 0;
  // Throughput since the previous log line; only log steps measure it (0:
  // not measured, and then not written).
  double tokens_per_s = 0, seconds_per_step = 0;
  std::string precision;  // the products' precision that throughput was measured in (train.precision resolved)
  long train_tokens = 0;  // predicted training tokens so far, over all ranks
  bool has_val = false;
  double val_loss = 0, val_perplexity = 0;
  bool has_iou = false;  // occupancy pretraining's validation
  double val_iou = 0;
};

class MetricsLog {
 public:
  // Keeps the lines of an earlier run up to `resume_step` (dropping any
  // written after the checkpoint it resumes from).
  MetricsLog(const std::string& run_dir, long resume_step);
  ~MetricsLog();
  void append(const MetricsLine& line);
  void write_curve() const;
  const std::vector<MetricsLine>& lines() const { return lines_; }

 private:
  std::string path_, svg_;
  std::vector<MetricsLine> lines_;
  std::unique_ptr<EventFileWriter> events_;
};

// A metrics line as TensorBoard scalars: train/loss, train/lr,
// train/train_tokens, train/tokens_per_s and train/s_per_step (where
// measured), val/loss with val/perplexity or val/iou.
std::vector<std::pair<std::string, double>> tensorboard_scalars(const MetricsLine& line);

std::vector<MetricsLine> read_metrics(const std::string& path);

}  // namespace meshlm
