// The run folder's TensorBoard event file, read back by an independent
// reader (tests/read_tfevents.py: its own CRC32C, protoc --decode_raw),
// holds exactly what metrics.jsonl holds, also after a resume.
#include <catch2/catch.hpp>

#include <filesystem>
#include <nlohmann/json.hpp>

#include "core/tfevents.hpp"
#include "tests/read_events.hpp"
#include "tests/temp_dir.hpp"
#include "tests/tiny_run.hpp"
#include "trainer/metrics_log.hpp"
#include "trainer/trainer.hpp"

using namespace meshlm;
namespace fs = std::filesystem;

namespace {

using test::event_files;
using test::read_events;

void check_events_match_metrics(const std::string& run) {
  const std::vector<std::string> files = event_files(run);
  REQUIRE(files.size() == 1);
  const std::vector<nlohmann::json> events = read_events(files[0]);
  const std::vector<MetricsLine> lines = read_metrics(run + "/metrics.jsonl");
  REQUIRE(!events.empty());
  CHECK(events[0]["file_version"] == "brain.Event:2");
  REQUIRE(events.size() == lines.size() + 1);
  for (std::size_t i = 0; i < lines.size(); ++i) {
    const nlohmann::json& e = events[i + 1];
    INFO("step " << lines[i].step);
    CHECK(e["step"] == lines[i].step);
    const auto want = tensorboard_scalars(lines[i]);
    REQUIRE(e["values"].size() == want.size());
    for (const auto& [tag, value] : want) {
      INFO(tag);
      REQUIRE(e["values"].contains(tag));
      CHECK(e["values"][tag].get<double>() == Approx(value).epsilon(1e-6));  // stored as float32
    }
  }
}

}  // namespace

TEST_CASE("CRC-32C matches the standard check value", "[tensorboard]") {
  CHECK(crc32c("123456789", 9) == 0xE3069283u);  // the catalogue's check value for CRC-32C
}

TEST_CASE("TensorBoard events: every scalar of metrics.jsonl, read back independently, also after a resume",
          "[tensorboard][trainer]") {
  test::TempDir dir;
  test::prepare_data(dir);
  const std::string config = test::write_config(dir);
  const std::string run = dir.path("run");
  run_training({config, run, false, {"train.steps=10", "train.log_every=2", "train.eval_every=4"}, true, 0});
  check_events_match_metrics(run);
  bool has_val = false;
  for (const auto& m : read_metrics(run + "/metrics.jsonl")) has_val |= m.has_val;
  CHECK(has_val);  // val/loss and val/perplexity are among the tags checked
  // Resumed from step 10 to 14: one file again, holding the whole run.
  run_training({config, run, true, {"train.steps=14", "train.log_every=2", "train.eval_every=4"}, true, 0});
  check_events_match_metrics(run);
  CHECK(read_metrics(run + "/metrics.jsonl").back().step == 14);
}
