// Compiled with -fno-exceptions -fno-rtti: proves firmware can include the real-time headers.
// It also runs them (segments, a path built segment by segment, a whole stepped run), so the
// code paths are instantiated, not just parsed.
#include <cmath>
#include <cstdio>

#include "steadyfeed/core/arc_length.hpp"
#include "steadyfeed/core/bezier.hpp"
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

  // A corner by hand: line, parabola blend, line.
  Path path;
  const Eigen::Vector3d v(10, 0, 0), din(1, 0, 0), dout(0, 1, 0);
  path.append(Segment<double>::line(Eigen::Vector3d::Zero(), v - din, din));
  path.append(Segment<double>::blend(SegmentKind::parabola, v, -din, dout, 1.0));
  path.append(Segment<double>::line(v + dout, v + 10 * dout, dout));
  const MotionSettings motion{20.0, 200.0, 1e-3};
  if (Stepper::stepper_problem(path, motion) != nullptr) return 2;
  for (StepperMode mode : {StepperMode::exact, StepperMode::taylor}) {
    Stepper stepper(path, motion, mode, Stepper::Unchecked{});
    Setpoint sp;
    while (!stepper.done()) {
      stepper.step(sp);
      if (!sp.position.allFinite() || !sp.acceleration.allFinite()) return 3;
    }
    if ((sp.position - path.end_point()).norm() > 1e-9) return 4;
  }
  // The same path along a planned profile (pieces built by hand: up at 200 mm/s^2 to 20 mm/s,
  // cruise, down to rest), the way a planner hands one over.
  const double L = path.length(), up = 20.0 * 20.0 / 400.0;
  const ProfilePiece<double> pieces[3] = {{0.0, 0.0, 0.0, 200.0, 0.0},
                                          {0.1, up, 20.0, 0.0, 0.0},
                                          {0.1 + (L - 2 * up) / 20.0, L - up, 20.0, -200.0, 0.0}};
  const double end = 0.2 + (L - 2 * up) / 20.0;
  const PiecewiseProfile<double> planned(
      pieces, 3, L, static_cast<std::int64_t>(std::ceil(end / 1e-3)), 1e-3, end);
  if (Stepper::stepper_problem(path, planned) != nullptr) return 5;
  for (StepperMode mode : {StepperMode::exact, StepperMode::taylor}) {
    Stepper stepper(path, planned, mode, Stepper::Unchecked{});
    Setpoint sp;
    while (stepper.step(sp) == StepStatus::working)
      if (!sp.position.allFinite() || !(sp.speed <= 20.0 + 1e-9)) return 6;
    if ((sp.position - path.end_point()).norm() > 1e-9) return 7;
  }
  std::printf("%.6f\n", s);
  return std::isfinite(s) ? 0 : 1;
}
