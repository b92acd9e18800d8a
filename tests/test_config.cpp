// Config files: typed values, unknown keys with suggestions, file and line.
#include <catch2/catch.hpp>

#include <chrono>

#include "core/config_reader.hpp"
#include "core/error.hpp"
#include "tests/temp_dir.hpp"

using namespace meshlm;

TEST_CASE("config reader: values, defaults, nested mappings", "[config]") {
  ConfigReader r = ConfigReader::from_string("a: 3\nb: {c: true, d: 0.5}\n", "t.yaml");
  CHECK(r.get("a", 1) == 3);
  CHECK(r.get("missing", 7) == 7);
  ConfigReader b = r.child("b");
  CHECK(b.get("c", false));
  CHECK(b.get("d", 0.0) == 0.5);
  CHECK_NOTHROW(r.finish());
}

TEST_CASE("config reader: unknown keys name file, line and a suggestion", "[config][bad-input]") {
  ConfigReader r = ConfigReader::from_string("model:\n  decoder:\n    layres: 3\n", "m.yaml");
  ConfigReader d = r.child("model").child("decoder");
  d.get("layers", 2);
  CHECK_THROWS_WITH(r.finish(), Catch::Contains("m.yaml:3") && Catch::Contains("unknown key 'model.decoder.layres'") &&
                                    Catch::Contains("did you mean 'model.decoder.layers'"));
}

TEST_CASE("config reader: a wrong type names the key path and line", "[config][bad-input]") {
  ConfigReader r = ConfigReader::from_string("x: 1\ndecoder:\n  heads: many\n", "w.yaml");
  CHECK_THROWS_WITH(r.child("decoder").get("heads", 4), Catch::Contains("w.yaml:3") && Catch::Contains("heads") &&
                                                             Catch::Contains("an integer"));
  CHECK_THROWS_WITH(ConfigReader::from_string("a: [1,\n", "bad.yaml"), Catch::Contains("bad.yaml") && Catch::Contains("invalid YAML"));
  CHECK_THROWS_WITH(ConfigReader::from_file("/no/such.yaml"), Catch::Contains("/no/such.yaml"));
}

TEST_CASE("config reader: an empty value is an empty string, also from an override", "[config]") {
  test::TempDir dir;
  const std::string file = dir.file("e.yaml", "train:\n  eval_data:\n  name: x\n");
  ConfigReader r = ConfigReader::from_file(file, {"train.name="});
  CHECK(r.child("train").get("eval_data", std::string("default")).empty());
  CHECK(r.child("train").get("name", std::string("default")).empty());
  CHECK_THROWS_WITH(ConfigReader::from_string("n:\n", "n.yaml").get("n", 3), Catch::Contains("an integer"));
}

// Every shipped run config starts with `defaults:`; errors must still point
// at the file and line where the key stands, at any depth, or at the
// command-line override that put it there.
TEST_CASE("config reader: file and line through defaults, and overrides named as given", "[config][bad-input]") {
  test::TempDir dir;
  dir.file("model/base.yaml", "model:\n  decoder:\n    layers: 2\n    heads: four\n");
  dir.file("train/mid.yaml", "defaults: [../model/base.yaml]\ntrain:\n  lr: 0.1\n  steps: 3\n");
  const std::string typo = dir.file("train/typo.yaml", "defaults: [mid.yaml]\n# a comment\n\ntrain:\n  stpes: 5\n");
  const std::string type = dir.file("train/type.yaml", "defaults: [mid.yaml]\n# a comment\n\ntrain:\n  steps: two\n");
  auto read_all = [](ConfigReader r) {
    ConfigReader t = r.child("train");
    t.get("steps", 1);
    t.get("lr", 0.0);
    r.child("model").child("decoder").get("layers", 1);
    r.finish();
  };
  CHECK_THROWS_WITH(read_all(ConfigReader::from_file(typo)),
                    Catch::Contains("typo.yaml:5: unknown key 'train.stpes'") && Catch::Contains("did you mean 'train.steps'"));
  CHECK_THROWS_WITH(ConfigReader::from_file(type).child("train").get("steps", 1),
                    Catch::Contains("type.yaml:5: train.steps") && Catch::Contains("an integer"));
  // A value from two files down names that file and its line.
  CHECK_THROWS_WITH(ConfigReader::from_file(typo).child("model").child("decoder").get("heads", 1),
                    Catch::Contains("model/base.yaml:4: model.decoder.heads"));
  // An included key that the top file overrides is blamed on the top file.
  CHECK_THROWS_WITH(ConfigReader::from_file(dir.file("train/over.yaml", "defaults: [mid.yaml]\nmodel:\n  decoder: {heads: x}\n"))
                        .child("model").child("decoder").get("heads", 1),
                    Catch::Contains("over.yaml:3: model.decoder.heads"));
  // Command-line mistakes are the override's, not a file's.
  const std::string file = dir.path("train/mid.yaml");
  CHECK_THROWS_WITH(read_all(ConfigReader::from_file(file, {"train.stpes=3"})),
                    Catch::Contains("override train.stpes=3: unknown key 'train.stpes'"));
  CHECK_THROWS_WITH(ConfigReader::from_file(file, {"train.steps=two"}).child("train").get("steps", 1),
                    Catch::Contains("override train.steps=two: train.steps"));
  CHECK_THROWS_WITH(read_all(ConfigReader::from_file(file, {"extra={a: 1}"})),
                    Catch::Contains("override extra={a: 1}: unknown key 'extra'"));
  // Values that merged correctly are still read.
  ConfigReader ok = ConfigReader::from_file(file, {"train.steps=7"});
  CHECK(ok.child("train").get("steps", 1) == 7);
  CHECK(ok.child("train").get("lr", 0.0) == 0.1);
  CHECK(ok.child("model").child("decoder").get("layers", 1) == 2);
}

TEST_CASE("config reader: nested aliases that expand to billions of values are refused quickly", "[config][bad-input]") {
  // Nine levels of nine references: 9^9 (387 million) values from 1 KB.
  std::string yaml = "l0: &l0 [x, x, x, x, x, x, x, x, x]\n";
  for (int level = 1; level < 9; ++level) {
    const std::string prev = "*l" + std::to_string(level - 1);
    yaml += "l" + std::to_string(level) + ": &l" + std::to_string(level) + " [" + prev;
    for (int i = 1; i < 9; ++i) yaml += ", " + prev;
    yaml += "]\n";
  }
  const auto t0 = std::chrono::steady_clock::now();
  CHECK_THROWS_WITH(ConfigReader::from_string(yaml, "bomb.yaml"),
                    Catch::Contains("bomb.yaml") && Catch::Contains("nested aliases"));
  test::TempDir dir;
  const std::string path = dir.file("bomb.yaml", yaml);
  CHECK_THROWS_WITH(ConfigReader::from_file(path), Catch::Contains(path) && Catch::Contains("more than 100000 values"));
  CHECK(std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count() < 5.0);
  // An alias or two, as a person writes them, still reads.
  ConfigReader ok = ConfigReader::from_string("base: &b {lr: 0.1}\ntrain: *b\n", "ok.yaml");
  CHECK(ok.child("train").get("lr", 0.0) == 0.1);
}
