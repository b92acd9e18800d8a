// Every YAML file under configs/ reads through the reader its subcommand
// uses: a renamed key or a wrong value in a shipped config fails here, not
// an hour into a user's run.
#include <catch2/catch.hpp>

#include <cmath>
#include <filesystem>

#include "core/config_reader.hpp"
#include "data/prepare/prepare.hpp"
#include "model/mesh_lm.hpp"
#include "model/model_config.hpp"
#include "sweep/sweep.hpp"
#include "trainer/train_config.hpp"
#include "tests/temp_dir.hpp"
#include "tests/test_meshes.hpp"

using namespace meshlm;
namespace fs = std::filesystem;

namespace {

std::vector<std::string> yaml_files(const std::string& folder) {
  std::vector<std::string> out;
  for (const auto& entry : fs::directory_iterator(fs::path(MESHLM_SOURCE_DIR) / "configs" / folder))
    if (entry.path().extension() == ".yaml") out.push_back(entry.path().string());
  return out;
}

bool has_key_path(const YAML::Node& node, const std::string& path) {
  const std::size_t dot = path.find('.');
  if (!node.IsMap()) return false;
  const YAML::Node value = node[path.substr(0, dot)];
  if (!value) return false;
  return dot == std::string::npos || has_key_path(value, path.substr(dot + 1));
}

std::string without_first_line(const std::string& text) { return text.substr(text.find('\n') + 1); }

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

// A run folder's config.yaml is what eval, generate and a resume read the
// run's settings from: a setting left out of it would silently be its
// default there.
TEST_CASE("a run's config.yaml names every setting the run was read with and reads back to the same run", "[config]") {
  test::TempDir dir;
  for (const std::string& path : yaml_files("train")) {
    INFO(path);
    ConfigReader r = ConfigReader::from_file(path, {"train.probe.greedy=false", "train.probe.shapes=5", "train.lr=0.000333333333333333"});
    const RunConfig c = RunConfig::read(r);
    const YAML::Node resolved = YAML::Load(c.resolved_yaml);
    const std::vector<std::string> asked = r.asked();
    CHECK(asked.size() >= 60);
    for (const std::string& key : asked) {
      INFO(key);
      CHECK(has_key_path(resolved, key));
    }
    const RunConfig back = RunConfig::from_file(dir.file("config.yaml", c.resolved_yaml), {});
    CHECK_FALSE(back.train.probe_greedy);
    CHECK(back.train.probe_shapes == 5);
    CHECK(back.train.lr == 0.000333333333333333);  // all 17 digits, not a stream's default 6
    CHECK(without_first_line(back.resolved_yaml) == without_first_line(c.resolved_yaml));
  }
}

// A size or divisor a config can set, at 0 or -1, is refused with an error
// naming its key, or the model it gives builds and runs: never a crash (a
// division by zero in the encoder's heads ended the process with SIGFPE).
TEST_CASE("every number in a run's config at 0 and -1 is refused by name or gives a model that runs", "[config][bad-input]") {
  test::TempDir dir;
  const std::string tiny = (fs::path(MESHLM_SOURCE_DIR) / "configs" / "train" / "tiny.yaml").string();
  ConfigReader r = ConfigReader::from_file(tiny);
  const RunConfig base = RunConfig::read(r);
  const YAML::Node resolved = YAML::Load(base.resolved_yaml);
  const QuantizedMesh tetra = test::make_mesh({{0, 0, 0}, {9, 0, 0}, {0, 9, 0}, {0, 0, 9}}, {{0, 1, 2}, {0, 1, 3}, {0, 2, 3}, {1, 2, 3}});
  int numbers = 0, refused = 0, built = 0;
  for (const std::string& key : r.asked()) {
    YAML::Node node = YAML::Clone(resolved);
    std::string rest = key;
    for (std::size_t dot; (dot = rest.find('.')) != std::string::npos; rest = rest.substr(dot + 1)) node = node[rest.substr(0, dot)];
    const YAML::Node leaf = node[rest];
    if (!leaf.IsScalar()) continue;
    double value = 0;
    if (!YAML::convert<double>::decode(leaf, value) || leaf.as<std::string>() == "true" || leaf.as<std::string>() == "false") continue;
    ++numbers;
    for (const char* bad : {"0", "-1"}) {
      INFO(key << "=" << bad);
      RunConfig c;
      try {
        c = RunConfig::from_file(tiny, {key + "=" + bad});
      } catch (const Error& e) {
        CHECK_THAT(e.what(), Catch::Contains(rest));
        ++refused;
        continue;
      }
      if (key.rfind("model.", 0) != 0) continue;
      MeshLM model(c.model);
      torch::NoGradGuard no_grad;
      const Encoded seq = make_tokenizer(c.model.tokenizer, c.model.tokenizer_options())->encode(tetra);
      const LossOutput out = model->forward(torch::rand({1, 16, 6}), make_token_batch({seq}));
      CHECK(std::isfinite(out.loss.item<double>()));
      ++built;
    }
  }
  CHECK(numbers >= 40);
  CHECK(refused >= 40);
  CHECK(built >= 5);
}
