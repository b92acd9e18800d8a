// RUN/metrics.jsonl (one JSON object per logged step) and RUN/loss.svg, a
// loss curve a person can open without a notebook.
#pragma once

#include <string>
#include <vector>

namespace meshlm {

struct MetricsLine {
  long step = 0;
  double loss = 0, lr = 0;
  // Throughput since the previous log line; only log steps measure it (0:
  // not measured, and then not written).
  double tokens_per_s = 0, seconds_per_step = 0;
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
  void append(const MetricsLine& line);
  void write_curve() const;
  const std::vector<MetricsLine>& lines() const { return lines_; }

 private:
  std::string path_, svg_;
  std::vector<MetricsLine> lines_;
};

std::vector<MetricsLine> read_metrics(const std::string& path);

}  // namespace meshlm
