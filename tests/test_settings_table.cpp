// The settings tables (core/settings_table.hpp): a key added to a table is
// read, written to config.yaml and listed by --help with nothing else
// changed, and each config struct's table covers what its reader asks for.
#include <catch2/catch.hpp>

#include <algorithm>

#include "core/settings_table.hpp"
#include "trainer/train_config.hpp"

using namespace meshlm;

namespace {

// The train table with one more setting in an existing section and one in
// a new section, as a developer would add them.
struct ExtendedTrain {
  TrainConfig train;
  int probe_extra = 5;
  double schedule_floor = 0.25;
};

template <typename Config, typename F>
void extended_table(Config& c, F&& f) {
  TrainConfig::for_each_setting(c.train, f);
  f("probe", "extra", c.probe_extra, "a key added to an existing section");
  f("schedule", "floor", c.schedule_floor, "a key in a section of its own");
}

std::string emitted(const ExtendedTrain& c) {
  YAML::Emitter y;
  y << YAML::BeginMap;
  emit_settings(y, [&](auto&& f) { extended_table(c, f); });
  y << YAML::EndMap;
  return y.c_str();
}

}  // namespace

TEST_CASE("a key added to a copy of the train table is read, written and listed", "[config]") {
  ExtendedTrain c;
  ConfigReader r = ConfigReader::from_string("steps: 7\nprobe: {shapes: 3, extra: 11}\nschedule: {floor: 0.5}\n", "extended");
  read_settings(r, [&](auto&& f) { extended_table(c, f); });
  r.finish();  // nothing left unread
  CHECK(c.probe_extra == 11);
  CHECK(c.schedule_floor == 0.5);
  CHECK(c.train.steps == 7);
  CHECK(c.train.probe_shapes == 3);

  const YAML::Node written = YAML::Load(emitted(c));
  CHECK(written["probe"]["extra"].as<int>() == 11);
  CHECK(written["probe"]["shapes"].as<int>() == 3);
  CHECK(written["schedule"]["floor"].as<double>() == 0.5);
  CHECK(written["steps"].as<long>() == 7);

  // Written and read again: the same values, defaults included.
  ExtendedTrain back;
  ConfigReader again = ConfigReader::from_string(emitted(c), "written");
  read_settings(again, [&](auto&& f) { extended_table(back, f); });
  again.finish();
  CHECK(back.probe_extra == 11);
  CHECK(back.schedule_floor == 0.5);
  CHECK(back.train.lr == c.train.lr);
  CHECK(back.train.betas == c.train.betas);
  CHECK(emitted(back) == emitted(c));

  const ExtendedTrain defaults;
  const std::vector<SettingRow> rows = list_settings("train", [&](auto&& f) { extended_table(defaults, f); });
  auto row = [&](const std::string& key) {
    auto it = std::find_if(rows.begin(), rows.end(), [&](const SettingRow& s) { return s.key == key; });
    REQUIRE(it != rows.end());
    return *it;
  };
  CHECK(row("train.probe.extra").value == "5");  // the member's initializer is the listed default
  CHECK(row("train.probe.extra").doc == "a key added to an existing section");
  CHECK(row("train.schedule.floor").value == "0.25");
  CHECK(row("train.steps").value == std::to_string(TrainConfig{}.steps));
}

TEST_CASE("a key that no table has is still refused by name", "[config][bad-input]") {
  ExtendedTrain c;
  ConfigReader r = ConfigReader::from_string("probe: {shapse: 3}\n", "typo");
  read_settings(r, [&](auto&& f) { extended_table(c, f); });
  CHECK_THROWS_WITH(r.finish(), Catch::Contains("probe.shapse") && Catch::Contains("shapes"));
}

TEST_CASE("train --help lists every setting a run config's readers ask for", "[config]") {
  ConfigReader r = ConfigReader::from_string("train: {train_data: x.h5}\n", "minimal");
  RunConfig::read(r);
  const std::vector<SettingRow> rows = run_config_settings();
  for (const std::string& key : r.asked()) {
    INFO(key);
    CHECK(std::any_of(rows.begin(), rows.end(), [&](const SettingRow& s) { return s.key == key; }));
  }
  CHECK(rows.size() == r.asked().size());
  for (const SettingRow& s : rows) {
    INFO(s.key);
    CHECK_FALSE(s.doc.empty());
  }
}
