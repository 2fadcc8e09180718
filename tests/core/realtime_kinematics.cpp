// Compiled with -fno-exceptions -fno-rtti: proves firmware can include the kinematics headers.
// It runs every per-tick member once, so the code is instantiated, not just parsed.
#include <cmath>
#include <cstdio>

#include "steadyfeed/core/cartesian.hpp"
#include "steadyfeed/core/kinematics.hpp"
#include "steadyfeed/core/linear_delta.hpp"

namespace {

bool finite(const Eigen::Vector3d& v) {
  return v.allFinite();
}

template <typename Kinematics>
bool run(const Kinematics& k) {
  const Eigen::Vector3d p(10.0, -20.0, 30.0), v(50.0, 20.0, -5.0), a(100.0, -300.0, 40.0);
  Eigen::Vector3d q, back, qd, qdd, jt, g;
  steadyfeed::JointState js;
  bool ok = k.inverse(p, q) == steadyfeed::KinematicsStatus::ok;
  ok = ok && k.forward(q, back) == steadyfeed::KinematicsStatus::ok;
  ok = ok && k.joint_velocity(p, v, qd) == steadyfeed::KinematicsStatus::ok;
  ok = ok && k.joint_acceleration(p, v, a, qdd) == steadyfeed::KinematicsStatus::ok;
  ok = ok && k.joint_state(p, v, a, js) == steadyfeed::KinematicsStatus::ok;
  ok = ok && k.tangent_terms(p, v.normalized(), Eigen::Vector3d(0.0, 0.01, 0.0), jt, g) ==
                 steadyfeed::KinematicsStatus::ok;
  ok = ok && k.workspace(p).status == steadyfeed::KinematicsStatus::ok;
  // Far outside the workspace the values must still be finite.
  Eigen::Vector3d far_q;
  (void)k.joint_state(Eigen::Vector3d(1e4, 0.0, 0.0), v, a, js);
  (void)k.inverse(Eigen::Vector3d(1e4, 0.0, 0.0), far_q);
  ok = ok && finite(q) && finite(back) && finite(qd) && finite(qdd) && finite(jt) && finite(g) &&
       finite(js.position) && finite(js.velocity) && finite(js.acceleration) && finite(far_q);
  ok = ok && (back - p).norm() < 1e-9;
  std::printf("%.9f %.9f %.9f\n", q.sum(), qd.sum(), qdd.sum());
  return ok;
}

}  // namespace

int main() {
  steadyfeed::LinearDeltaGeometry geometry;
  char message[320];
  if (steadyfeed::geometry_problem(geometry, message, sizeof message)) {
    std::printf("%s\n", message);
    return 1;
  }
  const bool ok = run(steadyfeed::LinearDelta(geometry)) && run(steadyfeed::Cartesian());
  return ok ? 0 : 1;
}
