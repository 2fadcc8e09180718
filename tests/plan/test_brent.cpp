// The peak search (brent.hpp) on functions with a known maximum.

#include <gtest/gtest.h>

#include <cmath>

#include "feasibility_fixtures.hpp"
#include "steadyfeed/plan/brent.hpp"
#include "steadyfeed/plan/path_samples.hpp"

namespace {

using namespace steadyfeed;
namespace fx = steadyfeed::test;
using fx::inf;

// The peak search on functions with a known maximum: curvature-like peaks 1 / (1 + d^2)^1.5,
// d = (u - c) / width, from the narrowest a blend can have to flat, centred on a grid point or
// between grid points or one grid step from the bracket's end, started from a 64-interval grid.
TEST(PeakSearch, FindsKnownMaxima) {
  for (const double width : {1.0, 0.1, 0.04, 0.01}) {
    for (const double centre : {0.5, 0.51, 0.4937, 0.25 + 0.9 / 64}) {
      int calls = 0;
      const auto f = [&](double u) {
        ++calls;
        const double d = (u - centre) / width;
        return 1 / std::pow(1 + d * d, 1.5);
      };
      const double h = 1.0 / 64, j = std::round(centre / h);
      const detail::Probe left{(j - 1) * h, f((j - 1) * h)}, mid{j * h, f(j * h)},
          right{(j + 1) * h, f((j + 1) * h)};
      calls = 0;
      const double u =
          detail::refine_maximum(f, left, mid, right, ScanSettings{}.refine_iterations);
      EXPECT_NEAR(u, centre, 3 * detail::refine_tolerance) << width << " " << centre;
      EXPECT_NEAR(f(u), 1.0, 1e-10) << width << " " << centre;
      EXPECT_LE(calls, 12) << "a smooth peak should take a handful of calls: " << width;
    }
  }
  // The cap on calls holds even for a function that gives parabolas nothing to work with.
  int calls = 0;
  const auto steps = [&](double u) {
    ++calls;
    return -std::floor(std::fabs(u - 0.3) * 1e6);
  };
  detail::refine_maximum(steps, {0.2, steps(0.2)}, {0.3, steps(0.3)}, {0.4, steps(0.4)}, 5);
  EXPECT_LE(calls, 3 + 5);
}

}  // namespace
