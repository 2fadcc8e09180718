// The samples that can bind (binding_samples.hpp): the closed-form peak curvature under a
// blend's floor.

#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <vector>

#include "feasibility_fixtures.hpp"
#include "steadyfeed/plan/binding_samples.hpp"

namespace {

using namespace steadyfeed;
namespace fx = steadyfeed::test;
using fx::inf;

// The floor under a blend's bounds uses its peak curvature, in closed form; every sample of the
// blend must have a curvature at or below it, and the densest of them must come within 1e-9.
TEST(BindingSamples, ParabolaPeakCurvatureIsTheLargestOnTheBlend) {
  for (const double degrees : {5.0, 45.0, 90.0, 135.0, 175.0}) {
    const double a = degrees * M_PI / 180;
    for (const double second : {1.0, 0.4}) {  // edges of 10 mm, or a 4 mm one that caps the blend
      const std::vector<Eigen::Vector3d> pts = {
          {-10, 0, 0}, {0, 0, 0}, {10 * second * std::cos(a), 10 * second * std::sin(a), 0}};
      const Path path = fx::parabola_path(pts, 3.0);
      for (std::size_t i = 0; i < path.size(); ++i) {
        const Segment<double>& seg = path.segment(i);
        if (seg.kind != SegmentKind::parabola) continue;
        const double peak = detail::parabola_peak_curvature(seg);
        double densest = 0;
        for (int j = 0; j <= 100000; ++j) {
          const auto jet = seg.jet(j / 100000.0);
          const double k = jet.first.cross(jet.second).norm() / std::pow(jet.first.norm(), 3);
          EXPECT_LE(k, peak * (1 + 1e-12)) << degrees;
          densest = std::max(densest, k);
        }
        EXPECT_NEAR(densest, peak, 1e-9 * peak) << degrees << " " << second;
      }
    }
  }
}

}  // namespace
