// train.probe.*: during a training run, what its generations on shapes it
// never saw score, against training hours. Each probe evaluates the run's
// newest checkpoint on the same first shapes of a held-out dataset (greedy,
// or sampled with a fixed seed: a probe is a function of the weights), writes the evaluation to
// RUN/probe/step_N/ (report.html included), a line to RUN/probe.jsonl and
// redraws RUN/probe.svg: CD with its interval, and the sampling floor.
#pragma once

#include "core/probe_log.hpp"
#include "core/probe_request.hpp"

namespace meshlm {

void run_probe(const ProbeRequest& request);

}  // namespace meshlm
