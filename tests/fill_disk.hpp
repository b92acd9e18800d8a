// For the hidden [smallfs] tests (tests/run_or_skip.sh smallfs): fills the
// small filesystem at $MESHLM_SMALL_FS so that a write can run out of space
// at a chosen point.
#pragma once

#include <catch2/catch.hpp>

#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <string>

namespace meshlm::test {

// The small filesystem's folder; the test fails where it is not set.
inline std::string small_fs() {
  const char* small = std::getenv("MESHLM_SMALL_FS");
  REQUIRE(small != nullptr);
  return small;
}

// Writes `filler` until about `room` bytes are left free beside it.
inline void fill_leaving(const std::string& filler, std::uintmax_t room) {
  const std::string folder = std::filesystem::path(filler).parent_path().string();
  REQUIRE(std::filesystem::space(folder).available > room);
  std::ofstream f(filler, std::ios::binary);
  const std::string block(4096, 'x');
  for (std::uintmax_t left = std::filesystem::space(folder).available - room; left >= block.size(); left -= block.size())
    f.write(block.data(), static_cast<std::streamsize>(block.size()));
  f.flush();
  REQUIRE(f.good());
}

}  // namespace meshlm::test
