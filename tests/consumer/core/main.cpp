// Firmware-style use of the installed core: a corner built segment by segment and stepped
// through a linear delta to its end point, without exceptions, with the tick API's status.
#include <steadyfeed/core/interpolator.hpp>
#include <steadyfeed/core/linear_delta.hpp>
#include <steadyfeed/core/path.hpp>

#include <cmath>
#include <cstdio>

int main() {
  using namespace steadyfeed;
  Path path;
  const Eigen::Vector3d corner(10, 0, 50), in(1, 0, 0), out(0, 1, 0);
  path.append(Segment<double>::line(Eigen::Vector3d(0, 0, 50), corner - in, in));
  path.append(Segment<double>::blend(SegmentKind::parabola, corner, -in, out, 1.0));
  path.append(Segment<double>::line(corner + out, corner + 10 * out, out));

  const LinearDeltaGeometry geometry;  // the library's default delta
  char problem[320];
  if (geometry_problem(geometry, problem, sizeof problem)) return 2;
  const LinearDelta delta(geometry);

  MotionSettings motion;
  motion.speed = 20.0;          // mm/s
  motion.acceleration = 200.0;  // mm/s^2
  motion.servo_period = 1e-3;   // s
  Interpolator<LinearDelta> interpolator(path, motion, delta);
  if (interpolator.status() != TickStatus::working) return 3;

  TickOutput tick;
  TickStatus status;
  long ticks = 0;
  do {
    status = interpolator.update(tick);
    ++ticks;
  } while (status == TickStatus::working);
  if (status != TickStatus::finished) {
    std::printf("stopped: %s\n", describe(status));
    return 4;
  }
  // The last joint setpoint, carried back through the forward kinematics, is the end point.
  Eigen::Vector3d end;
  if (delta.forward(tick.joints.position, end) != KinematicsStatus::ok) return 5;
  const double miss = (end - path.end_point()).norm();
  std::printf("%ld ticks, end point missed by %.3g mm\n", ticks, miss);
  return miss < 1e-9 ? 0 : 1;
}
