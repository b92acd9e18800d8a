// What a training run hands its probe after a checkpoint (train.probe.*):
// the trainer decides when, eval generates and scores, the CLI joins the two
// (trainer and eval do not include each other).
#pragma once

#include <functional>
#include <string>

namespace meshlm {

struct ProbeRequest {
  std::string run_dir, checkpoint, data;  // data: prepared .h5 of shapes the run does not train on
  long step = 0;
  double train_seconds = 0;  // training time of the run so far, resumes included, probes excluded
  long shapes = 16;          // the data's first shapes, the same at every probe
  int samples = 2048;        // surface samples per mesh for the metrics
  bool greedy = true;        // else eval's sampling, seed 0: a function of the weights either way
  int threads = 1;           // the run's current thread count
};

using ProbeHook = std::function<void(const ProbeRequest&)>;

}  // namespace meshlm
