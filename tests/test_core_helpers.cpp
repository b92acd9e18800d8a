// core/'s shared helpers: atomic writes keep the old file when a write
// fails, parallel_for visits every index once and passes errors on, FNV-1a
// and quantiles against published values.
#include <catch2/catch.hpp>

#include <atomic>
#include <filesystem>
#include <stdexcept>
#include <vector>

#include "core/atomic_file.hpp"
#include "core/error.hpp"
#include "core/fnv1a.hpp"
#include "core/parallel_for.hpp"
#include "core/statistics.hpp"
#include "tests/temp_dir.hpp"

using namespace meshlm;
using test::TempDir;
using test::slurp;

TEST_CASE("write_file_atomically: a failed write leaves the old file and no temporary", "[core][atomic]") {
  TempDir dir;
  const std::filesystem::path path = dir.path("state.json");
  write_file_atomically(path, std::string("old\n"));
  CHECK(slurp(path) == "old\n");
  // The writer throws halfway.
  CHECK_THROWS_WITH(write_file_atomically(path, [](std::ostream& out) {
                      out << "new, half";
                      throw Error("disk full (simulated)");
                    }),
                    Catch::Contains("disk full"));
  CHECK(slurp(path) == "old\n");
  CHECK_FALSE(std::filesystem::exists(temporary_path_for(path)));
  // The stream fails (as on ENOSPC): named, old file kept.
  CHECK_THROWS_WITH(write_file_atomically(path, [](std::ostream& out) {
                      out << "new";
                      out.setstate(std::ios::badbit);
                    }),
                    Catch::Contains("state.json: write failed") && Catch::Contains("MB free"));
  CHECK(slurp(path) == "old\n");
  CHECK_FALSE(std::filesystem::exists(temporary_path_for(path)));
  // A folder that does not exist: named.
  CHECK_THROWS_WITH(write_file_atomically(dir.path("missing/x.txt"), std::string("x")), Catch::Contains("missing/x.txt"));
  write_file_atomically(path, std::string("new\n"));
  CHECK(slurp(path) == "new\n");
}

TEST_CASE("move_into_place replaces a file or a whole folder", "[core][atomic]") {
  TempDir dir;
  dir.file("old/a.txt", "a");
  dir.file("old/stale.txt", "s");
  dir.file("new/a.txt", "b");
  move_into_place(dir.path("new"), dir.path("old"));
  CHECK(slurp(dir.path("old/a.txt")) == "b");
  CHECK_FALSE(std::filesystem::exists(dir.path("old/stale.txt")));
  CHECK_FALSE(std::filesystem::exists(dir.path("new")));
  CHECK_THROWS_WITH(move_into_place(dir.path("nothing"), dir.path("old")), Catch::Contains("nothing"));
}

TEST_CASE("parallel_for visits every index once and rethrows the first error", "[core][parallel]") {
  for (int threads : {0, 1, 2, 7}) {
    std::vector<std::atomic<int>> seen(1000);
    parallel_for(seen.size(), threads, [&](std::size_t i) { ++seen[i]; });
    for (const auto& s : seen) CHECK(s == 1);
  }
  parallel_for(0, 2, [](std::size_t) { FAIL("no index in an empty range"); });
  for (int threads : {1, 2}) {
    std::atomic<int> ran{0};
    CHECK_THROWS_WITH(parallel_for(100, threads,
                                   [&](std::size_t i) {
                                     ++ran;
                                     if (i == 3) throw Error("item 3 is bad");
                                   }),
                      "item 3 is bad");
    // One thread skips the rest once an item failed; with more, how many the
    // others finished first depends on timing.
    if (threads == 1) CHECK(ran == 4);
  }
}

TEST_CASE("FNV-1a 64 and quantiles agree with their published values", "[core]") {
  // The FNV reference test vectors (draft-eastlake-fnv), from the published
  // offset basis.
  const Fnv1a standard(Fnv1a::kStandardOffset);
  CHECK(Fnv1a(standard).add("").value() == 0xcbf29ce484222325ull);
  CHECK(Fnv1a(standard).add("a").value() == 0xaf63dc4c8601ec8cull);
  CHECK(Fnv1a(standard).add("foobar").value() == 0x85944171f73967e8ull);
  // meshlm's default offset, pinned: manifests and seeds depend on it.
  CHECK(Fnv1a().add("").value() == 1469598103934665603ull);
  CHECK(Fnv1a().add("a").value() == 0x44bd8ad473cd9906ull);
  // add_int64: the eight bytes, least significant first.
  const unsigned char bytes[8] = {0x01, 0x02, 0, 0, 0, 0, 0, 0};
  CHECK(Fnv1a().add_int64(0x0201).value() == Fnv1a().add(bytes, 8).value());
  // numpy.quantile's default (linear) method.
  CHECK(quantile({1, 2, 3, 4}, 0.25) == Approx(1.75));
  CHECK(quantile({4, 1, 3, 2}, 0.9) == Approx(3.7));
  CHECK(median({3, 1, 2}) == 2);
  CHECK(median({4, 1, 3, 2}) == 2.5);
  CHECK(median({}) == 0);
}
