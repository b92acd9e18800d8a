// Reading a YAML mapping into typed settings, with errors that name the key
// path, the file and the line, and a suggestion for a misspelt key.
//
//   ConfigReader r = ConfigReader::from_file("configs/model/tiny.yaml");
//   int layers = r.child("decoder").get("layers", 12);
//   r.finish();   // unknown keys anywhere below r are errors now
#pragma once

#include <yaml-cpp/yaml.h>

#include <map>
#include <memory>
#include <set>
#include <string>
#include <vector>

namespace meshlm {

class ConfigReader {
 public:
  // `overrides` are "a.b.c=value" (value parsed as YAML), applied on top.
  static ConfigReader from_file(const std::string& path, const std::vector<std::string>& overrides = {});
  static ConfigReader from_string(const std::string& text, const std::string& name);

  // The value at `key`, or `fallback` when absent. Throws Error for a value
  // of the wrong type.
  template <typename T>
  T get(const std::string& key, const T& fallback);
  // As get, but the key must be present.
  template <typename T>
  T require(const std::string& key);
  // A nested mapping (an empty one when absent).
  ConfigReader child(const std::string& key);
  bool has(const std::string& key) const;
  // A list of mappings (empty when absent), each read like child().
  std::vector<ConfigReader> children(const std::string& key);
  // The file this reader's values came from.
  const std::string& file() const { return shared_->file; }

  // Throws Error naming every key that no get/child/require asked for.
  void finish() const;
  // The key path ("train.probe.shapes") of every setting asked for below
  // this reader, present or not: what a dump of the settings must name.
  std::vector<std::string> asked() const;

  // "file:line: key.path" for messages about the value at `key`.
  std::string where(const std::string& key) const;

 private:
  struct Shared {
    std::string file;
    // "file:line" (or "override a.b=c") of every key path ("train.steps",
    // "sweep.variants[0].name") as it stands after defaults and overrides;
    // empty for from_string, whose YAML marks are right as they are.
    std::map<std::string, std::string> origins;
  };
  // `origin` of the value at key, or of the mapping that would hold it.
  std::string origin(const std::string& key) const;
  ConfigReader(YAML::Node node, std::shared_ptr<Shared> shared, std::string prefix);
  YAML::Node lookup(const std::string& key);
  void collect_unknown(std::vector<std::string>* out) const;
  void collect_asked(std::vector<std::string>* out) const;

  YAML::Node node_;
  std::shared_ptr<Shared> shared_;
  std::string prefix_;
  std::shared_ptr<std::set<std::string>> used_ = std::make_shared<std::set<std::string>>();
  std::shared_ptr<std::vector<ConfigReader>> children_ = std::make_shared<std::vector<ConfigReader>>();
};

}  // namespace meshlm

#include "core/config_reader_impl.hpp"
