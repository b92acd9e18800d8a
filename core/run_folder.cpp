#include "core/run_folder.hpp"

#include <nlohmann/json.hpp>

#include <fstream>

#include "core/checkpoint_folder.hpp"
#include "core/config_reader.hpp"
#include "core/error.hpp"

namespace meshlm {

namespace fs = std::filesystem;

std::optional<RunFolder> RunFolder::containing(const std::string& path) {
  fs::path p = fs::absolute(path);
  if (fs::is_regular_file(p)) p = p.parent_path();
  for (int up = 0; up < 3 && !p.empty(); ++up, p = p.parent_path())
    if (fs::exists(p / "config.yaml")) return RunFolder(p);
  return std::nullopt;
}

int RunFolder::train_points() const {
  return ConfigReader::from_file(config_path()).child("train").require<int>("points");
}

std::string RunFolder::train_data() const {
  return ConfigReader::from_file(config_path()).child("train").get("train_data", std::string());
}

std::string RunFolder::objective() const {
  return ConfigReader::from_file(config_path()).child("train").get("objective", std::string("mesh"));
}

RunFolder::Progress RunFolder::progress() const {
  const std::string last = latest_checkpoint(dir_.string());
  if (last.empty()) return {};
  Progress p;
  p.step = checkpoint_step(last);
  std::ifstream in(fs::path(last) / "state.json");
  const nlohmann::json s = nlohmann::json::parse(in, nullptr, false);
  if (!s.is_discarded()) p.tokens = s.value("tokens", 0L);
  return p;
}

void RunFolder::require_trained_decoder(const std::string& checkpoint) const {
  MESHLM_CHECK(objective() != "occupancy",
               checkpoint << ": a run of train.objective occupancy (" << config_path()
                          << "), which trained the encoder alone: its decoder was never trained. Score it with "
                             "`meshlm eval-occupancy`, or start a mesh run from it with model.encoder.init");
}

}  // namespace meshlm
