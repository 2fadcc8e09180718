// Issue 20's figures on random corners: every corner is built twice at the same tolerance, with
// parabola and with G2 blends, stepped on the default linear delta at two servo periods, and
// measured from the stepped joint positions alone (differences over cruise ticks), with the
// largest feasible constant speed from max_constant_speed(). Both shapes run at the same speed,
// 10 mm/s or the parabola's largest feasible constant speed if lower (a sharp corner at 10 mm/s
// would need 50 000 mm/s^2 and be a kink of a few ticks for either shape). Prints quantiles
// and the share of corners meeting each target.
// Usage: steadyfeed_g2_corners [corners = 10000] [seed = 20]
#include <Eigen/Core>
#include <algorithm>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <limits>
#include <random>
#include <vector>

#include "steadyfeed/core/linear_delta.hpp"
#include "steadyfeed/core/stepper.hpp"
#include "steadyfeed/plan/max_speed.hpp"
#include "steadyfeed/plan/path_builder.hpp"

namespace {

using namespace steadyfeed;

// Highest speed and ramp acceleration of every run [mm/s], [mm/s^2].
constexpr double top_speed = 10.0, ramp = 500.0;

struct Peaks {
  double acceleration = 0;  // max |qdd_i| over cruise ticks, second differences [mm/s^2]
  double jerk = 0;          // max |third difference of q_i| / Ts^3 over cruise ticks [mm/s^3]
  double tool_jerk = 0;     // max |third difference of the position| / Ts^3, the same [mm/s^3]
};

// Fresnel's S(z) = integral from 0 to z of sin(pi t^2 / 2) dt for 0 <= z <= 1, by its power
// series (terms fall below 1e-17 by n = 10).
double fresnel_s(double z) {
  const double h = M_PI / 2;
  double sum = 0, term = h * z * z * z;  // (-1)^n h^(2n+1) z^(4n+3) / (2n+1)!
  for (int n = 0; n < 12; ++n) {
    sum += term / (4 * n + 3);
    term *= -h * h * z * z * z * z / ((2 * n + 2) * (2 * n + 3));
  }
  return sum;
}

// The least peak |dkappa/ds| [1/mm^2] of any convex curvature-continuous blend that turns
// theta [rad] within `tolerance` [mm] of the vertex (docs/math.md, "Jerk"): the symmetric
// clothoid pair's, pi S(sqrt(theta / pi))^2 / (tolerance^2 cos^2(theta / 2)).
double least_curvature_rate(double theta, double tolerance) {
  const double s = fresnel_s(std::sqrt(theta / M_PI)), c = std::cos(theta / 2);
  return M_PI * s * s / (tolerance * tolerance * c * c);
}

// Joint peaks of `path` stepped at servo period ts, from differences of inverse(position).
Peaks step_peaks(const Path& path, const LinearDelta& delta, double speed, double ts) {
  const MotionSettings motion{speed, ramp, ts};
  Stepper stepper(path, motion);
  const TrapezoidProfile<double>& pr = stepper.profile();
  std::vector<Eigen::Vector3d> q, x;
  std::vector<bool> cruise;
  Setpoint sp;
  for (TickStatus st = TickStatus::working; st == TickStatus::working;) {
    st = stepper.step(sp);
    Eigen::Vector3d qi;
    delta.inverse(sp.position, qi);
    q.push_back(qi);
    x.push_back(sp.position);
    cruise.push_back(sp.t >= pr.cruise_begin() && sp.t <= pr.cruise_end());
  }
  Peaks p;
  for (std::size_t k = 3; k < q.size(); ++k) {
    if (!(cruise[k] && cruise[k - 1] && cruise[k - 2] && cruise[k - 3])) continue;
    const Eigen::Vector3d a = (q[k] - 2 * q[k - 1] + q[k - 2]) / (ts * ts);
    const Eigen::Vector3d j = (q[k] - 3 * q[k - 1] + 3 * q[k - 2] - q[k - 3]) / (ts * ts * ts);
    p.acceleration = std::max(p.acceleration, a.cwiseAbs().maxCoeff());
    p.jerk = std::max(p.jerk, j.cwiseAbs().maxCoeff());
    const Eigen::Vector3d jx = (x[k] - 3 * x[k - 1] + 3 * x[k - 2] - x[k - 3]) / (ts * ts * ts);
    p.tool_jerk = std::max(p.tool_jerk, jx.norm());
  }
  return p;
}

// Quantiles of `v`, and the share of its values at or above `at_least` and at or below
// `at_most`.
void print_quantiles(const char* name, std::vector<double> v, double at_least, double at_most) {
  std::sort(v.begin(), v.end());
  const auto at = [&](double f) { return v[static_cast<std::size_t>(f * (v.size() - 1))]; };
  const auto share =
      std::count_if(v.begin(), v.end(), [&](double x) { return x >= at_least && x <= at_most; });
  std::printf("%-36s min %.4g  p1 %.4g  median %.4g  p99 %.4g  max %.4g  in [%g, %g]: %.2f %%\n",
              name, v.front(), at(0.01), at(0.5), at(0.99), v.back(), at_least, at_most,
              100.0 * static_cast<double>(share) / static_cast<double>(v.size()));
}

}  // namespace

