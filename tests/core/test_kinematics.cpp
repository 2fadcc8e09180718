// Kinematics: linear delta inverse against sphere distances computed from the raw geometry in
// long double, forward/inverse round trips on ideal and calibrated geometries, derivatives against
// central finite differences, workspace statuses and errors, the Cartesian identity, and a
// counting operator new proving the per-tick calls allocate nothing.
#define EIGEN_RUNTIME_NO_MALLOC  // lets the no-allocation test switch Eigen's heap off too
#include <gtest/gtest.h>

#include <atomic>
#include <cmath>
#include <cstdlib>
#include <new>
#include <random>
#include <string>
#include <vector>

#include "steadyfeed/plan/checks.hpp"
#include "steadyfeed/core/cartesian.hpp"
#include "steadyfeed/core/kinematics.hpp"
#include "steadyfeed/core/linear_delta.hpp"

#include "counting_allocator.hpp"

namespace {

using Eigen::Vector3d;
using steadyfeed::Cartesian;
using steadyfeed::ErrorKind;
using steadyfeed::JointState;
using steadyfeed::KinematicsStatus;
using steadyfeed::LinearDelta;
using steadyfeed::LinearDeltaGeometry;

static_assert(steadyfeed::is_kinematics_v<LinearDelta>);
static_assert(steadyfeed::is_kinematics_v<Cartesian>);
static_assert(!steadyfeed::is_kinematics_v<int>);
static_assert(!steadyfeed::is_kinematics_v<LinearDeltaGeometry>);

// Random sweeps run this many cases; STEADYFEED_LONG_TESTS multiplies it for long runs.
int sweep_count(int base) {
  const char* env = std::getenv("STEADYFEED_LONG_TESTS");
  return env != nullptr ? base * std::max(1, std::atoi(env)) : base;
}

// Tower carriage joint centre of tower i at carriage height q, straight from the geometry fields
// in long double (independent of LinearDelta's precomputation).
struct RefTower {
  long double x, y, arm, offset;
};
RefTower ref_tower(const LinearDeltaGeometry& g, int i) {
  const long double pi = 3.141592653589793238462643383279502884L;
  const long double angle =
      (static_cast<long double>(g.tower_angle[i]) + g.angle_trim[i]) * pi / 180.0L;
  const long double radius = static_cast<long double>(g.delta_radius) + g.radius_trim[i];
  return {radius * std::cos(angle), radius * std::sin(angle),
          static_cast<long double>(g.arm_length) + g.arm_length_trim[i], g.carriage_offset[i]};
}

// Reference inverse: carriage height such that the arm of length L_i ends at p, carriage above.
Vector3d ref_inverse(const LinearDeltaGeometry& g, const Vector3d& p) {
  Vector3d q;
  for (int i = 0; i < 3; ++i) {
    const RefTower t = ref_tower(g, i);
    const long double dx = p.x() - t.x, dy = p.y() - t.y;
    q(i) = static_cast<double>(p.z() + std::sqrt(t.arm * t.arm - dx * dx - dy * dy) + t.offset);
  }
  return q;
}

LinearDeltaGeometry calibrated_small() {
  LinearDeltaGeometry g;
  g.radius_trim = {0.8, -1.2, 0.4};
  g.angle_trim = {0.3, -0.25, 0.1};
  g.arm_length_trim = {0.5, -0.7, 1.1};
  g.carriage_offset = {2.1, -1.3, 0.7};
  return g;
}

LinearDeltaGeometry calibrated_large() {
  LinearDeltaGeometry g;
  g.delta_radius = 140.0;
  g.arm_length = 300.0;
  g.tower_angle = {212.0, 327.5, 91.0};
  g.radius_trim = {-5.0, 3.0, 4.5};
  g.angle_trim = {-1.0, 2.0, -1.5};
  g.arm_length_trim = {-12.0, 4.0, 9.0};
  g.carriage_offset = {-3.0, 5.5, 11.0};
  g.min_arm_angle = 25.0;
  return g;
}

// Towers numbered clockwise instead of counter-clockwise: forward must still pick the lower point.
LinearDeltaGeometry clockwise() {
  LinearDeltaGeometry g;
  g.tower_angle = {90.0, 330.0, 210.0};
  return g;
}

std::vector<LinearDeltaGeometry> geometries() {
  return {LinearDeltaGeometry{}, calibrated_small(), calibrated_large(), clockwise()};
}

// Uniform random point in a cylinder around the workspace, kept only if inside the workspace.
Vector3d random_reachable(const LinearDelta& delta, std::mt19937& rng) {
  std::uniform_real_distribution<double> xy(-160.0, 160.0), z(-20.0, 300.0);
  for (;;) {
    const Vector3d p(xy(rng), xy(rng), z(rng));
    if (delta.workspace(p).status == KinematicsStatus::ok) return p;
  }
}

TEST(LinearDeltaGeometry, DefaultsAreValid) {
  EXPECT_NO_THROW(steadyfeed::validate(LinearDeltaGeometry{}));
  for (const auto& g : geometries()) EXPECT_NO_THROW(steadyfeed::validate(g));
}

// Each kind of nonsense is rejected with a config error that names the value.
TEST(LinearDeltaGeometry, NonsenseIsRejectedWithConfigError) {
  struct Bad {
    LinearDeltaGeometry g;
    const char* mentions;
  };
  std::vector<Bad> cases;
  LinearDeltaGeometry g;
  g.arm_length = 0.0;
  cases.push_back({g, "arm_length"});
  g = {};
  g.arm_length = -250.0;
  cases.push_back({g, "arm_length"});
  g = {};
  g.delta_radius = 0.0;
  cases.push_back({g, "delta_radius"});
  g = {};
  g.arm_length = 100.0;  // shorter than R = 105: cannot reach the centre
  cases.push_back({g, "too short to reach the centre"});
  g = {};
  g.arm_length = 110.0;  // reaches the centre, but flatter than 20 degrees there
  cases.push_back({g, "too short to reach the centre"});
  g = {};
  g.arm_length_trim = {0.0, -160.0, 0.0};
  cases.push_back({g, "tower B"});
  g = {};
  g.arm_length = std::nan("");
  cases.push_back({g, "NaN"});
  g = {};
  g.angle_trim[2] = std::numeric_limits<double>::infinity();
  cases.push_back({g, "NaN or infinity"});
  g = {};
  g.tower_angle = {90.0, 270.0, 90.0};
  cases.push_back({g, "one line"});
  g = {};
  g.carriage_min = 600.0;
  cases.push_back({g, "carriage_min"});
  g = {};
  g.min_arm_angle = 90.0;
  cases.push_back({g, "min_arm_angle"});
  g = {};
  g.radius_trim = {-110.0, 0.0, 0.0};
  cases.push_back({g, "tower A"});
  for (const Bad& bad : cases) {
    try {
      (void)steadyfeed::make_linear_delta(bad.g);
      ADD_FAILURE() << "accepted a geometry that should mention " << bad.mentions;
    } catch (const steadyfeed::Error& e) {
      EXPECT_EQ(e.kind(), ErrorKind::config);
      EXPECT_NE(e.message().find(bad.mentions), std::string::npos) << e.what();
    }
    char message[320] = {};
    EXPECT_TRUE(steadyfeed::geometry_problem(bad.g, message, sizeof message));
    EXPECT_NE(std::string(message).find("linear delta"), std::string::npos);
  }
}

TEST(LinearDelta, TowerPositionsFollowMarlinNumbering) {
  const LinearDelta delta;
  // Tower A at 210 degrees is front left, B at 330 front right, C at 90 at the back.
  EXPECT_NEAR(delta.tower_position(0).x(), -105.0 * std::sqrt(3.0) / 2, 1e-12);
  EXPECT_NEAR(delta.tower_position(0).y(), -52.5, 1e-12);
  EXPECT_NEAR(delta.tower_position(1).x(), 105.0 * std::sqrt(3.0) / 2, 1e-12);
  EXPECT_NEAR(delta.tower_position(1).y(), -52.5, 1e-12);
  EXPECT_NEAR(delta.tower_position(2).x(), 0.0, 1e-12);
  EXPECT_NEAR(delta.tower_position(2).y(), 105.0, 1e-12);
  EXPECT_STREQ(LinearDelta::joint_name(2), "tower C");
}

// A golden case by hand: at the centre every carriage is sqrt(L^2 - R^2) above the effector.
TEST(LinearDelta, InverseAtCentreIsPythagoras) {
  const LinearDelta delta;
  Vector3d q;
  ASSERT_EQ(delta.inverse(Vector3d(0, 0, 10), q), KinematicsStatus::ok);
  const double h = std::sqrt(250.0 * 250.0 - 105.0 * 105.0);
  for (int i = 0; i < 3; ++i) EXPECT_NEAR(q(i), 10.0 + h, 1e-12);
}

TEST(LinearDelta, InverseMatchesLongDoubleReference) {
  for (const auto& g : geometries()) {
    const LinearDelta delta(g);
    std::mt19937 rng(7);
    for (int n = 0; n < sweep_count(2000); ++n) {
      const Vector3d p = random_reachable(delta, rng);
      Vector3d q;
      ASSERT_EQ(delta.inverse(p, q), KinematicsStatus::ok);
      const Vector3d want = ref_inverse(g, p);
      for (int i = 0; i < 3; ++i) {
        EXPECT_NEAR(q(i), want(i), 1e-10);
        // The arm joins carriage and effector: its length is the calibrated one, carriage above.
        const RefTower t = ref_tower(g, i);
        const long double dz = q(i) - t.offset - p.z();
        const long double dx = p.x() - t.x, dy = p.y() - t.y;
        EXPECT_NEAR(static_cast<double>(std::sqrt(dx * dx + dy * dy + dz * dz)),
                    static_cast<double>(t.arm), 1e-10);
        EXPECT_GT(dz, 0);
      }
    }
  }
}

TEST(LinearDelta, InverseThenForwardRoundTrip) {
  for (const auto& g : geometries()) {
    const LinearDelta delta(g);
    std::mt19937 rng(11);
    double worst = 0;
    for (int n = 0; n < sweep_count(5000); ++n) {
      const Vector3d p = random_reachable(delta, rng);
      Vector3d q, back;
      ASSERT_EQ(delta.inverse(p, q), KinematicsStatus::ok);
      ASSERT_EQ(delta.forward(q, back), KinematicsStatus::ok) << p.transpose();
      worst = std::max(worst, (back - p).norm());
    }
    EXPECT_LE(worst, 1e-9);
  }
}

TEST(LinearDelta, ForwardThenInverseRoundTrip) {
  for (const auto& g : geometries()) {
    const LinearDelta delta(g);
    Vector3d centre_q;
    ASSERT_EQ(delta.inverse(Vector3d(0, 0, 100), centre_q), KinematicsStatus::ok);
    std::mt19937 rng(13);
    std::uniform_real_distribution<double> dq(-60.0, 60.0);
    int solved = 0;
    const int count = sweep_count(5000);
    for (int n = 0; n < count; ++n) {
      const Vector3d q = centre_q + Vector3d(dq(rng), dq(rng), dq(rng));
      Vector3d p, back;
      const KinematicsStatus s = delta.forward(q, p);
      ASSERT_TRUE(p.allFinite());
      if (s != KinematicsStatus::ok) continue;
      ++solved;
      ASSERT_EQ(delta.inverse(p, back), KinematicsStatus::ok);
      EXPECT_LE((back - q).norm(), 1e-9) << q.transpose();
    }
    EXPECT_GT(solved, count / 2);  // the sweep must mostly test something
  }
}

// p(t) = c + sum of sines, with its exact velocity and acceleration.
struct SineTrajectory {
  Vector3d centre, amp[3], omega[3], phase[3];
  Vector3d p(double t) const {
    Vector3d r = centre;
    for (int k = 0; k < 3; ++k)
      for (int d = 0; d < 3; ++d) r(d) += amp[k](d) * std::sin(omega[k](d) * t + phase[k](d));
    return r;
  }
  Vector3d v(double t) const {
    Vector3d r = Vector3d::Zero();
    for (int k = 0; k < 3; ++k)
      for (int d = 0; d < 3; ++d)
        r(d) += amp[k](d) * omega[k](d) * std::cos(omega[k](d) * t + phase[k](d));
    return r;
  }
  Vector3d a(double t) const {
    Vector3d r = Vector3d::Zero();
    for (int k = 0; k < 3; ++k)
      for (int d = 0; d < 3; ++d)
        r(d) -= amp[k](d) * omega[k](d) * omega[k](d) * std::sin(omega[k](d) * t + phase[k](d));
    return r;
  }
};

SineTrajectory random_trajectory(std::mt19937& rng) {
  std::uniform_real_distribution<double> amp(-15.0, 15.0), omega(0.5, 6.0), phase(0.0, 6.28);
  SineTrajectory s;
  s.centre = Vector3d(0, 0, 120);
  for (int k = 0; k < 3; ++k) {
    s.amp[k] = Vector3d(amp(rng), amp(rng), amp(rng));
    s.omega[k] = Vector3d(omega(rng), omega(rng), omega(rng));
    s.phase[k] = Vector3d(phase(rng), phase(rng), phase(rng));
  }
  return s;
}

TEST(LinearDelta, DerivativesMatchFiniteDifferencesAlongSines) {
  for (const auto& g : geometries()) {
    const LinearDelta delta(g);
    std::mt19937 rng(17);
    for (int traj = 0; traj < sweep_count(50); ++traj) {
      const SineTrajectory s = random_trajectory(rng);
      for (double t = 0; t < 3.0; t += 0.05) {
        const double h = 1e-5;  // [s]
        Vector3d q_plus, q_minus, qd, qd_plus, qd_minus, qdd;
        ASSERT_EQ(delta.inverse(s.p(t + h), q_plus), KinematicsStatus::ok);
        ASSERT_EQ(delta.inverse(s.p(t - h), q_minus), KinematicsStatus::ok);
        ASSERT_EQ(delta.joint_velocity(s.p(t), s.v(t), qd), KinematicsStatus::ok);
        ASSERT_EQ(delta.joint_velocity(s.p(t + h), s.v(t + h), qd_plus), KinematicsStatus::ok);
        ASSERT_EQ(delta.joint_velocity(s.p(t - h), s.v(t - h), qd_minus), KinematicsStatus::ok);
        ASSERT_EQ(delta.joint_acceleration(s.p(t), s.v(t), s.a(t), qdd), KinematicsStatus::ok);
        const Vector3d fd_v = (q_plus - q_minus) / (2 * h);
        const Vector3d fd_a = (qd_plus - qd_minus) / (2 * h);
        for (int i = 0; i < 3; ++i) {
          EXPECT_NEAR(qd(i), fd_v(i), 1e-6 * std::max(1.0, std::abs(qd(i))));
          EXPECT_NEAR(qdd(i), fd_a(i), 1e-6 * std::max(1.0, std::abs(qdd(i))));
        }
        // The combined per-tick call agrees with the separate ones.
        JointState js;
        ASSERT_EQ(delta.joint_state(s.p(t), s.v(t), s.a(t), js), KinematicsStatus::ok);
        Vector3d q;
        delta.inverse(s.p(t), q);
        EXPECT_EQ(js.position, q);
        EXPECT_NEAR((js.velocity - qd).norm(), 0.0, 1e-12);
        EXPECT_NEAR((js.acceleration - qdd).norm(), 0.0, 1e-9);
      }
    }
  }
}

// Acceleration against the second difference of positions too, so that an error shared by the
// velocity formula and the acceleration formula cannot hide.
TEST(LinearDelta, AccelerationMatchesSecondDifferenceOfPositions) {
  const LinearDelta delta(calibrated_small());
  std::mt19937 rng(19);
  for (int traj = 0; traj < 20; ++traj) {
    const SineTrajectory s = random_trajectory(rng);
    for (double t = 0; t < 3.0; t += 0.1) {
      // Five-point stencil: its h^4 truncation error is small enough for a tight tolerance.
      const double h = 3e-3;  // [s]
      Vector3d q[5], qdd;
      for (int j = 0; j < 5; ++j) delta.inverse(s.p(t + (j - 2) * h), q[j]);
      ASSERT_EQ(delta.joint_acceleration(s.p(t), s.v(t), s.a(t), qdd), KinematicsStatus::ok);
      const Vector3d fd = (-q[0] + 16 * q[1] - 30 * q[2] + 16 * q[3] - q[4]) / (12 * h * h);
      for (int i = 0; i < 3; ++i)
        EXPECT_NEAR(qdd(i), fd(i), 1e-5 * std::max(1.0, std::abs(qdd(i))));
    }
  }
}

// A circle of radius r in a tilted plane, parametrised by arc length s: t = p'(s), k = p''(s)
// with |k| = 1/r. J t and G must be the first and second arc-length derivatives of q.
TEST(LinearDelta, TangentTermsMatchFiniteDifferencesOnCircle) {
  for (const auto& g : geometries()) {
    const LinearDelta delta(g);
    const double r = 40.0;
    const Vector3d c(10.0, -5.0, 80.0);
    const Vector3d e1 = Vector3d(1.0, 0.2, 0.3).normalized();
    const Vector3d e2 = e1.cross(Vector3d(0.1, -0.3, 1.0)).normalized();
    const auto p = [&](double s) {
      return Vector3d(c + r * (std::cos(s / r) * e1 + std::sin(s / r) * e2));
    };
    for (double s = 0; s < 2 * M_PI * r; s += 1.0) {
      const Vector3d t = -std::sin(s / r) * e1 + std::cos(s / r) * e2;
      const Vector3d k = -(std::cos(s / r) * e1 + std::sin(s / r) * e2) / r;
      ASSERT_NEAR(k.norm(), 1.0 / r, 1e-15);
      Vector3d jt, gg;
      ASSERT_EQ(delta.tangent_terms(p(s), t, k, jt, gg), KinematicsStatus::ok);
      const double h = 1e-2;  // [mm]
      Vector3d q0, q_plus, q_minus;
      delta.inverse(p(s), q0);
      delta.inverse(p(s + h), q_plus);
      delta.inverse(p(s - h), q_minus);
      const Vector3d fd_jt = (q_plus - q_minus) / (2 * h);
      const Vector3d fd_g = (q_plus - 2 * q0 + q_minus) / (h * h);
      for (int i = 0; i < 3; ++i) {
        EXPECT_NEAR(jt(i), fd_jt(i), 1e-6 * std::max(1.0, std::abs(jt(i))));
        EXPECT_NEAR(gg(i), fd_g(i), 1e-6 * std::max(1.0 / r, std::abs(gg(i))));
      }
      // At constant speed v the joint state is v J t and v^2 G; on a ramp a_t J t adds.
      const double v = 120.0, a_t = 900.0;
      JointState js;
      ASSERT_EQ(delta.joint_state(p(s), v * t, a_t * t + v * v * k, js), KinematicsStatus::ok);
      for (int i = 0; i < 3; ++i) {
        EXPECT_NEAR(js.velocity(i), v * jt(i), 1e-9 * v);
        EXPECT_NEAR(js.acceleration(i), v * v * gg(i) + a_t * jt(i), 1e-9 * v * v);
      }
    }
  }
}

TEST(LinearDelta, EachWorkspaceLimitIsReportedWithItsTower) {
  const LinearDelta delta;
  struct Case {
    Vector3d p;
    KinematicsStatus status;
    int tower;
  };
  const Case cases[] = {
      // 263 mm from tower A, 405 mm from tower C: further than the 250 mm arms.
      {Vector3d(0, -300, 100), KinematicsStatus::arm_unreachable, 0},
      // 240 mm from tower C: reachable, but the arm is at 16 degrees, below the 20 degree minimum.
      {Vector3d(0, -135, 50), KinematicsStatus::arm_too_flat, 2},
      // At the centre the carriages are 226.9 mm above the effector: below carriage_min = 0.
      {Vector3d(0, 0, -300), KinematicsStatus::carriage_below_min, 0},
      {Vector3d(0, 0, 400), KinematicsStatus::carriage_above_max, 0},
      // Near tower B its arm is the steepest, so only carriage B goes above the travel (614.6 mm,
      // the others 547 mm).
      {Vector3d(80, -45, 365), KinematicsStatus::carriage_above_max, 1},
      // Far from tower C its arm is the flattest (35 degrees), so only carriage C goes below.
      {Vector3d(0, -100, -150), KinematicsStatus::carriage_below_min, 2},
  };
  for (const Case& c : cases) {
    const steadyfeed::WorkspaceCheck check = delta.workspace(c.p);
    EXPECT_EQ(check.status, c.status) << c.p.transpose();
    EXPECT_EQ(check.joint, c.tower) << c.p.transpose();
    Vector3d q;
    EXPECT_EQ(delta.inverse(c.p, q), c.status);
    EXPECT_TRUE(q.allFinite());
    JointState js;
    EXPECT_EQ(delta.joint_state(c.p, Vector3d(100, -50, 10), Vector3d(1e3, 2e3, -1e3), js),
              c.status);
    EXPECT_TRUE(js.position.allFinite() && js.velocity.allFinite() && js.acceleration.allFinite());
  }
  EXPECT_EQ(delta.workspace(Vector3d(0, 0, 50)).status, KinematicsStatus::ok);
  EXPECT_EQ(delta.workspace(Vector3d(0, 0, 50)).joint, -1);
}

TEST(LinearDelta, CheckWorkspaceThrowsNamingPointLimitAndTower) {
  const LinearDelta delta;
  try {
    steadyfeed::check_workspace(delta, Vector3d(0, -135, 50), 7);
    FAIL() << "no error for a point with a too flat arm";
  } catch (const steadyfeed::Error& e) {
    EXPECT_EQ(e.kind(), ErrorKind::workspace);
    const std::string m = e.what();
    EXPECT_NE(m.find("point 7"), std::string::npos) << m;
    EXPECT_NE(m.find("(0, -135, 50)"), std::string::npos) << m;
    EXPECT_NE(m.find("arm_too_flat"), std::string::npos) << m;
    EXPECT_NE(m.find("tower C"), std::string::npos) << m;
  }
  try {
    steadyfeed::check_workspace(delta, Vector3d(0, -300, 100), 3);
    FAIL() << "no error for an unreachable point";
  } catch (const steadyfeed::Error& e) {
    EXPECT_NE(std::string(e.what()).find("arm_unreachable at tower A"), std::string::npos)
        << e.what();
  }
  EXPECT_NO_THROW(steadyfeed::check_workspace(delta, Vector3d(10, 20, 30), 0));
}

// Anywhere at all, including absurd points, the per-tick values stay finite.
TEST(LinearDelta, NeverNonFiniteOutsideTheWorkspace) {
  const LinearDelta delta(calibrated_large());
  std::mt19937 rng(23);
  std::uniform_real_distribution<double> coord(-3000.0, 3000.0);
  int outside = 0;
  for (int n = 0; n < 20000; ++n) {
    const Vector3d p(coord(rng), coord(rng), coord(rng));
    JointState js;
    if (delta.joint_state(p, Vector3d(300, -200, 50), Vector3d(5e3, 1e3, -2e3), js) !=
        KinematicsStatus::ok)
      ++outside;
    ASSERT_TRUE(js.position.allFinite() && js.velocity.allFinite() && js.acceleration.allFinite())
        << p.transpose();
  }
  EXPECT_GT(outside, 10000);
  // Exactly on the reach circle of tower C, where h = 0.
  const Vector3d edge(delta.tower_position(2).x(),
                      delta.tower_position(2).y() - delta.arm_length(2), 40.0);
  JointState js;
  EXPECT_NE(delta.joint_state(edge, Vector3d(1, 1, 1), Vector3d(1, 1, 1), js),
            KinematicsStatus::ok);
  EXPECT_TRUE(js.position.allFinite() && js.velocity.allFinite() && js.acceleration.allFinite());
}

TEST(LinearDelta, ForwardWithoutSolutionReportsItAndStaysFinite) {
  const LinearDelta delta;
  Vector3d p;
  // One carriage 600 mm above the others: no point is 250 mm from all three.
  EXPECT_EQ(delta.forward(Vector3d(200, 200, 800), p), KinematicsStatus::no_solution);
  EXPECT_TRUE(p.allFinite());
  EXPECT_EQ(delta.forward(Vector3d(std::nan(""), 200, 200), p), KinematicsStatus::no_solution);
}

TEST(Cartesian, IsTheIdentity) {
  const Cartesian gantry;
  std::mt19937 rng(29);
  std::uniform_real_distribution<double> c(-500.0, 500.0);
  for (int n = 0; n < 100; ++n) {
    const Vector3d p(c(rng), c(rng), c(rng)), v(c(rng), c(rng), c(rng)), a(c(rng), c(rng), c(rng));
    Vector3d q, back, qd, qdd, jt, g;
    JointState js;
    EXPECT_EQ(gantry.inverse(p, q), KinematicsStatus::ok);
    EXPECT_EQ(gantry.forward(q, back), KinematicsStatus::ok);
    EXPECT_EQ(gantry.joint_velocity(p, v, qd), KinematicsStatus::ok);
    EXPECT_EQ(gantry.joint_acceleration(p, v, a, qdd), KinematicsStatus::ok);
    EXPECT_EQ(gantry.joint_state(p, v, a, js), KinematicsStatus::ok);
    EXPECT_EQ(gantry.tangent_terms(p, v.normalized(), a, jt, g), KinematicsStatus::ok);
    EXPECT_EQ(q, p);
    EXPECT_EQ(back, p);
    EXPECT_EQ(qd, v);
    EXPECT_EQ(qdd, a);
    EXPECT_EQ(js.position, p);
    EXPECT_EQ(js.velocity, v);
    EXPECT_EQ(js.acceleration, a);
    EXPECT_EQ(jt, v.normalized());
    EXPECT_EQ(g, a);
  }
}

TEST(Cartesian, TravelLimitsAreReportedPerAxis) {
  const Cartesian gantry = steadyfeed::make_cartesian(Vector3d(0, 0, 0), Vector3d(300, 200, 100));
  EXPECT_EQ(gantry.workspace(Vector3d(150, 100, 50)).status, KinematicsStatus::ok);
  const steadyfeed::WorkspaceCheck below = gantry.workspace(Vector3d(10, -1, 50));
  EXPECT_EQ(below.status, KinematicsStatus::carriage_below_min);
  EXPECT_EQ(below.joint, 1);
  const steadyfeed::WorkspaceCheck above = gantry.workspace(Vector3d(10, 10, 101));
  EXPECT_EQ(above.status, KinematicsStatus::carriage_above_max);
  EXPECT_EQ(above.joint, 2);
  try {
    steadyfeed::check_workspace(gantry, Vector3d(10, 10, 101), 42);
    FAIL() << "no error for a point above the Z travel";
  } catch (const steadyfeed::Error& e) {
    EXPECT_EQ(e.kind(), ErrorKind::workspace);
    EXPECT_NE(std::string(e.what()).find("point 42"), std::string::npos) << e.what();
    EXPECT_NE(std::string(e.what()).find("carriage_above_max at axis Z"), std::string::npos)
        << e.what();
  }
  EXPECT_THROW((void)steadyfeed::make_cartesian(Vector3d(0, 5, 0), Vector3d(1, 4, 1)),
               steadyfeed::Error);
  EXPECT_THROW((void)steadyfeed::make_cartesian(Vector3d(0, 0, std::nan("")), Vector3d(1, 1, 1)),
               steadyfeed::Error);
}

// The same generic code serves both machines: one function template, two instantiations.
template <typename Kinematics>
double generic_joint_sum(const Kinematics& k, const Vector3d& p) {
  JointState js;
  k.joint_state(p, Vector3d(1, 2, 3), Vector3d(4, 5, 6), js);
  return js.position.sum() + js.velocity.sum() + js.acceleration.sum();
}

TEST(KinematicsInterface, GenericCodeServesBothMachines) {
  EXPECT_DOUBLE_EQ(generic_joint_sum(Cartesian(), Vector3d(1, 1, 1)), 3.0 + 6.0 + 15.0);
  EXPECT_TRUE(std::isfinite(generic_joint_sum(LinearDelta(), Vector3d(1, 1, 1))));
  EXPECT_STREQ(steadyfeed::to_string(KinematicsStatus::arm_too_flat), "arm_too_flat");
}

TEST(KinematicsAllocation, CounterSeesAllocations) {
  const long before = steadyfeed::test::allocation_count();
  // A direct call, not a new-expression: the compiler may not elide it at any optimisation level.
  void* volatile raw = ::operator new(16);
  ::operator delete(raw);
  EXPECT_EQ(steadyfeed::test::allocation_count() - before, 1);
}

TEST(KinematicsAllocation, PerTickCallsAllocateNothing) {
  const LinearDelta delta(calibrated_small());
  const Cartesian gantry;
  JointState js;
  Vector3d q, back, jt, g;
  double sink = 0;
  const long before = steadyfeed::test::allocation_count();
  Eigen::internal::set_is_malloc_allowed(false);
  for (int n = 0; n < 100000; ++n) {
    const double s = 1e-4 * n;
    const Vector3d p(40 * std::sin(s), 40 * std::cos(1.3 * s), 100 + 20 * std::sin(0.7 * s));
    const Vector3d v(40 * std::cos(s), -52 * std::sin(1.3 * s), 14 * std::cos(0.7 * s));
    (void)delta.joint_state(p, v, -p, js);
    (void)delta.inverse(p, q);
    (void)delta.forward(q, back);
    (void)delta.tangent_terms(p, v.normalized(), Vector3d(0, 0.01, 0), jt, g);
    (void)delta.workspace(p);
    (void)gantry.joint_state(p, v, -p, js);
    sink += js.acceleration.sum() + back.sum() + g.sum();
  }
  Eigen::internal::set_is_malloc_allowed(true);
  EXPECT_EQ(steadyfeed::test::allocation_count() - before, 0);
  EXPECT_TRUE(std::isfinite(sink));
}

}  // namespace
