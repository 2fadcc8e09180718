#pragma once
// Linear delta kinematics: three vertical towers, carriages joined to the effector by parallel
// arms (MATH section 5), and the constant-speed terms of the feasibility scan (MATH section 6).
// The geometry is checked once at planning time; the per-tick calls are bare formulas.

#include <Eigen/Core>
#include <Eigen/Geometry>
#include <array>
#include <cmath>
#include <cstddef>
#include <cstdio>
#include <limits>

#include "steadyfeed/core/kinematics.hpp"

namespace steadyfeed {

// Geometry and calibration of a linear delta. The defaults describe a plausible printer (bed of
// about 120 mm radius) so that tests and examples need not invent one; they are the defaults of
// the configuration's machine keys (config/default.yaml), which fill this struct.
struct LinearDeltaGeometry {
  double delta_radius = 105.0;  // R [mm]: horizontal tower-to-centre distance, effector offset out
  double arm_length = 250.0;    // L [mm]: diagonal rod, joint centre to joint centre
  // Tower angles about the centre [deg], towers A, B, C as numbered by Marlin and Klipper.
  std::array<double, 3> tower_angle = {210.0, 330.0, 90.0};
  // Per-tower corrections as printer calibrations report them (Marlin M665 tower angle trim and
  // diagonal rod trim, Klipper's per-stepper angle, radius and arm_length).
  std::array<double, 3> radius_trim = {0.0, 0.0, 0.0};      // added to R per tower [mm]
  std::array<double, 3> angle_trim = {0.0, 0.0, 0.0};       // added to tower_angle [deg]
  std::array<double, 3> arm_length_trim = {0.0, 0.0, 0.0};  // added to L per tower [mm]
  std::array<double, 3> carriage_offset = {0.0, 0.0, 0.0};  // endstop offsets added to q_i [mm]
  double carriage_min = 0.0;    // lowest commanded carriage height q_i, offset included [mm]
  double carriage_max = 550.0;  // highest commanded carriage height q_i, offset included [mm]
  double min_arm_angle = 20.0;  // arm vs horizontal [deg]; flatter arms lose stiffness and reach
  // Tool bounds, checked at path vertices (move end points, as Klipper checks them) by
  // workspace(), not per tick; infinite values check nothing.
  double print_radius = std::numeric_limits<double>::infinity();  // largest XY radius [mm]
  double min_z = -std::numeric_limits<double>::infinity();        // lowest tool z [mm]
  double max_z = std::numeric_limits<double>::infinity();         // highest tool z [mm]
  // Above this z the allowed radius narrows to max_z - z, Klipper's cone under the endstops
  // (delta.py: limit_z, the lowest carriage endstop height less its arm) [mm].
  double taper_z = std::numeric_limits<double>::infinity();
  // Klipper lets the tool anywhere on the vertical through the home position from min_z up to
  // the home height, whatever the other bounds say (homing moves).
  bool has_home = false;                      // home_x/y/z are set [-]
  double home_x = 0, home_y = 0, home_z = 0;  // home position [mm]
};

namespace detail {

// Tower positions and arm lengths derived from a geometry, shared by validation and LinearDelta.
struct DeltaTowers {
  std::array<double, 3> x{}, y{}, radius{}, arm{};  // [mm]
};

inline DeltaTowers delta_towers(const LinearDeltaGeometry& g) noexcept {
  constexpr double deg = 3.14159265358979323846 / 180.0;
  DeltaTowers t;
  for (int i = 0; i < 3; ++i) {
    t.radius[i] = g.delta_radius + g.radius_trim[i];
    t.arm[i] = g.arm_length + g.arm_length_trim[i];
    const double angle = (g.tower_angle[i] + g.angle_trim[i]) * deg;
    t.x[i] = t.radius[i] * std::cos(angle);
    t.y[i] = t.radius[i] * std::sin(angle);
  }
  return t;
}

}  // namespace detail

// Planning-time check of a geometry without exceptions (usable by firmware): returns true and
// writes a message into `message` (at most `size` bytes) if the geometry cannot work.
inline bool geometry_problem(const LinearDeltaGeometry& g, char* message,
                             std::size_t size) noexcept {
  static const char* const tower[3] = {"A", "B", "C"};
  // Towers closer to a line than this (area of their triangle over R^2) make forward ill-posed.
  constexpr double min_tower_spread = 1e-3;
  const auto bad = [&](const char* text) {
    std::snprintf(message, size, "linear delta: %s", text);
    return true;
  };
  bool finite = std::isfinite(g.delta_radius) && std::isfinite(g.arm_length) &&
                std::isfinite(g.min_arm_angle) && !std::isnan(g.carriage_min) &&
                !std::isnan(g.carriage_max);
  for (int i = 0; i < 3; ++i) {
    finite = finite && std::isfinite(g.tower_angle[i]) && std::isfinite(g.radius_trim[i]) &&
             std::isfinite(g.angle_trim[i]) && std::isfinite(g.arm_length_trim[i]) &&
             std::isfinite(g.carriage_offset[i]);
  }
  if (!finite) return bad("every geometry value must be a finite number (found NaN or infinity)");
  char text[200];
  if (!(g.delta_radius > 0)) {
    std::snprintf(text, sizeof text, "delta_radius must be positive, got %g mm", g.delta_radius);
    return bad(text);
  }
  if (!(g.arm_length > 0)) {
    std::snprintf(text, sizeof text, "arm_length must be positive, got %g mm", g.arm_length);
    return bad(text);
  }
  if (!(g.min_arm_angle >= 0 && g.min_arm_angle < 90)) {
    std::snprintf(text, sizeof text, "min_arm_angle must be in [0, 90) degrees, got %g",
                  g.min_arm_angle);
    return bad(text);
  }
  if (!(g.print_radius > 0) || !(g.min_z < g.max_z) || std::isnan(g.taper_z) ||
      !std::isfinite(g.home_x + g.home_y + g.home_z)) {
    std::snprintf(text, sizeof text,
                  "tool bounds: print_radius (%g mm) must be positive, min_z (%g mm) below max_z "
                  "(%g mm), the taper and home finite",
                  g.print_radius, g.min_z, g.max_z);
    return bad(text);
  }
  if (!(g.carriage_min < g.carriage_max)) {
    std::snprintf(text, sizeof text, "carriage_min (%g mm) must be below carriage_max (%g mm)",
                  g.carriage_min, g.carriage_max);
    return bad(text);
  }
  const detail::DeltaTowers t = detail::delta_towers(g);
  const double cos_min = std::cos(g.min_arm_angle * 3.14159265358979323846 / 180.0);
  for (int i = 0; i < 3; ++i) {
    if (!(t.radius[i] > 0)) {
      std::snprintf(text, sizeof text, "radius of tower %s (delta_radius + trim) is %g mm",
                    tower[i], t.radius[i]);
      return bad(text);
    }
    if (!(t.arm[i] > 0)) {
      std::snprintf(text, sizeof text, "arm length of tower %s (arm_length + trim) is %g mm",
                    tower[i], t.arm[i]);
      return bad(text);
    }
    // The centre must be reachable with an arm steeper than the minimum angle, else there is no
    // workspace worth planning in.
    if (!(t.radius[i] < t.arm[i] * cos_min)) {
      std::snprintf(text, sizeof text,
                    "arm of tower %s (%g mm) is too short to reach the centre from radius %g mm "
                    "at the minimum arm angle of %g degrees",
                    tower[i], t.arm[i], t.radius[i], g.min_arm_angle);
      return bad(text);
    }
  }
  const double area2 =
      (t.x[1] - t.x[0]) * (t.y[2] - t.y[0]) - (t.y[1] - t.y[0]) * (t.x[2] - t.x[0]);
  if (!(std::abs(area2) > min_tower_spread * g.delta_radius * g.delta_radius)) {
    return bad("the three towers are (nearly) on one line; check tower_angle and angle_trim");
  }
  return false;
}


// Linear delta kinematics over a validated geometry. Joints are carriage heights q_i [mm], towers
// A, B, C in the order of LinearDeltaGeometry. All members are noexcept and allocation-free.
//
//   const LinearDelta delta(geometry);  // after geometry_problem(), or plan/make_linear_delta
//   JointState js;
//   if (delta.joint_state(p, v, a, js) != KinematicsStatus::ok) { /* stop the machine */ }
class LinearDelta {
 public:
  static constexpr int joint_count = 3;  // three carriages
  // Arm heights below this are clamped so that 1/h stays finite outside the workspace, and count
  // as too flat even with a zero minimum arm angle [mm].
  static constexpr double height_floor = 1e-3;

