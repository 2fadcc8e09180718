// Example: the paper's circle on a linear delta. A 72-gon of radius 20 mm blended with parabolas
// (delta 0.45 mm) is scanned at 5 mm/s on the default LinearDelta: the carriage accelerations peak
// on the curves (blend segments) where a carriage reverses direction, and the fastest constant
// speed the default limits allow is printed with the limit that binds.
#include <cmath>
#include <cstdio>
#include <vector>

#include "steadyfeed/core/linear_delta.hpp"
#include "steadyfeed/io/config.hpp"
#include "steadyfeed/plan/limit_scan.hpp"
#include "steadyfeed/plan/max_speed.hpp"
#include "steadyfeed/plan/path_builder.hpp"
#include "steadyfeed/plan/path_samples.hpp"
#include "steadyfeed/plan/speed_choice.hpp"

namespace {

using namespace steadyfeed;

// The closed 72-gon on a circle of 20 mm radius, starting and ending at (20, 0, 0) [mm].
std::vector<Eigen::Vector3d> circle_points() {
  constexpr int sides = 72;
  constexpr double radius = 20.0;
  std::vector<Eigen::Vector3d> points;
  for (int k = 0; k <= sides; ++k) {
    const double a = 2 * M_PI * k / sides;
    points.emplace_back(radius * std::cos(a), radius * std::sin(a), 0.0);
  }
  return points;
}

void print_location(const Path& path, const PathLocation& at) {
  std::printf("segment %3zu (%s", at.segment,
              path.segment(at.segment).kind == SegmentKind::line ? "line" : "blend");
  if (at.corner >= 0)
    std::printf(", corner %d at vertex %zu", at.corner,
                path.corners()[static_cast<std::size_t>(at.corner)].vertex);
  std::printf("), s = %7.3f mm, at (%7.3f, %7.3f, %5.2f) mm", at.s, at.position.x(),
              at.position.y(), at.position.z());
}

}  // namespace

int main() {
  PathSettings settings;
  settings.blend = {BlendShape::parabola, BlendSizing::delta, 0.45, 1.0};
  const Path path = build_paths(circle_points(), settings).runs.at(0);
  const LinearDelta delta;  // default geometry: R = 105 mm, L = 250 mm
  const MachineLimits limits = default_machine_limits();  // of the shipped configuration
  MotionSettings motion;
  motion.speed = 5.0;           // mm/s
  motion.acceleration = 100.0;  // mm/s^2
  motion.servo_period = 1e-3;   // s

  std::printf("72-gon R = 20 mm, parabola blends delta = 0.45 mm: %zu segments, %.3f mm\n",
              path.size(), path.length());
  std::printf("limits: |qd| <= %g mm/s, |qdd| <= %g mm/s^2, tool %g mm/s^2, %g mm/s\n\n",
              limits.max_joint_velocity, limits.max_joint_acceleration, limits.max_acceleration,
              limits.max_speed);

  // At constant speed (the ramps left out): where the carriage accelerations peak.
  ScanSettings cruise;
  cruise.ramps = false;
  const FeasibilityReport r = scan(path, delta, motion, limits, cruise);
  const std::vector<PathSample> samples = path_samples(path, delta);
  std::printf("joint acceleration peaks at a constant %.0f mm/s (%zu samples):\n", motion.speed,
              r.samples);
  for (int i = 0; i < LinearDelta::joint_count; ++i) {
    const JointPeak& peak = r.joints[static_cast<std::size_t>(i)];
    std::printf("  %s: |qdd| = %.4f mm/s^2 on ", LinearDelta::joint_name(i), peak.acceleration);
    print_location(path, peak.acceleration_at);
    std::printf("\n");
    // Where qd = v J_i t changes sign: the carriage reverses there (twice per circle: on the
    // far side of the circle from the tower, where the peak is, and on the near side).
    for (std::size_t k = 1; k < samples.size(); ++k) {
      const PathSample& a = samples[k - 1];
      const PathSample& b = samples[k];
      if (!(a.jt(i) * b.jt(i) < 0)) continue;
      const double v2 = motion.speed * motion.speed;
      std::printf("      qd %+.2e -> %+.2e mm/s (|qdd| %.4f mm/s^2), %8.3f mm from the peak: ",
                  motion.speed * a.jt(i), motion.speed * b.jt(i), v2 * std::fabs(b.g(i)),
                  b.where.s - peak.acceleration_at.s);
      print_location(path, b.where);
      std::printf("\n");
    }
  }

  // With the ramps of the trapezoid profile the tangential term a J_i t adds to qdd.
  const FeasibilityReport ramps = scan(path, delta, motion, limits);
  std::printf("\nwith ramps at %.0f mm/s^2 (a J_i t adds to qdd while the speed changes):\n",
              motion.acceleration);
  for (int i = 0; i < LinearDelta::joint_count; ++i) {
    const JointPeak& peak = ramps.joints[static_cast<std::size_t>(i)];
    std::printf("  %s: |qdd| = %.4f mm/s^2 on ", LinearDelta::joint_name(i), peak.acceleration);
    print_location(path, peak.acceleration_at);
    std::printf("\n");
  }
  std::printf("  feasible at %.0f mm/s: %s\n", motion.speed, ramps.feasible ? "yes" : "no");

  // The fastest constant speed, without and with the ramp term.
  for (double a : {0.0, motion.acceleration, 1000.0}) {
    const MaxSpeedResult m = max_constant_speed(path, delta, limits, a);
    std::printf("\nmax constant speed (ramp acceleration %g mm/s^2): %.3f mm/s, bound by %s", a,
                m.speed, to_string(m.binding));
    if (m.joint >= 0) std::printf(" of %s", LinearDelta::joint_name(m.joint));
    std::printf("\n  at ");
    print_location(path, m.where);
    std::printf("\n");
  }
  const SpeedChoice choice =
      choose_speed(path, delta, limits, 250.0, 1000.0, SpeedPolicy::max_feasible, 1.0);
  std::printf("\nchoose_speed(max_feasible, 250 mm/s requested): %.3f mm/s%s, %zu corner stops\n",
              choice.speed, choice.lowered ? " (lowered)" : "", choice.stop_vertices.size());
  return 0;
}
