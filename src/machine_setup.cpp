#include "steadyfeed/io/machine_setup.hpp"

#include <algorithm>
#include <cmath>

namespace steadyfeed {

namespace {

// Where all carriages are at their endstops [mm]; needs position_endstop and a valid geometry.
Eigen::Vector3d delta_home(const MachineConfig& config) {
  const LinearDelta delta(config.delta);
  Eigen::Vector3d p;
  // The status is about the tool bounds, not about the point's existence; a geometry whose arms
  // cannot meet there fails validate_config() and make_machine() first.
  (void)delta.forward(endstop_carriage_heights(config), p);
  // Equal endstops home to x = y = 0; the solve leaves rounding of 1e-14 mm, shown in every
  // setpoint of the first travel.
  constexpr double rounding = 1e-9;  // [mm]
  if (std::fabs(p.x()) >= rounding || std::fabs(p.y()) >= rounding) return p;
  p.x() = p.y() = 0.0;
  // At x = y = 0 each tower's endstop height is its position_endstop by definition.
  const std::array<double, 3>& top = *config.position_endstop;
  if (std::fabs(p.z() - top[0]) < rounding && top[0] == top[1] && top[1] == top[2]) p.z() = top[0];
  return p;
}

}  // namespace

Eigen::Vector3d endstop_carriage_heights(const MachineConfig& config) {
  const std::array<double, 3>& top = config.position_endstop.value();
  Eigen::Vector3d q;
  for (int i = 0; i < 3; ++i) {
    const LinearDeltaGeometry& g = config.delta;
    const double arm = g.arm_length + g.arm_length_trim[i];
    const double radius = g.delta_radius + g.radius_trim[i];
    q(i) = top[i] + std::sqrt(std::fmax(arm * arm - radius * radius, 0.0)) + g.carriage_offset[i];
  }
  return q;
}

LinearDeltaGeometry delta_geometry(const MachineConfig& config) {
  LinearDeltaGeometry g = config.delta;
  if (config.position_endstop) {
    const std::array<double, 3>& top = *config.position_endstop;
    g.max_z = std::min({top[0], top[1], top[2]});
    // Klipper's taper (delta.py limit_z): above the lowest z at which a carriage at its endstop
    // would have its arm vertical, the radius is max_z - z.
    const Eigen::Vector3d q = endstop_carriage_heights(config);
    g.taper_z = std::numeric_limits<double>::infinity();
    for (int i = 0; i < 3; ++i) {
      const double arm = g.arm_length + g.arm_length_trim[i];
      g.taper_z = std::fmin(g.taper_z, q(i) - g.carriage_offset[i] - arm);
    }
  }
  if (config.position_endstop || config.home_position) {
    const Eigen::Vector3d home = home_position(config);
    g.has_home = true;
    g.home_x = home.x();
    g.home_y = home.y();
    g.home_z = home.z();
  }
  return g;
}

Cartesian cartesian_axes(const MachineConfig& config) {
  constexpr double inf = std::numeric_limits<double>::infinity();
  Eigen::Vector3d lower = Eigen::Vector3d::Constant(-inf), upper = Eigen::Vector3d::Constant(inf);
  for (int i = 0; i < 3; ++i) {
    if (config.position_min) lower(i) = (*config.position_min)[i];
    if (config.position_max) upper(i) = (*config.position_max)[i];
  }
  return make_cartesian(lower, upper);
}

Eigen::Vector3d home_position(const MachineConfig& config) {
  if (config.home_position) {
    const std::array<double, 3>& h = *config.home_position;
    return {h[0], h[1], h[2]};
  }
  if (config.kinematics == Kinematics::delta && config.position_endstop) return delta_home(config);
  return Eigen::Vector3d::Zero();
}

bool homes_all_axes(const MachineConfig& config) {
  return config.kinematics == Kinematics::delta &&
         (config.position_endstop.has_value() || config.home_position.has_value());
}

}  // namespace steadyfeed
