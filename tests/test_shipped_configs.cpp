// Every YAML file under configs/ reads through the reader its subcommand
// uses: a renamed key or a wrong value in a shipped config fails here, not
// an hour into a user's run.
#include <catch2/catch.hpp>

#include <filesystem>

#include "core/config_reader.hpp"
#include "data/prepare/prepare.hpp"
#include "model/model_config.hpp"
#include "sweep/sweep.hpp"
#include "trainer/train_config.hpp"

using namespace meshlm;
namespace fs = std::filesystem;

namespace {

std::vector<std::string> yaml_files(const std::string& folder) {
  std::vector<std::string> out;
  for (const auto& entry : fs::directory_iterator(fs::path(MESHLM_SOURCE_DIR) / "configs" / folder))
    if (entry.path().extension() == ".yaml") out.push_back(entry.path().string());
  return out;
}

}  // namespace

TEST_CASE("every shipped config reads: model, data, train and sweep files", "[config]") {
  std::size_t read = 0;
  for (const std::string& path : yaml_files("model")) {
    INFO(path);
    CHECK_NOTHROW(ModelConfig::from_file(path).validate());
    ++read;
  }
  for (const std::string& path : yaml_files("data")) {
    INFO(path);
    CHECK_NOTHROW([&] {
      ConfigReader root = ConfigReader::from_file(path);
      PrepareConfig::read(root.child("data"));
      root.finish();
    }());
    ++read;
  }
  for (const std::string& path : yaml_files("train")) {
    INFO(path);
    CHECK_NOTHROW(RunConfig::from_file(path, {}));
    ++read;
  }
  for (const std::string& path : yaml_files("sweeps")) {
    INFO(path);
    CHECK_NOTHROW(SweepConfig::from_file(path));  // with every variant's resolved run config
    ++read;
  }
  CHECK(read >= 18);
}
