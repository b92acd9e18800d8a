// Where the tests' real data lives: the fixture committed with the tests,
// and the dev corpus beside the repository (optional).
#pragma once

#include <catch2/catch.hpp>

#include <filesystem>

namespace meshlm::test {

// tests/fixtures/dev-sample: 20 real meshes with their reference tokens.
inline std::filesystem::path dev_sample() {
  return std::filesystem::path(MESHLM_SOURCE_DIR) / "tests" / "fixtures" / "dev-sample";
}

// ../shared/corpus/dev: 400 meshes. Only [.shared] tests use it; ctest runs
// them through a check that reports a skip where it is absent, so reaching
// here without it is a failure, never a silent pass.
inline std::filesystem::path shared_dev_corpus() {
  const auto p = std::filesystem::path(MESHLM_SOURCE_DIR) / ".." / "shared" / "corpus" / "dev";
  if (!std::filesystem::is_directory(p)) FAIL(p << " not found (run these tests through ctest, which skips them)");
  return p;
}

}  // namespace meshlm::test
