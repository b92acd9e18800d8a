// core/heap_policy: blocks freed and allocated again at the same sizes, on
// the main thread and on a second one (its own glibc arena, as OpenMP's
// workers have), are not faulted in again; glibc's starting thresholds
// fault them in every time. Each arm runs in a child process, so that the
// settings this binary's main made, and earlier tests' allocations, do not
// count.
#include <catch2/catch.hpp>

#include <malloc.h>
#include <sys/resource.h>
#include <sys/wait.h>
#include <unistd.h>

#include <algorithm>
#include <cstdlib>
#include <cstring>
#include <thread>

#include "core/heap_policy.hpp"

namespace {

long minor_faults() {
  rusage usage{};
  getrusage(RUSAGE_SELF, &usage);  // the whole process: both threads' faults
  return usage.ru_minflt;
}

// Allocating, filling and freeing blocks of a training step's tensor sizes.
void churn(int round) {
  for (std::size_t mb : {4, 24, 48}) {  // 48 MB: above glibc's largest mmap threshold
    char* block = static_cast<char*>(std::malloc(mb << 20));
    std::memset(block, round + 1, mb << 20);
    asm volatile("" : : "r"(block) : "memory");  // the compiler may not drop the block
    std::free(block);
  }
}

// Page faults of the last of five rounds, each churning on this thread and then on another.
long faults_of_a_later_round() {
  long faults = 0;
  for (int round = 0; round < 5; ++round) {
    const long before = minor_faults();
    churn(round);
    std::thread worker([round] { churn(round); });
    worker.join();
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
    mallopt(M_MMAP_MAX, 65536);
    if (keep && !meshlm::keep_freed_memory_in_heap()) _exit(255);
    const long faults = faults_of_a_later_round();
    _exit(static_cast<int>(std::min<long>(faults / 100, 254)));
  }
  int status = 0;
  waitpid(pid, &status, 0);
  return WIFEXITED(status) ? WEXITSTATUS(status) : -1;
}

}  // namespace

TEST_CASE("keep_freed_memory_in_heap: freed blocks are reused without page faults on any thread", "[core][heap]") {
  if (meshlm::environment_sets_malloc()) {
    CHECK_FALSE(meshlm::keep_freed_memory_in_heap());  // the environment's choice stands
    return;
  }
  // Two threads' 76 MB are 38912 pages: glibc's starting thresholds fault nearly all in each round.
  const int fresh = faults_in_child(false);
  const int kept = faults_in_child(true);
  INFO("hundreds of page faults in the fifth round: starting thresholds " << fresh << ", kept " << kept);
  REQUIRE(kept != 255);  // mallopt refused the values
  CHECK(fresh >= 120);
  CHECK(kept <= 1);
}
