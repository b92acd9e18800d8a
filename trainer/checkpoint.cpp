#include "trainer/checkpoint.hpp"

#include <ATen/CPUGeneratorImpl.h>

#include <algorithm>
#include <filesystem>
#include <fstream>
#include <sstream>
#include <nlohmann/json.hpp>

#include "core/atomic_file.hpp"
#include "core/checkpoint_folder.hpp"
#include "core/error.hpp"
#include "model/model_file.hpp"
#include "model/weights.hpp"

namespace meshlm {

namespace fs = std::filesystem;

namespace {

// An exception's first line: c10's carry a stack trace after it.
std::string first_line(const std::string& what) { return what.substr(0, what.find('\n')); }

constexpr const char* kLiveWeights = "training.safetensors";

void write_checkpoint_files(const fs::path& tmp, MeshLMImpl& model, torch::optim::Optimizer& optimizer, const TrainState& state,
                            WeightAverage* average) {
  std::vector<std::string> files{"model.safetensors", "optimizer.pt", "rng.pt", "state.json"};
  if (average) {
    save_model(model, (tmp / kLiveWeights).string());
    files.push_back(kLiveWeights);
  }
  {
    AveragedWeights averaged(average);
    save_model(model, (tmp / "model.safetensors").string());
  }
  // Serialized in memory, then written with checks: LibTorch's file writer
  // finishes its zip in a destructor, and a full disk there is a throw from
  // a destructor (std::terminate, exit 134) instead of an error.
  std::ostringstream optimizer_bytes, rng_bytes;
  torch::save(optimizer, optimizer_bytes);
  torch::save(at::detail::getDefaultCPUGenerator().get_state(), rng_bytes);
  write_file_atomically(tmp / "optimizer.pt", optimizer_bytes.str());
  write_file_atomically(tmp / "rng.pt", rng_bytes.str());
  nlohmann::json s = {{"format", kCheckpointFormat}, {"step", state.step}, {"epoch", state.epoch}, {"position_in_epoch", state.position_in_epoch},
                      {"best_val_loss", state.best_val_loss}, {"best_step", state.best_step},
                      {"tokens", state.tokens}, {"train_seconds", state.train_seconds}};
  write_file_atomically(tmp / "state.json", s.dump(2) + "\n");
  write_manifest(tmp.string(), files);
}

}  // namespace

std::string save_checkpoint(const std::string& run_dir, MeshLMImpl& model, torch::optim::Optimizer& optimizer,
                            const TrainState& state, WeightAverage* average) {
  const fs::path root = fs::path(run_dir) / "checkpoints";
  const fs::path final_dir = root / ("step_" + std::to_string(state.step));
  const fs::path tmp = root / ("step_" + std::to_string(state.step) + ".tmp");
  std::error_code ec;
  fs::remove_all(tmp, ec);
  fs::create_directories(tmp, ec);
  MESHLM_CHECK(!ec, tmp.string() << ": cannot create checkpoint folder: " << ec.message() << free_space_note(root));
  try {
    write_checkpoint_files(tmp, model, optimizer, state, average);
    move_into_place(tmp, final_dir);
  } catch (const std::exception& e) {
    // A full disk (or any failed write): no partial folder stays behind to
    // be taken for a checkpoint, and the message says how to go on.
    const std::uintmax_t written = folder_bytes(tmp.string());
    fs::remove_all(tmp, ec);
    const std::string previous = latest_checkpoint(run_dir);  // the size to expect, and where to resume
    const std::uintmax_t needed = previous.empty() ? written : std::max(written, folder_bytes(previous));
    std::ostringstream size;
    size.precision(2);
    size << std::fixed << static_cast<double>(needed) / 1e6;
    MESHLM_FAIL(final_dir.string() << ": writing the checkpoint of step " << state.step << " failed: " << first_line(e.what())
                                   << "; a checkpoint of this run takes about " << size.str() << " MB, and after removing the partial folder there are"
                                   << free_space_note(root) << ". "
                                   << (previous.empty() ? std::string("there is no earlier checkpoint")
                                                        : "the newest complete checkpoint is " + previous)
                                   << ": free space, then rerun with --resume");
  }
  return final_dir.string();
}

TrainState load_checkpoint(const std::string& dir, MeshLMImpl& model, torch::optim::Optimizer& optimizer, WeightAverage* average) {
  const fs::path d(dir);
  verify_manifest(dir);
  const nlohmann::json s = nlohmann::json::parse(std::ifstream(d / "state.json"));
  const int format = s.value("format", 0);
  MESHLM_CHECK(format == kCheckpointFormat, (d / "state.json").string()
                                                << ": checkpoint format " << format << ", this meshlm reads format "
                                                << kCheckpointFormat << " (start the run over in a new folder)");
  load_weights(model, read_safetensors((d / "model.safetensors").string()), (d / "model.safetensors").string());
  if (average) average->reset();
  if (fs::exists(d / kLiveWeights)) load_weights(model, read_safetensors((d / kLiveWeights).string()), (d / kLiveWeights).string());
  torch::load(optimizer, (d / "optimizer.pt").string());
  torch::Tensor rng;
  torch::load(rng, (d / "rng.pt").string());
  at::Generator gen = at::detail::getDefaultCPUGenerator();
  gen.set_state(rng);
  TrainState state;
  state.step = s.at("step");
  state.epoch = s.at("epoch");
  state.position_in_epoch = s.at("position_in_epoch");
  state.best_val_loss = s.at("best_val_loss");
  state.best_step = s.at("best_step");
  state.tokens = s.at("tokens");
  state.train_seconds = s.value("train_seconds", 0.0);  // absent before the probe existed
  return state;
}

void prune_checkpoints(const std::string& run_dir, int keep_last, long best_step) {
  const fs::path root = fs::path(run_dir) / "checkpoints";
  std::vector<std::pair<long, fs::path>> all;
  std::error_code ec;
  for (const auto& e : fs::directory_iterator(root, ec))
    if (checkpoint_step(e.path().string()) >= 0) all.emplace_back(checkpoint_step(e.path().string()), e.path());
  std::sort(all.rbegin(), all.rend());
  for (std::size_t i = static_cast<std::size_t>(keep_last); i < all.size(); ++i)
    if (all[i].first != best_step) fs::remove_all(all[i].second, ec);
}

}  // namespace meshlm
