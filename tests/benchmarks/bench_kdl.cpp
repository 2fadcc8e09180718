// The Orocos KDL side of issue 8, on the same cases as bench_tick.cpp and bench_path.cpp:
// Path_RoundedComposite (lines joined by circular arcs of one radius, single-axis rotational
// interpolation, eqradius 1) in a Trajectory_Segment with VelocityProfile_Trap.
//
// KDL has one radius per path where we have one delta per vertex. For the per-tick and
// construction cases the radius is the largest for which every corner's arc starts and ends
// within the same edge cap as ours, min(delta, 0.999 |edge| / 2) from the vertex: an arc of
// radius r at turning angle theta starts r tan(theta/2) before the vertex. (0.999 because KDL
// rejects an arc that needs the whole remaining edge.) For the geometry comparison the radius
// makes the arc's deviation from the vertex, r (1/cos(theta/2) - 1), equal our tolerance.
#include <benchmark/benchmark.h>

#include <kdl/path_roundedcomposite.hpp>
#include <kdl/rotational_interpolation_sa.hpp>
#include <kdl/trajectory_segment.hpp>
#include <kdl/velocityprofile_trap.hpp>

#include <Eigen/Core>
#include <algorithm>
#include <cmath>
#include <limits>
#include <memory>
#include <string>
#include <vector>

#include "bench_cases.hpp"
#include "steadyfeed/plan/checks.hpp"
#include "steadyfeed/core/linear_delta.hpp"
#include "stepper_fixtures.hpp"

