// RUN/probe.jsonl, the record a training run's probe keeps (train.probe.*):
// a line per probed checkpoint. The run's probe.svg draws it; a sweep's
// probes.svg draws its runs' records side by side, on one time axis.
#pragma once

#include <string>
#include <vector>

namespace meshlm {

struct ProbeLine {
  long step = 0;
  double hours = 0;
  double cd = 0, cd_lo = 0, cd_hi = 0, floor_cd = 0;  // as summary.json (plotted x10^-2)
  double condition_accuracy = 0;
  long samples = 0, decoded = 0;
};

// The file's lines; a line cut by a crash is skipped, a missing file is none.
std::vector<ProbeLine> read_probe_lines(const std::string& path);

// Replaces the file whole (atomically).
void write_probe_lines(const std::string& path, const std::vector<ProbeLine>& lines);

struct ProbeCurve {
  std::string name;
  std::vector<ProbeLine> lines;
};

// CD x10^-2 against training hours, with intervals, a colour per curve, and
// the sampling floor: one grey line where every curve probed the same
// shapes alike (the same floor), else one per curve in its colour.
std::string probe_svg(const std::vector<ProbeCurve>& curves);

}  // namespace meshlm
