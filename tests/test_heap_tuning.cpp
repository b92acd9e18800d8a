// core/heap_tuning: a block freed and allocated again at the same size is
// not faulted in again, where glibc's starting thresholds fault it in every
// time (as they do whenever a MALLOC_ variable is set, which stops glibc
// from raising them). Each arm runs in a child process, so that the
// thresholds this binary's main set, and earlier tests' allocations, do not
// count.
#include <catch2/catch.hpp>

#include <malloc.h>
#include <sys/resource.h>
#include <sys/wait.h>
#include <unistd.h>

#include <algorithm>
#include <cstdlib>
#include <cstring>

#include "core/heap_tuning.hpp"

namespace {

long minor_faults() {
  rusage usage{};
  getrusage(RUSAGE_SELF, &usage);
  return usage.ru_minflt;
}

// Page faults of the last of five rounds of allocating, filling and
// freeing blocks of the sizes a training step's tensors have (4 and 24 MB).
long faults_of_a_later_round() {
  long faults = 0;
  for (int round = 0; round < 5; ++round) {
    const long before = minor_faults();
    for (std::size_t mb : {4, 24}) {
      char* block = static_cast<char*>(std::malloc(mb << 20));
      std::memset(block, round + 1, mb << 20);
      asm volatile("" : : "r"(block) : "memory");  // the compiler may not drop the block
      std::free(block);
    }
    faults = minor_faults() - before;
  }
  return faults;
}

// The fifth round's page faults in a child, in hundreds (its exit code, capped).
int faults_in_child(bool keep) {
  const pid_t pid = fork();
  if (pid == 0) {
    mallopt(M_MMAP_THRESHOLD, 128 << 10);  // glibc's starting values, fixed
    mallopt(M_TRIM_THRESHOLD, 128 << 10);
    if (keep && !meshlm::keep_freed_memory()) _exit(255);
    const long faults = faults_of_a_later_round();
    _exit(static_cast<int>(std::min<long>(faults / 100, 254)));
  }
  int status = 0;
  waitpid(pid, &status, 0);
  return WIFEXITED(status) ? WEXITSTATUS(status) : -1;
}

}  // namespace

TEST_CASE("keep_freed_memory: freed blocks are reused without page faults", "[core][heap]") {
  if (std::getenv("MALLOC_MMAP_THRESHOLD_") || std::getenv("MALLOC_TRIM_THRESHOLD_")) {
    CHECK_FALSE(meshlm::keep_freed_memory());  // the environment's choice stands
    return;
  }
  // 28 MB is 7168 pages: glibc's starting thresholds fault nearly all of them in each round.
  const int fresh = faults_in_child(false);
  const int kept = faults_in_child(true);
  INFO("hundreds of page faults in the fifth round: starting thresholds " << fresh << ", kept " << kept);
  REQUIRE(kept != 255);  // mallopt refused the values
  CHECK(fresh >= 60);
  CHECK(kept <= 1);
}