  // Trusts the geometry: check geometry_problem() first, or use make_linear_delta()
  // (plan/checks.hpp), which throws.
  explicit LinearDelta(const LinearDeltaGeometry& geometry = {}) noexcept : geometry_(geometry) {
    const detail::DeltaTowers t = detail::delta_towers(geometry);
    const double sin_min = std::sin(geometry.min_arm_angle * 3.14159265358979323846 / 180.0);
    for (int i = 0; i < 3; ++i) {
      x_[i] = t.x[i];
      y_[i] = t.y[i];
      arm_[i] = t.arm[i];
      arm2_[i] = t.arm[i] * t.arm[i];
      const double min_h = std::fmax(t.arm[i] * sin_min, height_floor);
      min_h2_[i] = min_h * min_h;
      offset_[i] = geometry.carriage_offset[i];
    }
    for (int lane = 0; lane < 4; ++lane) {
      const int i = lane < 3 ? lane : 0;
      lanes_x_[lane] = x_[i];
      lanes_y_[lane] = y_[i];
      lanes_arm2_[lane] = arm2_[i];
      lanes_min_h2_[lane] = min_h2_[i];
      lanes_offset_[lane] = offset_[i];
    }
  }

  // "tower A", "tower B", "tower C" for messages.
  static const char* joint_name(int joint) noexcept {
    static const char* const names[3] = {"tower A", "tower B", "tower C"};
    return joint >= 0 && joint < 3 ? names[joint] : "the tool";
  }

