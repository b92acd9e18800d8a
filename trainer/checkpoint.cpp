#include "trainer/checkpoint.hpp"

#include <ATen/CPUGeneratorImpl.h>
#include <fcntl.h>
#include <unistd.h>

#include <algorithm>
#include <filesystem>
#include <fstream>
#include <nlohmann/json.hpp>
#include <regex>

#include "data/error.hpp"
#include "model/model_file.hpp"
#include "model/weights.hpp"

namespace meshlm {

namespace fs = std::filesystem;

namespace {

std::uint64_t file_hash(const fs::path& p) {
  std::ifstream in(p, std::ios::binary);
  std::uint64_t h = 1469598103934665603ull;
  char buf[1 << 16];
  while (in.read(buf, sizeof(buf)) || in.gcount() > 0) {
    for (std::streamsize i = 0; i < in.gcount(); ++i) h = (h ^ static_cast<unsigned char>(buf[i])) * 1099511628211ull;
  }
  return h;
}

void fsync_path(const fs::path& p) {
  const int fd = ::open(p.c_str(), O_RDONLY);
  if (fd >= 0) {
    ::fsync(fd);
    ::close(fd);
  }
}

long step_of(const fs::path& dir) {
  static const std::regex re("step_(\\d+)");
  std::smatch m;
  const std::string name = dir.filename().string();
  return std::regex_match(name, m, re) ? std::stol(m[1]) : -1;
}

}  // namespace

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
  nlohmann::json s = {{"step", state.step}, {"epoch", state.epoch}, {"batch_in_epoch", state.batch_in_epoch},
                      {"best_val_loss", state.best_val_loss}, {"best_step", state.best_step}};
  std::ofstream(tmp / "state.json") << s.dump(2) << "\n";
  nlohmann::json manifest;
  for (const char* f : {"model.safetensors", "optimizer.pt", "rng.pt", "state.json"}) {
    fsync_path(tmp / f);
    manifest[f] = {{"size", fs::file_size(tmp / f)}, {"fnv1a64", file_hash(tmp / f)}};
  }
  std::ofstream(tmp / "manifest.json") << manifest.dump(2) << "\n";
  fsync_path(tmp / "manifest.json");
  fs::remove_all(final_dir, ec);
  fs::rename(tmp, final_dir, ec);
  MESHLM_CHECK(!ec, final_dir.string() << ": cannot rename checkpoint: " << ec.message());
  fsync_path(root);
  return final_dir.string();
}

std::string latest_checkpoint(const std::string& run_dir) {
  const fs::path root = fs::path(run_dir) / "checkpoints";
  std::error_code ec;
  if (!fs::is_directory(root, ec)) return "";
  long best = -1;
  std::string path;
  for (const auto& e : fs::directory_iterator(root, ec)) {
    const long s = step_of(e.path());
    if (s > best && fs::exists(e.path() / "manifest.json")) {
      best = s;
      path = e.path().string();
    }
  }
  return path;
}

TrainState load_checkpoint(const std::string& dir, MeshLMImpl& model, torch::optim::Optimizer& optimizer) {
  const fs::path d(dir);
  MESHLM_CHECK(fs::exists(d / "manifest.json"), dir << ": not a complete checkpoint (no manifest.json)");
  nlohmann::json manifest;
  try {
    manifest = nlohmann::json::parse(std::ifstream(d / "manifest.json"));
  } catch (const nlohmann::json::exception& e) {
    MESHLM_FAIL(dir << ": corrupt manifest.json: " << e.what());
  }
  for (const auto& [file, entry] : manifest.items()) {
    const fs::path p = d / file;
    MESHLM_CHECK(fs::exists(p), dir << ": checkpoint file " << file << " is missing");
    MESHLM_CHECK(fs::file_size(p) == entry["size"].get<std::uintmax_t>(),
                 dir << ": " << file << " has " << fs::file_size(p) << " bytes, the manifest says " << entry["size"] << " (truncated?)");
    MESHLM_CHECK(file_hash(p) == entry["fnv1a64"].get<std::uint64_t>(), dir << ": " << file << " does not match its checksum (corrupt)");
  }
  const SafetensorsFile weights = read_safetensors((d / "model.safetensors").string());
  load_weights(model, weights, (d / "model.safetensors").string());
  torch::load(optimizer, (d / "optimizer.pt").string());
  torch::Tensor rng;
  torch::load(rng, (d / "rng.pt").string());
  at::Generator gen = at::detail::getDefaultCPUGenerator();
  gen.set_state(rng);
  const nlohmann::json s = nlohmann::json::parse(std::ifstream(d / "state.json"));
  TrainState state;
  state.step = s["step"];
  state.epoch = s["epoch"];
  state.batch_in_epoch = s["batch_in_epoch"];
  state.best_val_loss = s["best_val_loss"];
  state.best_step = s["best_step"];
  return state;
}

void prune_checkpoints(const std::string& run_dir, int keep_last, long best_step) {
  const fs::path root = fs::path(run_dir) / "checkpoints";
  std::vector<std::pair<long, fs::path>> all;
  std::error_code ec;
  for (const auto& e : fs::directory_iterator(root, ec))
    if (step_of(e.path()) >= 0) all.emplace_back(step_of(e.path()), e.path());
  std::sort(all.rbegin(), all.rend());
  for (std::size_t i = static_cast<std::size_t>(keep_last); i < all.size(); ++i)
    if (all[i].first != best_step) fs::remove_all(all[i].second, ec);
}

}  // namespace meshlm
