#include "trainer/checkpoint.hpp"

#include <ATen/CPUGeneratorImpl.h>

#include <algorithm>
#include <filesystem>
#include <fstream>
#include <nlohmann/json.hpp>

#include "core/atomic_file.hpp"
#include "core/checkpoint_folder.hpp"
#include "core/error.hpp"
#include "model/model_file.hpp"
#include "model/weights.hpp"

namespace meshlm {

namespace fs = std::filesystem;

std::string save_checkpoint(const std::string& run_dir, MeshLMImpl& model, torch::optim::Optimizer& optimizer,
                            const TrainState& state) {
  const fs::path root = fs::path(run_dir) / "checkpoints";
  const fs::path final_dir = root / ("step_" + std::to_string(state.step));
  const fs::path tmp = root / ("step_" + std::to_string(state.step) + ".tmp");
  std::error_code ec;
  fs::remove_all(tmp, ec);
  fs::create_directories(tmp, ec);
  MESHLM_CHECK(!ec, tmp.string() << ": cannot create checkpoint folder: " << ec.message());
  save_model(model, (tmp / "model.safetensors").string());
  torch::save(optimizer, (tmp / "optimizer.pt").string());
  torch::save(at::detail::getDefaultCPUGenerator().get_state(), (tmp / "rng.pt").string());
  nlohmann::json s = {{"format", kCheckpointFormat}, {"step", state.step}, {"epoch", state.epoch}, {"position_in_epoch", state.position_in_epoch},
                      {"best_val_loss", state.best_val_loss}, {"best_step", state.best_step},
                      {"tokens", state.tokens}};
  write_file_atomically(tmp / "state.json", s.dump(2) + "\n");
  write_manifest(tmp.string(), {"model.safetensors", "optimizer.pt", "rng.pt", "state.json"});
  move_into_place(tmp, final_dir);
  return final_dir.string();
}

TrainState load_checkpoint(const std::string& dir, MeshLMImpl& model, torch::optim::Optimizer& optimizer) {
  const fs::path d(dir);
  verify_manifest(dir);
  const nlohmann::json s = nlohmann::json::parse(std::ifstream(d / "state.json"));
  const int format = s.value("format", 0);
  MESHLM_CHECK(format == kCheckpointFormat, (d / "state.json").string()
                                                << ": checkpoint format " << format << ", this meshlm reads format "
                                                << kCheckpointFormat << " (start the run over in a new folder)");
  const SafetensorsFile weights = read_safetensors((d / "model.safetensors").string());
  load_weights(model, weights, (d / "model.safetensors").string());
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
