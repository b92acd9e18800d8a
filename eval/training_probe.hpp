// train.probe.*: during a training run, what its generations on shapes it
// never saw score, against training hours. Each probe evaluates the run's
// newest checkpoint on the same first shapes of a held-out dataset (greedy,
// so a probe is a function of the weights), writes the evaluation to
// RUN/probe/step_N/ (report.html included), a line to RUN/probe.jsonl and
// redraws RUN/probe.svg: CD with its interval, and the sampling floor.
#pragma once

#include <string>
#include <vector>

#include "core/training_probe.hpp"

namespace meshlm {

struct ProbeLine {
  long step = 0;
  double hours = 0;
  double cd = 0, cd_lo = 0, cd_hi = 0, floor_cd = 0;  // as summary.json (plotted x10^-2)
  double condition_accuracy = 0;
  long samples = 0, decoded = 0;
};

void run_probe(const ProbeRequest& request);

// RUN/probe.jsonl's lines (a line cut by a crash is skipped).
std::vector<ProbeLine> read_probe_lines(const std::string& path);

}  // namespace meshlm
