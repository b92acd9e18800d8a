// Runs on one machine split its cores: each registered run takes
// cores / runs, a run alone all of them, and a registration left by a killed
// process does not count.
#include <catch2/catch.hpp>

#include <sys/wait.h>
#include <unistd.h>

#include <fstream>

#include "core/machine_share.hpp"
#include "tests/temp_dir.hpp"

using meshlm::MachineShare;

TEST_CASE("machine share: cores divided among the live runs", "[threads]") {
  meshlm::test::TempDir dir;
  const std::string at = dir.path("runs");
  auto a = std::make_unique<MachineShare>(4, at);
  CHECK(a->threads() == 4);
  {
    // A second process's registration (a real, live one: our parent).
    std::ofstream(at + "/" + std::to_string(getppid())) << getppid() << "\n";
    CHECK(a->threads() == 2);
    std::filesystem::remove(at + "/" + std::to_string(getppid()));
  }
  CHECK(a->threads() == 4);
  // A process that ended without removing its file.
  const pid_t child = fork();
  if (child == 0) _exit(0);
  REQUIRE(child > 0);
  waitpid(child, nullptr, 0);
  std::ofstream(at + "/" + std::to_string(child)) << child << "\n";
  CHECK(a->threads() == 4);
  CHECK_FALSE(std::filesystem::exists(at + "/" + std::to_string(child)));
  // Never fewer than one thread; odd counts round down.
  std::ofstream(at + "/" + std::to_string(getppid())) << getppid() << "\n";
  CHECK(MachineShare(3, at).threads() == 1);  // three runs on three cores
  CHECK(a->threads() == 2);                   // 4 / 2 once that one has gone
  a.reset();
  CHECK(MachineShare(1, at).threads() == 1);
  // Without a usable folder: all cores, no error.
  dir.file("plain-file", "x");
  CHECK(MachineShare(4, dir.path("plain-file/runs")).threads() == 4);
}
