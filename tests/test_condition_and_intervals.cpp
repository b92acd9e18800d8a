// Condition accuracy on constructed cases and the bootstrap interval against
// a distribution whose answer is known.
#include <catch2/catch.hpp>

#include <cmath>
#include <limits>
#include <random>

#include "eval/bootstrap.hpp"
#include "eval/condition_accuracy.hpp"
#include "tests/test_assets.hpp"

using namespace meshlm;

namespace {

Mesh moved(Mesh m, double dx, double dy, double dz, double scale = 1.0) {
  for (Eigen::Index i = 0; i < m.vertices.rows(); ++i)
    m.vertices.row(i) = m.vertices.row(i) * scale + Eigen::RowVector3d(dx, dy, dz);
  return m;
}

std::vector<double> normal_draws(int n, double mean, double sd, unsigned seed) {
  std::mt19937_64 rng(seed);
  std::normal_distribution<double> d(mean, sd);
  std::vector<double> v(static_cast<std::size_t>(n));
  for (double& x : v) x = d(rng);
  return v;
}

}  // namespace

TEST_CASE("condition accuracy: a generation is right only when its own target is the nearest", "[metrics][condition]") {
  const std::vector<Mesh> truths = {test::cube(0.8), test::square(), moved(test::icosphere(), 0.1, 0, 0, 0.3),
                                    moved(test::cube(0.3), -0.2, 0.2, 0)};
  // 0: its own target, slightly off; 1: exactly another sample's target (a
  // memorized sequence that ignored the condition); 2: no mesh; 3: its own.
  const Mesh near_own = moved(truths[0], 0.01, 0, 0);
  const std::vector<const Mesh*> generated = {&near_own, &truths[2], nullptr, &truths[3]};
  const auto m = match_conditions(generated, truths);
  REQUIRE(m.size() == 4);
  CHECK(m[0].correct());
  CHECK(m[0].nearest == 0);
  CHECK(m[0].own_distance > 0);
  CHECK_FALSE(m[1].correct());
  CHECK(m[1].nearest == 2);                        // the other sample's target
  CHECK(m[1].nearest_distance < m[1].own_distance);
  CHECK_FALSE(m[2].correct());
  CHECK(m[2].nearest == -1);
  CHECK(m[3].correct());
  CHECK(m[3].nearest == 3);

  // The same generation against a set where its shape is its own target.
  const auto swapped = match_conditions({&truths[2]}, {truths[2]});
  CHECK(swapped[0].correct());
  CHECK_THROWS(match_conditions({&near_own}, truths));  // counts must agree
}

TEST_CASE("bootstrap interval of a mean: width and coverage of a known normal distribution", "[metrics][bootstrap]") {
  // Mean of 400 draws from N(2, 1): the 95% interval is about 2 * 1.96 / 20 wide.
  const Interval ci = bootstrap_mean(normal_draws(400, 2.0, 1.0, 3));
  CHECK(ci.n == 400);
  CHECK(ci.lo < ci.mean);
  CHECK(ci.mean < ci.hi);
  CHECK(ci.hi - ci.lo == Approx(2 * 1.96 / 20).epsilon(0.15));

  // Coverage: over independent data sets, about 95% of the intervals hold the
  // true mean (the percentile bootstrap runs a little narrow at n = 50).
  BootstrapOptions o;
  o.resamples = 1000;
  int covered = 0;
  const int trials = 300;
  for (int t = 0; t < trials; ++t) {
    o.seed = static_cast<std::uint64_t>(t);
    const Interval c = bootstrap_mean(normal_draws(50, 2.0, 1.0, 1000 + static_cast<unsigned>(t)), o);
    if (c.lo <= 2.0 && 2.0 <= c.hi) ++covered;
  }
  CHECK(covered >= static_cast<int>(0.89 * trials));
  CHECK(covered <= static_cast<int>(0.99 * trials));

  // Seeded: the same values and seed give the same interval.
  const Interval again = bootstrap_mean(normal_draws(400, 2.0, 1.0, 3));
  CHECK(again.lo == ci.lo);
  CHECK(again.hi == ci.hi);
}

TEST_CASE("bootstrap interval: non-finite values left out, one value, none, separation", "[metrics][bootstrap]") {
  const double nan = std::numeric_limits<double>::quiet_NaN();
  const Interval one = bootstrap_mean({nan, 4.0});
  CHECK(one.n == 1);
  CHECK(one.mean == 4.0);
  CHECK(std::isnan(one.lo));
  CHECK(std::isnan(one.hi));
  const Interval none = bootstrap_mean({nan});
  CHECK(none.n == 0);
  CHECK(std::isnan(none.mean));
  const Interval zeros_ones = bootstrap_mean({0, 0, 0, 1, 1, 1, 1, 1});
  CHECK(zeros_ones.mean == Approx(0.625));
  CHECK(zeros_ones.lo >= 0.0);
  CHECK(zeros_ones.hi <= 1.0);
  CHECK(intervals_separate({1.0, 0.9, 1.1, 10}, {2.0, 1.8, 2.2, 10}));
  CHECK_FALSE(intervals_separate({1.0, 0.9, 1.5, 10}, {2.0, 1.4, 2.2, 10}));
  CHECK_FALSE(intervals_separate(none, one));
  CHECK_FALSE(intervals_separate(one, bootstrap_mean({5.0})));  // no spread known: nothing to separate
}