namespace {

// Same motion as bench_tick.cpp [mm/s, mm/s^2, s].
constexpr double speed = 20.0, acceleration = 500.0, servo_period = 1e-3;
// KDL's equivalent radius for rotations [mm]; our paths have none.
constexpr double eqradius = 1.0;
// Fraction of the half-edge KDL's arc may use (see the top of the file).
constexpr double edge_share = 0.999;
// Arc-length step of the dense geometry scan [mm].
constexpr double scan_step = 1e-3;

using steadyfeed::bench::case_delta;
using steadyfeed::bench::case_names;
using steadyfeed::bench::case_points;

double turning_angle(const Eigen::Vector3d& a, const Eigen::Vector3d& b, const Eigen::Vector3d& c) {
  const Eigen::Vector3d din = (b - a).normalized(), dout = (c - b).normalized();
  return std::atan2(din.cross(dout).norm(), din.dot(dout));
}

// The largest radius whose arcs stay within min(delta, edge_share |edge| / 2) of every vertex.
double radius_within_caps(const std::vector<Eigen::Vector3d>& pts, double delta) {
  double r = std::numeric_limits<double>::infinity();
  for (std::size_t j = 1; j + 1 < pts.size(); ++j) {
    const double theta = turning_angle(pts[j - 1], pts[j], pts[j + 1]);
    if (!(theta > 1e-9)) continue;
    const double cap = std::min({delta, edge_share * (pts[j] - pts[j - 1]).norm() / 2,
                                 edge_share * (pts[j + 1] - pts[j]).norm() / 2});
    r = std::min(r, cap / std::tan(theta / 2));
  }
  return r;
}

std::unique_ptr<KDL::Path_RoundedComposite> kdl_path(const std::vector<Eigen::Vector3d>& pts,
                                                     double radius) {
  auto path = std::make_unique<KDL::Path_RoundedComposite>(
      radius, eqradius, new KDL::RotationalInterpolation_SingleAxis());
  for (const Eigen::Vector3d& p : pts) path->Add(KDL::Frame(KDL::Vector(p.x(), p.y(), p.z())));
  path->Finish();
  return path;
}

// One iteration is one tick: Pos, Vel and Acc of the trajectory at t = k Ts, k = 0 .. end,
// then k starts again at 0 (an integer compare, inside the timed loop).
void BM_tick_kdl(benchmark::State& state, int which) {
  const std::vector<Eigen::Vector3d> pts = case_points(which);
  const double radius = radius_within_caps(pts, case_delta[which]);
  std::unique_ptr<KDL::Path_RoundedComposite> path = kdl_path(pts, radius);
  auto* profile = new KDL::VelocityProfile_Trap(speed, acceleration);
  profile->SetProfile(0, path->PathLength());
  KDL::Trajectory_Segment trajectory(path.release(), profile);  // owns both
  const auto ticks = static_cast<long>(std::ceil(trajectory.Duration() / servo_period - 1e-9));
  long k = 0;
  for (auto _ : state) {
    const double t = static_cast<double>(k) * servo_period;
    KDL::Frame f = trajectory.Pos(t);
    KDL::Twist v = trajectory.Vel(t);
    KDL::Twist a = trajectory.Acc(t);
    benchmark::DoNotOptimize(f);
    benchmark::DoNotOptimize(v);
    benchmark::DoNotOptimize(a);
    k = k >= ticks ? 0 : k + 1;
  }
  state.SetItemsProcessed(static_cast<std::int64_t>(state.iterations()));
  state.counters["ticks_per_run"] = static_cast<double>(ticks + 1);
  state.counters["radius_mm"] = radius;
}

void BM_build_kdl(benchmark::State& state, int which) {
  const std::vector<Eigen::Vector3d> pts = case_points(which);
  const double radius = radius_within_caps(pts, case_delta[which]);
  for (auto _ : state) {
    std::unique_ptr<KDL::Path_RoundedComposite> path = kdl_path(pts, radius);
    benchmark::DoNotOptimize(path->PathLength());
  }
  state.SetItemsProcessed(static_cast<std::int64_t>(state.iterations()) *
                          static_cast<std::int64_t>(pts.size()));
  state.counters["vertices"] = static_cast<double>(pts.size());
  state.counters["radius_mm"] = radius;
}

// Same tolerances as bench_path.cpp: four-point case, 72-gon [mm].
constexpr double geometry_tolerance[2] = {0.25, 0.01};

// KDL's arcs at our tolerance: the peak curvature is 1/r; the peak joint acceleration comes from
// a dense scan at constant speed, Pos(s), Vel(s, v), Acc(s, v, 0), through the delta's joint
// state.
void BM_geometry_kdl(benchmark::State& state, int which) {
  const std::vector<Eigen::Vector3d> pts = case_points(which);
  // Every corner of both polygons turns by the same angle.
  const double theta = turning_angle(pts[0], pts[1], pts[2]);
  const double radius = geometry_tolerance[which] / (1 / std::cos(theta / 2) - 1);
  const std::unique_ptr<KDL::Path_RoundedComposite> path = kdl_path(pts, radius);
  const steadyfeed::LinearDelta delta = steadyfeed::make_linear_delta({});
  const Eigen::Vector3d lift(0, 0, 50);
  double sampled = 0, joint = 0;
  for (auto _ : state) {
    const double length = path->PathLength();
    const auto n = static_cast<long>(std::ceil(length / scan_step));
    for (long i = 0; i <= n; ++i) {
      const double s = std::min(length, static_cast<double>(i) * scan_step);
      const KDL::Vector p = path->Pos(s).p;
      const KDL::Vector v = path->Vel(s, speed).vel;
      const KDL::Vector a = path->Acc(s, speed, 0).vel;
      steadyfeed::JointState js;
      delta.joint_state(Eigen::Vector3d(p.x(), p.y(), p.z()) + lift,
                        Eigen::Vector3d(v.x(), v.y(), v.z()), Eigen::Vector3d(a.x(), a.y(), a.z()),
                        js);
      sampled = std::max(sampled, a.Norm() / (speed * speed));
      joint = std::max(joint, js.acceleration.cwiseAbs().maxCoeff());
    }
    benchmark::DoNotOptimize(joint);
  }
  state.counters["tolerance_mm"] = geometry_tolerance[which];
  state.counters["deviation_mm"] = radius * (1 / std::cos(theta / 2) - 1);
  state.counters["blend_delta_mm"] = radius * std::tan(theta / 2);
  state.counters["radius_mm"] = radius;
  state.counters["peak_curvature"] = 1 / radius;
  state.counters["peak_curvature_sampled"] = sampled;
  state.counters["peak_joint_acc"] = joint;
}

const bool registered = [] {
  for (int c = 0; c < 3; ++c)
    benchmark::RegisterBenchmark((std::string("BM_tick/kdl/") + case_names[c]).c_str(), BM_tick_kdl,
                                 c);
  for (int c = 0; c < 4; ++c)
    benchmark::RegisterBenchmark((std::string("BM_build/kdl/") + case_names[c]).c_str(),
                                 BM_build_kdl, c);
  for (int c : {1, 0})
    benchmark::RegisterBenchmark((std::string("BM_geometry/kdl/") + case_names[c]).c_str(),
                                 BM_geometry_kdl, c)
        ->Iterations(1);
  return true;
}();

}  // namespace
