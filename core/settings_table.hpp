// One table per config struct, walked by everything that names a setting.
//
// A struct's `for_each_setting(c, f)` calls f(section, key, member, doc) for
// each setting of its YAML mapping: section "" for the mapping's own keys, or
// the nested mapping that holds the key ("probe", "decoder"). Reading
// (read_settings), writing RUN/config.yaml (emit_settings) and the key list of
// `--help` (list_settings) all walk that table, so a new setting is one line
// there and its default is the member's initializer: nothing else repeats it.
// Checks between settings stay in each struct's validate().
//
//   read_settings(r, [&](auto&& f) { TrainConfig::for_each_setting(c, f); });
#pragma once

#include <yaml-cpp/yaml.h>

#include <algorithm>
#include <array>
#include <cstddef>
#include <map>
#include <string>
#include <vector>

#include "core/config_reader.hpp"

namespace meshlm {

struct SettingRow {
  std::string key;    // "train.probe.shapes"
  std::string value;  // as YAML writes it (flow style)
  std::string doc;
};

namespace settings_detail {

template <typename T>
void emit(YAML::Emitter& y, const T& v) {
  y << v;
}
template <typename T, std::size_t N>
void emit(YAML::Emitter& y, const std::array<T, N>& v) {
  y << YAML::Flow << YAML::BeginSeq;
  for (const T& x : v) y << x;
  y << YAML::EndSeq;
}
template <typename T>
void emit(YAML::Emitter& y, const std::vector<T>& v) {
  y << YAML::Flow << YAML::BeginSeq;
  for (const T& x : v) y << x;
  y << YAML::EndSeq;
}

}  // namespace settings_detail

// Each setting of the table from r; a section's keys from one r.child(section)
// (a second child() of the same key would report the first one's as unknown).
template <typename Walk>
void read_settings(ConfigReader& r, Walk&& walk) {
  std::map<std::string, ConfigReader> sections;
  walk([&](const std::string& section, const char* key, auto& value, const char*) {
    if (section.empty()) {
      value = r.get(key, value);
      return;
    }
    auto it = sections.find(section);
    if (it == sections.end()) it = sections.emplace(section, r.child(section)).first;
    value = it->second.get(key, value);
  });
}

// The table's settings into an open YAML map: the mapping's own keys in table
// order, then each section as a nested map, in the order sections first appear.
// note(section, key) is a comment written after that value ("" for none).
template <typename Walk, typename Note>
void emit_settings(YAML::Emitter& y, Walk&& walk, Note&& note) {
  std::vector<std::string> sections;
  auto emit_section = [&](const std::string& wanted) {
    walk([&](const std::string& section, const char* key, const auto& value, const char*) {
      if (section != wanted) {
        if (wanted.empty() && !section.empty() && std::find(sections.begin(), sections.end(), section) == sections.end())
          sections.push_back(section);
        return;
      }
      y << YAML::Key << key << YAML::Value;
      settings_detail::emit(y, value);
      const std::string comment = note(section, key);
      if (!comment.empty()) y << YAML::Comment(comment);
    });
  };
  emit_section("");
  for (const std::string& s : sections) {
    y << YAML::Key << s << YAML::Value << YAML::BeginMap;
    emit_section(s);
    y << YAML::EndMap;
  }
}

template <typename Walk>
void emit_settings(YAML::Emitter& y, Walk&& walk) {
  emit_settings(y, walk, [](const std::string&, const char*) { return std::string(); });
}

// "prefix.section.key", the value as it stands and the doc line of each
// setting, in table order: what --help lists (with the defaults' values).
template <typename Walk>
std::vector<SettingRow> list_settings(const std::string& prefix, Walk&& walk) {
  std::vector<SettingRow> rows;
  walk([&](const std::string& section, const char* key, const auto& value, const char* doc) {
    YAML::Emitter y;
    y.SetDoublePrecision(6);  // for reading; config.yaml keeps every digit
    y.SetFloatPrecision(6);
    y << YAML::Flow;
    settings_detail::emit(y, value);
    std::string path = prefix.empty() ? "" : prefix + ".";
    if (!section.empty()) path += section + ".";
    rows.push_back({path + key, y.c_str(), doc});
  });
  return rows;
}

}  // namespace meshlm
