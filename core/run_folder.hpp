// A training run's folder as its readers need it: the settings of
// RUN/config.yaml that eval, generate and sweeps go by, and how far its
// checkpoints got (RUN/checkpoints/step_N/state.json). The one reader of
// those files outside the trainer, which writes them.
#pragma once

#include <filesystem>
#include <optional>
#include <string>

namespace meshlm {

class RunFolder {
 public:
  // The run folder `path` is in: the folder itself, a step folder
  // RUN/checkpoints/step_N, or a file in either; nothing outside a run.
  static std::optional<RunFolder> containing(const std::string& path);
  // The run that is or will be at `dir` (its files may not exist yet).
  static RunFolder at(const std::filesystem::path& dir) { return RunFolder(dir); }

  const std::filesystem::path& dir() const { return dir_; }
  std::string config_path() const { return (dir_ / "config.yaml").string(); }

  int train_points() const;
  std::string train_data() const;
  // train.objective: "mesh", or "occupancy" for an encoder pretraining,
  // whose decoder was never trained.
  std::string objective() const;

  // Step and training tokens of the newest checkpoint (0, 0 without one).
  struct Progress {
    long step = 0, tokens = 0;
  };
  Progress progress() const;

  // Throws naming `checkpoint` when the run trained only its encoder: its
  // decoder's generations would be noise that looks like a result.
  void require_trained_decoder(const std::string& checkpoint) const;

 private:
  explicit RunFolder(std::filesystem::path dir) : dir_(std::move(dir)) {}
  std::filesystem::path dir_;
};

}  // namespace meshlm
