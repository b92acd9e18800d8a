// The tests' main: Catch2's, after the heap settings every meshlm command
// makes (core/heap_policy.hpp), so that the tests run what users run.
#define CATCH_CONFIG_RUNNER
#include <catch2/catch.hpp>

#include "core/heap_policy.hpp"

int main(int argc, char* argv[]) {
  meshlm::keep_freed_memory_in_heap();
  return Catch::Session().run(argc, argv);
}
