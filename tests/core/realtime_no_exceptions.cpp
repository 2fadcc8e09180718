// Compiled with -fno-exceptions -fno-rtti: proves firmware can include the real-time headers.
// It also runs them (segments, a path built segment by segment, a whole stepped run), so the
// code paths are instantiated, not just parsed.
#include <cmath>
#include <cstdio>

#include "steadyfeed/core/arc_length.hpp"
#include "steadyfeed/core/bezier.hpp"
#include "steadyfeed/core/cartesian.hpp"
#include "steadyfeed/core/interpolator.hpp"
#include "steadyfeed/core/path.hpp"
#include "steadyfeed/core/rational_bezier.hpp"
#include "steadyfeed/core/stepper.hpp"

int main() {
  using namespace steadyfeed;
  const QuadraticBezier<3> b(Eigen::Vector3d(0, 0, 0), Eigen::Vector3d(1, 0, 0),
                             Eigen::Vector3d(1, 1, 0));
  const RationalQuadratic<3> r(b.control_points(), Eigen::Vector3d(1, 0.5, 1));
  const double s =
      total_length(b) + total_length(r) + b.jet(0.3).second.norm() + r.jet(0.3).second.norm();

  // Corners by hand: line, parabola blend, line, G2 blend, line.
  Path path;
  const Eigen::Vector3d v(10, 0, 0), din(1, 0, 0), dout(0, 1, 0);
  const Eigen::Vector3d w = v + 10 * dout, wout(-1, 0, 0);
  path.append(Segment<double>::line(Eigen::Vector3d::Zero(), v - din, din));
  path.append(Segment<double>::blend(SegmentKind::parabola, v, -din, dout, 1.0));
  path.append(Segment<double>::line(v + dout, w - dout, dout));
  path.append(Segment<double>::blend(SegmentKind::g2, w, -dout, wout, 1.0));
  path.append(Segment<double>::line(w + wout, w + 10 * wout, wout));
  MotionSettings motion;
  motion.speed = 20.0;          // mm/s
  motion.acceleration = 200.0;  // mm/s^2
  motion.servo_period = 1e-3;   // s
  if (Stepper::check(path, motion) != TickStatus::working) return 2;
  const Cartesian gantry(Eigen::Vector3d(-100, -100, -100), Eigen::Vector3d(100, 100, 100));
  for (StepperMode mode : {StepperMode::exact, StepperMode::taylor}) {
    Interpolator<Cartesian> interpolator(path, motion, gantry, mode);
    TickOutput out;
    TickStatus status;
    do {
      status = interpolator.update(out);
      if (!out.tool.position.allFinite() || !out.joints.acceleration.allFinite()) return 3;
    } while (status == TickStatus::working);
    if (status != TickStatus::finished) return 8;
    if ((out.joints.position - path.end_point()).norm() > 1e-9) return 4;
  }
  // Bad settings are a status, not an abort: every tick returns it and writes nothing.
  MotionSettings stopped = motion;
  stopped.speed = 0;
  Stepper refused(path, stopped);
  Setpoint untouched;
  untouched.s = -1;
  if (refused.status() != TickStatus::invalid_speed || !refused.done()) return 9;
  if (refused.step(untouched) != TickStatus::invalid_speed || untouched.s != -1) return 10;
  // The same path along a planned profile (pieces built by hand: up at 200 mm/s^2 to 20 mm/s,
  // cruise, down to rest), the way a planner hands one over.
  const double L = path.length(), up = 20.0 * 20.0 / 400.0;
  const ProfilePiece<double> pieces[3] = {{0.0, 0.0, 0.0, 200.0, 0.0},
                                          {0.1, up, 20.0, 0.0, 0.0},
                                          {0.1 + (L - 2 * up) / 20.0, L - up, 20.0, -200.0, 0.0}};
  const double end = 0.2 + (L - 2 * up) / 20.0;
  const PiecewiseProfile<double> planned(
      pieces, 3, L, static_cast<std::int64_t>(std::ceil(end / 1e-3)), 1e-3, end);
  if (Stepper::check(path, planned) != TickStatus::working) return 5;
  for (StepperMode mode : {StepperMode::exact, StepperMode::taylor}) {
    Stepper stepper(path, planned, mode);
    Setpoint sp;
    while (stepper.step(sp) == TickStatus::working)
      if (!sp.position.allFinite() || !(sp.speed <= 20.0 + 1e-9)) return 6;
    if ((sp.position - path.end_point()).norm() > 1e-9) return 7;
  }
  std::printf("%.6f\n", s);
  return std::isfinite(s) ? 0 : 1;
}
