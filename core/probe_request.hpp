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
  // The training split for a model.reference run: retrieval's pick from it
  // is each probed shape's reference ("" for other models).
  std::string retrieval;
  // How its references are fitted (loader.reference_fit: eval --retrieval-fit).
  std::string retrieval_fit = "none";
  // "" for the held-out set (RUN/probe/, probe.jsonl), "seen" for the
  // training shapes (RUN/probe-seen/, probe-seen.jsonl).
  std::string set;
};

// RUN/<folder>/step_N and RUN/<folder>.jsonl of a probe set.
inline std::string probe_folder_name(const std::string& set) { return set.empty() ? "probe" : "probe-" + set; }

using ProbeHook = std::function<void(const ProbeRequest&)>;

}  // namespace meshlm