  // The geometry this was built from.
  const LinearDeltaGeometry& geometry() const noexcept { return geometry_; }
  // Tower i position in the horizontal plane, trims applied [mm].
  Eigen::Vector2d tower_position(int i) const noexcept { return {x_[i], y_[i]}; }
  // Arm length of tower i, trim applied [mm].
  double arm_length(int i) const noexcept { return arm_[i]; }

  // Which limit p [mm] violates first (towers in order A, B, C; per tower: reach, arm angle,
  // lower and upper carriage travel; then the tool bounds, joint -1).
  WorkspaceCheck workspace(const Eigen::Vector3d& p) const noexcept {
    for (int i = 0; i < 3; ++i) {
      const double dx = p.x() - x_[i], dy = p.y() - y_[i];
      const double h2 = arm2_[i] - dx * dx - dy * dy;
      const double q = p.z() + std::sqrt(clamp_h2(h2)) + offset_[i];
      const KinematicsStatus s = tower_status(i, h2, q);
      if (s != KinematicsStatus::ok) return {s, i};
    }
    return {tool_status(p), -1};
  }

  // The tool bounds alone at p [mm]: z range, then the print radius with its taper (Klipper's
  // check of a move's end point, homing moves included).
  KinematicsStatus tool_status(const Eigen::Vector3d& p) const noexcept {
    const LinearDeltaGeometry& g = geometry_;
    constexpr double home_line = 1e-9;  // [mm]; G-code reaches home exactly, rounding aside
    if (g.has_home && std::fabs(p.x() - g.home_x) <= home_line &&
        std::fabs(p.y() - g.home_y) <= home_line && p.z() >= g.min_z &&
        p.z() <= g.home_z + home_line)
      return KinematicsStatus::ok;
    if (!(p.z() >= g.min_z)) return KinematicsStatus::z_below_min;
    if (!(p.z() <= g.max_z)) return KinematicsStatus::z_above_max;
    double limit = g.print_radius;
    if (p.z() > g.taper_z) limit = std::fmin(limit, g.max_z - p.z());
    const double r2 = p.x() * p.x() + p.y() * p.y();
    if (!(limit >= 0 && r2 <= limit * limit)) return KinematicsStatus::outside_print_radius;
    return KinematicsStatus::ok;
  }

