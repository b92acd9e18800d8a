// TensorBoard event files read back by an independent reader
// (tests/read_tfevents.py: its own CRC32C, protoc --decode_raw), one JSON
// object per event: {"step", "values": {tag: value}} or {"file_version"}.
#pragma once

#include <catch2/catch.hpp>

#include <cstdio>
#include <filesystem>
#include <nlohmann/json.hpp>
#include <sstream>
#include <string>
#include <vector>

namespace meshlm::test {

// The event files directly in `dir`.
inline std::vector<std::string> event_files(const std::string& dir) {
  std::vector<std::string> out;
  for (const auto& e : std::filesystem::directory_iterator(dir))
    if (e.path().filename().string().rfind("events.out.tfevents.", 0) == 0) out.push_back(e.path().string());
  return out;
}

inline std::vector<nlohmann::json> read_events(const std::string& path) {
  const std::string cmd = "/usr/bin/python3 " MESHLM_SOURCE_DIR "/tests/read_tfevents.py '" + path + "' 2>&1";
  FILE* pipe = popen(cmd.c_str(), "r");
  REQUIRE(pipe != nullptr);
  std::string text;
  char buffer[4096];
  while (std::fgets(buffer, sizeof buffer, pipe)) text += buffer;
  const int status = pclose(pipe);
  INFO(text);
  REQUIRE(status == 0);
  std::vector<nlohmann::json> out;
  std::istringstream lines(text);
  for (std::string line; std::getline(lines, line);) out.push_back(nlohmann::json::parse(line));
  return out;
}

}  // namespace meshlm::test
