// The README's library example: a path built within a tolerance, stepped through a linear delta
// once per servo tick with the one-call tick API. Prints every 100th carriage setpoint.
#include <cstdio>

#include "steadyfeed/core/interpolator.hpp"
#include "steadyfeed/core/linear_delta.hpp"
#include "steadyfeed/plan/path_builder.hpp"

namespace {

// Stands in for the controller's output stage.
void send_to_drives(const Eigen::Vector3d& carriages, long tick) {
  if (tick % 100 == 0)
    std::printf("%6ld  %10.4f %10.4f %10.4f\n", tick, carriages.x(), carriages.y(), carriages.z());
}

}  // namespace

int main() {
  using namespace steadyfeed;
  PathSettings settings;
  settings.blend.sizing = BlendSizing::tolerance;
  settings.blend.size = 0.05;  // deviation from each vertex [mm]
  const PathSet set = build_paths({{0, 0, 50}, {30, 0, 50}, {30, 20, 50}, {60, 20, 50}}, settings);
  const Path& path = set.runs.front();  // split only at near-reversals

  MotionSettings motion;
  motion.speed = 20.0;          // mm/s
  motion.acceleration = 100.0;  // mm/s^2
  motion.servo_period = 1e-3;   // s
  const LinearDelta delta;      // the default geometry
  Interpolator<LinearDelta> interpolator(path, motion, delta);
  TickOutput out;
  TickStatus status;
  long tick = 0;
  do {
    status = interpolator.update(out);
    if (is_error(status)) {
      std::printf("stopped: %s\n", describe(status));
      return 1;
    }
    send_to_drives(out.joints.position, tick++);
  } while (status == TickStatus::working);
  std::printf("%ld ticks, finished at rest\n", tick);
  return 0;
}
