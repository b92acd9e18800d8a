// The tests' main: Catch2's, after the heap settings every meshlm command
// uses (core/heap_tuning.hpp), so that the tests run what users run.
#define CATCH_CONFIG_RUNNER
#include <catch2/catch.hpp>

#include "core/heap_tuning.hpp"

int main(int argc, char* argv[]) {
  meshlm::keep_freed_memory();
  return Catch::Session().run(argc, argv);
}
