// Validation of the machine limits (machine_limits.hpp) as every planning entry point applies it.

#include <gtest/gtest.h>

#include <cmath>
#include <string>

#include "feasibility_fixtures.hpp"
#include "steadyfeed/core/linear_delta.hpp"
#include "steadyfeed/plan/limit_scan.hpp"
#include "steadyfeed/plan/machine_limits.hpp"
#include "steadyfeed/plan/max_speed.hpp"

namespace {

using namespace steadyfeed;
namespace fx = steadyfeed::test;
using fx::inf;

TEST(MachineLimits, BadLimitsNameTheField) {
  const Path path = fx::circle();
  const LinearDelta delta;
  const char* names[4] = {"max_joint_velocity", "max_joint_acceleration", "max_acceleration",
                          "max_speed"};
  for (int field = 0; field < 4; ++field) {
    for (double bad : {0.0, -1.0, std::nan("")}) {
      MachineLimits lim{300, 3000, 3000, 300};
      double* f[4] = {&lim.max_joint_velocity, &lim.max_joint_acceleration, &lim.max_acceleration,
                      &lim.max_speed};
      *f[field] = bad;
      try {
        max_constant_speed(path, delta, lim, 100.0);
        ADD_FAILURE() << names[field] << " = " << bad << " was accepted";
      } catch (const Error& e) {
        EXPECT_EQ(e.kind(), ErrorKind::config);
        EXPECT_NE(std::string(e.what()).find(names[field]), std::string::npos) << e.what();
      }
    }
  }
  EXPECT_NO_THROW(validate(MachineLimits{inf, inf, inf, inf}));
  EXPECT_THROW(max_constant_speed(path, delta, MachineLimits{}, -1.0), Error);
  EXPECT_THROW(scan(path, delta, {0.0, 100, 1e-3}, MachineLimits{}), Error);
}

}  // namespace
