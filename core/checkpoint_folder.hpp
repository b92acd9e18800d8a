// The layout of a run's checkpoints, without torch: RUN/checkpoints/step_<N>/
// with a manifest.json (size and FNV-1a hash of every file) written last.
// The trainer writes checkpoints; the trainer and the evaluator find and
// verify them here.
#pragma once

#include <cstdint>
#include <string>
#include <vector>

namespace meshlm {

// N of a folder named step_<N>, or -1.
long checkpoint_step(const std::string& dir);

// The newest complete checkpoint of a run, or "" when there is none.
std::string latest_checkpoint(const std::string& run_dir);

// The newest complete checkpoint that verifies, or "" when none does; each
// newer one that does not is added to `refused` as its verify_manifest error.
std::string newest_verified_checkpoint(const std::string& run_dir, std::vector<std::string>* refused);

// Bytes of the files under `dir` (0 when it does not exist).
std::uintmax_t folder_bytes(const std::string& dir);

// Fsyncs `files` in `dir` and writes their manifest.json (atomically, last).
void write_manifest(const std::string& dir, const std::vector<std::string>& files);

// Throws Error naming the file when one is missing, truncated or corrupt.
void verify_manifest(const std::string& dir);

// The model file a --checkpoint path names: a model file, a checkpoint
// folder (manifest verified) or a run folder (its newest checkpoint).
std::string resolve_model_file(const std::string& checkpoint);

}  // namespace meshlm