int main(int argc, char** argv) {
  const int corners = argc > 1 ? std::atoi(argv[1]) : 10000;
  std::mt19937_64 rng(argc > 2 ? std::strtoull(argv[2], nullptr, 10) : 20);
  std::uniform_real_distribution<double> turn(10.0, 170.0), edge(5.0, 20.0), tol(0.02, 0.2),
      unit(0.0, 1.0);
  const LinearDelta delta;
  const MachineLimits limits{300.0, 3000.0, 3000.0, 300.0};
  std::vector<double> jerk_gain, period_g2, period_parabola, acc_ratio, speed_ratio;
  // The same for the corners whose parabola delta spans at least resolved_ticks ticks at 1 ms:
  // the parabola's jerk there is v^2 kappa_end / Ts, the G2 blend's v^3 kappa'(0), so their
  // ratio grows as delta / (v Ts) (docs/math.md).
  constexpr double resolved_ticks = 50;
  std::vector<double> gain_resolved, period_resolved;
  // Split by the bound of docs/math.md: the parabola's tool jerk at 1 ms over the least jerk
  // v^3 min max|dkappa/ds| of any G2 blend within the same tolerance is the largest ratio any
  // G2 blend could reach; where it is below 10 the target cannot be met by any shape.
  std::vector<double> gain_possible, gain_impossible, tool_gain_possible, over_bound;
  std::vector<double> best_ratio;
  for (int c = 0; c < corners; ++c) {
    const double theta = turn(rng) * M_PI / 180, heading = 2 * M_PI * unit(rng);
    const Eigen::Vector3d vertex(40 * unit(rng) - 20, 40 * unit(rng) - 20, 20 * unit(rng));
    const Eigen::Vector3d d_in(std::cos(heading), std::sin(heading), 0);
    const Eigen::Vector3d d_out(std::cos(heading + theta), std::sin(heading + theta), 0);
    const std::vector<Eigen::Vector3d> pts{vertex - edge(rng) * d_in, vertex,
                                           vertex + edge(rng) * d_out};
    const double eps = tol(rng);
    Peaks p[2][2];  // [shape][period]
    double vmax[2];
    Path paths[2];
    for (int g2 = 0; g2 < 2; ++g2) {
      PathSettings settings;
      settings.blend = {g2 ? BlendShape::g2 : BlendShape::parabola, BlendSizing::tolerance, eps,
                        1.0};
      paths[g2] = build_paths(pts, settings).runs.at(0);
      vmax[g2] = max_constant_speed(paths[g2], delta, limits, 0.0).speed;
    }
    const double v = std::min(top_speed, vmax[0]);
    for (int g2 = 0; g2 < 2; ++g2) {
      p[g2][0] = step_peaks(paths[g2], delta, v, 1e-3);
      p[g2][1] = step_peaks(paths[g2], delta, v, 2.5e-4);
    }
    jerk_gain.push_back(p[0][0].jerk / p[1][0].jerk);
    const double least_jerk = v * v * v * least_curvature_rate(theta, eps);
    best_ratio.push_back(p[0][0].tool_jerk / least_jerk);
    over_bound.push_back(p[1][0].tool_jerk / least_jerk);
    if (best_ratio.back() >= 10) {
      gain_possible.push_back(jerk_gain.back());
      tool_gain_possible.push_back(p[0][0].tool_jerk / p[1][0].tool_jerk);
    } else {
      gain_impossible.push_back(jerk_gain.back());
    }
    if (paths[0].corners().at(0).delta >= resolved_ticks * v * 1e-3) {
      gain_resolved.push_back(jerk_gain.back());
      period_resolved.push_back(p[1][1].jerk / p[1][0].jerk);
    }
    period_g2.push_back(p[1][1].jerk / p[1][0].jerk);
    period_parabola.push_back(p[0][1].jerk / p[0][0].jerk);
    acc_ratio.push_back(p[1][0].acceleration / p[0][0].acceleration);
    speed_ratio.push_back(vmax[1] / vmax[0]);
  }
  std::printf(
      "%d corners: turn 10-170 deg, edges 5-20 mm, tolerance 0.02-0.2 mm, "
      "min(%g mm/s, parabola's max constant speed)\n",
      corners, top_speed);
  const double inf = std::numeric_limits<double>::infinity();
  print_quantiles("jerk parabola / G2 at 1 ms", jerk_gain, 10, inf);
  print_quantiles("G2 jerk 0.25 ms / 1 ms", period_g2, 0.9, 1.1);
  print_quantiles("parabola jerk 0.25 ms / 1 ms", period_parabola, 0.9, 1.1);
  print_quantiles("cruise |qdd| G2 / parabola at 1 ms", acc_ratio, 0, 1.3);
  print_quantiles("max constant speed G2 / parabola", speed_ratio, 0.8, inf);
  std::printf("%zu corners whose parabola delta spans >= %g ticks at 1 ms:\n", gain_resolved.size(),
              resolved_ticks);
  if (!gain_resolved.empty()) {
    print_quantiles("jerk parabola / G2 at 1 ms", gain_resolved, 10, inf);
    print_quantiles("G2 jerk 0.25 ms / 1 ms", period_resolved, 0.9, 1.1);
  }
  // The bound (docs/math.md, "Jerk"): tool jerk at 1 ms from third differences of positions.
  std::printf(
      "Against the least jerk of any G2 blend at the same tolerance, v^3 K*(theta, eps):\n");
  print_quantiles("G2 (0.6 quartic) tool jerk / bound", over_bound, 1, inf);
  print_quantiles("parabola tool jerk / bound", best_ratio, 10, inf);
  std::printf("%zu corners where a 10x lower jerk is possible (parabola / bound >= 10):\n",
              gain_possible.size());
  if (!gain_possible.empty()) {
    print_quantiles("jerk parabola / G2 at 1 ms", gain_possible, 10, inf);
    print_quantiles("tool jerk parabola / G2 at 1 ms", tool_gain_possible, 10, inf);
  }
  std::printf("%zu corners where no G2 blend can be 10x lower (parabola / bound < 10):\n",
              gain_impossible.size());
  if (!gain_impossible.empty())
    print_quantiles("jerk parabola / G2 at 1 ms", gain_impossible, 10, inf);
  return 0;
}
