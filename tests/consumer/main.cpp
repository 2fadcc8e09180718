// A program outside the source tree that finds the installed package and uses the whole of it:
// a point list read and built into a path, stepped through the configured delta to its end.
#include <steadyfeed/core/interpolator.hpp>
#include <steadyfeed/io/config.hpp>
#include <steadyfeed/io/machine_setup.hpp>
#include <steadyfeed/plan/checks.hpp>
#include <steadyfeed/plan/path_builder.hpp>

#include <cstdio>
#include <exception>
#include <vector>

int main() {
  using namespace steadyfeed;
  try {
    const Config config = default_config();
    const LinearDelta delta = make_linear_delta(delta_geometry(config.machine));
    const std::vector<Eigen::Vector3d> points{{0, 0, 50}, {20, 0, 50}, {20, 20, 50}, {0, 20, 60}};
    const PathSet set = build_paths(points, PathSettings{});  // the default blend tolerance
    MotionSettings motion;
    motion.speed = 20.0;          // mm/s
    motion.acceleration = 500.0;  // mm/s^2
    motion.servo_period = 1e-3;   // s
    const Path& path = set.runs.front();
    require_steppable(path, motion);
    Interpolator<LinearDelta> interpolator(path, motion, delta);
    TickOutput tick;
    TickStatus status;
    do status = interpolator.update(tick);
    while (status == TickStatus::working);
    Eigen::Vector3d end;
    if (status != TickStatus::finished ||
        delta.forward(tick.joints.position, end) != KinematicsStatus::ok)
      return 2;
    std::printf("end point missed by %.3g mm\n", (end - points.back()).norm());
    return (end - points.back()).norm() < 1e-9 ? 0 : 1;
  } catch (const std::exception& e) {
    std::printf("error: %s\n", e.what());
    return 3;
  }
}
