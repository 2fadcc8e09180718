// Example 1: the paper's two test paths. Prints the corner diagnostics of the four-point path
// (its Figure 3) and of the 72-gon circle (section 6.2), and the speed ripple of the Taylor and
// exact steppers at 5, 10 and 20 mm/s beside the paper's figures.
//
// Ripple is measured from the geometry: the arc length of each setpoint's (segment, u) on the
// path, differenced between ticks, over the cruise phase.
#include <cmath>
#include <cstdio>
#include <vector>

#include "steadyfeed/plan/path_builder.hpp"
#include "steadyfeed/core/stepper.hpp"

namespace {

using namespace steadyfeed;

void print_corners(const char* title, const Path& path) {
  std::printf("%s: %zu segments, length %.6f mm\n", title, path.size(), path.length());
  std::printf("  %6s %10s %8s %7s %12s %14s\n", "vertex", "angle[deg]", "delta", "capped",
              "deviation", "peak curv[1/mm]");
  for (const CornerReport& c : path.corners()) {
    std::printf("  %6zu %10.3f %8.4f %7s %12.6f %14.4f\n", c.vertex, c.turning_angle * 180 / M_PI,
                c.delta, c.capped ? "yes" : "no", c.deviation, c.peak_curvature);
  }
}

double ripple(const Path& path, const MotionSettings& m, StepperMode mode) {
  Stepper stepper(path, m, mode);
  const auto& profile = stepper.profile();
  Setpoint sp;
  double prev_s = 0, prev_t = -1, worst = 0;
  for (TickStatus status = TickStatus::working; status == TickStatus::working;) {
    status = stepper.step(sp);
    if (is_error(status)) return -1;
    const double s = path.segment(sp.segment).start + path.arc_length(sp.segment, sp.u);
    if (prev_t >= profile.cruise_begin() && sp.t <= profile.cruise_end())
      worst = std::fmax(worst, std::fabs((s - prev_s) / (m.speed * m.servo_period) - 1));
    prev_s = s;
    prev_t = sp.t;
  }
  return worst;
}

}  // namespace

int main() {
  PathSettings settings;
  settings.blend = {BlendShape::parabola, BlendSizing::delta, 1.0, 1.0};
  const Path four =
      build_paths({{0, 0, 0}, {30, 0, 0}, {30, 20, 0}, {60, 20, 0}}, settings).runs[0];
  print_corners("four-point path, delta 1 mm", four);

  std::vector<Eigen::Vector3d> circle;
  for (int k = 0; k <= 72; ++k)
    circle.emplace_back(20 * std::cos(2 * M_PI * k / 72), 20 * std::sin(2 * M_PI * k / 72), 0);
  settings.blend.size = 0.45;
  const Path polygon = build_paths(circle, settings).runs[0];
  std::printf("\n72-gon of radius 20 mm, delta 0.45 mm: %zu corners, first three:\n",
              polygon.corners().size());
  for (std::size_t i = 0; i < 3; ++i) {
    const CornerReport& c = polygon.corners()[i];
    std::printf("  vertex %zu: angle %.3f deg, delta %.4f, deviation %.6f mm, curvature %.4f\n",
                c.vertex, c.turning_angle * 180 / M_PI, c.delta, c.deviation, c.peak_curvature);
  }

  std::printf("\nspeed ripple on the four-point path, a = 100 mm/s^2, Ts = 1 ms\n");
  std::printf("  %8s %12s %12s %12s\n", "v[mm/s]", "paper[%]", "taylor[%]", "exact[%]");
  const double paper[] = {0.14, 0.27, 0.22};
  int i = 0;
  for (double v : {5.0, 10.0, 20.0}) {
    MotionSettings m;
    m.speed = v;              // mm/s
    m.acceleration = 100.0;  // mm/s^2
    m.servo_period = 1e-3;   // s
    std::printf("  %8.0f %12.2f %12.5f %12.2e\n", v, paper[i++],
                100 * ripple(four, m, StepperMode::taylor),
                100 * ripple(four, m, StepperMode::exact));
  }
  return 0;
}