  // Carriage heights q [mm] for effector position p [mm]: q_i = z + h_i + offset_i.
  KinematicsStatus inverse(const Eigen::Vector3d& p, Eigen::Vector3d& q) const noexcept {
    KinematicsStatus status = KinematicsStatus::ok;
    for (int i = 0; i < 3; ++i) {
      const double dx = p.x() - x_[i], dy = p.y() - y_[i];
      const double h2 = arm2_[i] - dx * dx - dy * dy;
      q(i) = p.z() + std::sqrt(clamp_h2(h2)) + offset_[i];
      if (status == KinematicsStatus::ok) status = tower_status(i, h2, q(i));
    }
    return status;
  }

  // Effector position p [mm] for carriage heights q [mm]: the intersection of the three arm
  // spheres below the carriages. no_solution if the spheres do not meet (p is then finite but
  // meaningless); otherwise the workspace status of p.
  KinematicsStatus forward(const Eigen::Vector3d& q, Eigen::Vector3d& p) const noexcept {
    const Eigen::Vector3d c0(x_[0], y_[0], q(0) - offset_[0]);
    const Eigen::Vector3d e1 = Eigen::Vector3d(x_[1], y_[1], q(1) - offset_[1]) - c0;
    const Eigen::Vector3d e2 = Eigen::Vector3d(x_[2], y_[2], q(2) - offset_[2]) - c0;
    // p - c0 = a e1 + b e2 + s n: the differences of the sphere equations fix a and b.
    const double r1 = 0.5 * (arm2_[0] - arm2_[1] + e1.squaredNorm());
    const double r2 = 0.5 * (arm2_[0] - arm2_[2] + e2.squaredNorm());
    const double g11 = e1.squaredNorm(), g12 = e1.dot(e2), g22 = e2.squaredNorm();
    Eigen::Vector3d n = e1.cross(e2);
    if (n.z() < 0) n = -n;  // towers in either winding: s < 0 is below the carriages
    const double n2 = n.squaredNorm();
    const double a = (r1 * g22 - r2 * g12) / n2, b = (r2 * g11 - r1 * g12) / n2;
    const Eigen::Vector3d w = a * e1 + b * e2;
    const double s2 = (arm2_[0] - w.squaredNorm()) / n2;
    if (!(s2 >= 0)) {
      p = c0 + w;
      return KinematicsStatus::no_solution;
    }
    p = c0 + w - std::sqrt(s2) * n;
    // The lower sphere intersection can still be above a carriage on a steep carriage plane;
    // inverse() would not give q back, so it is not a solution of this machine.
    for (int i = 0; i < 3; ++i) {
      if (!(q(i) - offset_[i] - p.z() >= 0)) return KinematicsStatus::no_solution;
    }
    return workspace(p).status;
  }

  // Joint velocity qd [mm/s] at p [mm] for effector velocity v [mm/s].
  KinematicsStatus joint_velocity(const Eigen::Vector3d& p, const Eigen::Vector3d& v,
                                  Eigen::Vector3d& qd) const noexcept {
    JointState js;
    const KinematicsStatus status = joint_state(p, v, Eigen::Vector3d::Zero(), js);
    qd = js.velocity;
    return status;
  }

  // Joint acceleration qdd [mm/s^2] at p [mm] for effector velocity v [mm/s] and acceleration
  // a [mm/s^2].
  KinematicsStatus joint_acceleration(const Eigen::Vector3d& p, const Eigen::Vector3d& v,
                                      const Eigen::Vector3d& a,
                                      Eigen::Vector3d& qdd) const noexcept {
    JointState js;
    const KinematicsStatus status = joint_state(p, v, a, js);
    qdd = js.acceleration;
    return status;
  }

  // The per-tick call: q [mm], qd [mm/s] and qdd [mm/s^2] from p [mm], v [mm/s], a [mm/s^2],
  // one square root and one division per tower. The towers run side by side in four vector
  // lanes (the fourth repeats tower A), so roots and divisions go two at a time, and all
  // limits are checked with one test; only a broken limit takes the tower-by-tower path.
  KinematicsStatus joint_state(const Eigen::Vector3d& p, const Eigen::Vector3d& v,
                               const Eigen::Vector3d& a, JointState& out) const noexcept {
    using Lanes = Eigen::Array4d;
    const double v2 = v.x() * v.x() + v.y() * v.y();
    const Lanes dx = p.x() - lanes_x_, dy = p.y() - lanes_y_;
    const Lanes h2 = lanes_arm2_ - dx * dx - dy * dy;
    // Inside the workspace h2 >= min_h2 > 0, where no clamp is needed. 1/h as h / h2 is one
    // correctly rounded division, as 1 / h would be, and no faster: both wait for the root.
    const Lanes h = h2.sqrt();
    const Lanes inv_h = h / h2;
    const Lanes lin = (dx * v.x() + dy * v.y()) * inv_h;  // -dh/dt
    const Lanes q = p.z() + h + lanes_offset_;
    // min_h2_ >= height_floor^2 > 0, so this also rules out an unreachable arm and NaN.
    if (!(h2 >= lanes_min_h2_ && q >= geometry_.carriage_min && q <= geometry_.carriage_max).all())
      return joint_state_by_tower(p, v, a, out);
    const Lanes qd = v.z() - lin;
    const Lanes qdd = a.z() - (v2 + dx * a.x() + dy * a.y() + lin * lin) * inv_h;
    out.position = q.head<3>().matrix();
    out.velocity = qd.head<3>().matrix();
    out.acceleration = qdd.head<3>().matrix();
    return KinematicsStatus::ok;
  }

  // Feasibility-scan terms at p [mm] for unit tangent t and curvature vector k [1/mm]: jt = J t
  // [1] and g = G [1/mm], so that at constant speed v qd = v jt and qdd = v^2 g (+ a_t jt on a
  // ramp with tangential acceleration a_t).
  KinematicsStatus tangent_terms(const Eigen::Vector3d& p, const Eigen::Vector3d& t,
                                 const Eigen::Vector3d& k, Eigen::Vector3d& jt,
                                 Eigen::Vector3d& g) const noexcept {
    // With unit speed the velocity is t and the acceleration is k, so the joint-state formulas
    // are exactly J t and G.
    JointState js;
    const KinematicsStatus status = joint_state(p, t, k, js);
    jt = js.velocity;
    g = js.acceleration;
    return status;
  }

 private:
  // joint_state() one tower at a time with h2 clamped (NaN-safe), so that outputs stay finite
  // for finite input anywhere; reports the first limit broken, towers in order A, B, C.
  KinematicsStatus joint_state_by_tower(const Eigen::Vector3d& p, const Eigen::Vector3d& v,
                                        const Eigen::Vector3d& a, JointState& out) const noexcept {
    KinematicsStatus status = KinematicsStatus::ok;
    const double v2 = v.x() * v.x() + v.y() * v.y();
    for (int i = 0; i < 3; ++i) {
      const double dx = p.x() - x_[i], dy = p.y() - y_[i];
      const double h2 = arm2_[i] - dx * dx - dy * dy;
      const double h = std::sqrt(clamp_h2(h2));
      const double inv_h = 1.0 / h;
      const double lin = (dx * v.x() + dy * v.y()) * inv_h;  // -dh/dt
      out.position(i) = p.z() + h + offset_[i];
      out.velocity(i) = v.z() - lin;
      out.acceleration(i) = a.z() - (v2 + dx * a.x() + dy * a.y() + lin * lin) * inv_h;
      if (status == KinematicsStatus::ok) status = tower_status(i, h2, out.position(i));
    }
    return status;
  }

  // NaN-safe clamp: a NaN h2 also becomes the floor, so h never is NaN.
  static double clamp_h2(double h2) noexcept {
    constexpr double floor2 = height_floor * height_floor;
    return h2 > floor2 ? h2 : floor2;
  }

  KinematicsStatus tower_status(int i, double h2, double q) const noexcept {
    if (!(h2 > 0)) return KinematicsStatus::arm_unreachable;
    if (h2 < min_h2_[i]) return KinematicsStatus::arm_too_flat;
    if (q < geometry_.carriage_min) return KinematicsStatus::carriage_below_min;
    if (q > geometry_.carriage_max) return KinematicsStatus::carriage_above_max;
    return KinematicsStatus::ok;
  }

  LinearDeltaGeometry geometry_;
  std::array<double, 3> x_{}, y_{}, arm_{}, arm2_{}, min_h2_{}, offset_{};
  // The same per tower in four lanes for joint_state(); lane 3 repeats tower A.
  Eigen::Array4d lanes_x_, lanes_y_, lanes_arm2_, lanes_min_h2_, lanes_offset_;
};


}  // namespace steadyfeed
