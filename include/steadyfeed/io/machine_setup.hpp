#pragma once
// From a machine configuration to the kinematics' geometry and bounds and to where G28 leaves the
// tool (planning time; may throw steadyfeed::Error(ErrorKind::config)).

#include <Eigen/Core>

#include "steadyfeed/core/cartesian.hpp"
#include "steadyfeed/core/linear_delta.hpp"
#include "steadyfeed/io/config.hpp"
#include "steadyfeed/plan/checks.hpp"

namespace steadyfeed {

// The delta geometry of `config` (MachineConfig::delta, print_radius and minimum_z_position
// included) with the bounds derived from position_endstop, Klipper's top: z at most the lowest
// position_endstop, the radius narrowing above the height where the shortest arm of a carriage at
// its endstop stands vertical, and the vertical through the home position allowed up to the home
// height. Not validated.
//
//   LinearDelta delta = make_linear_delta(delta_geometry(config.machine));
LinearDeltaGeometry delta_geometry(const MachineConfig& config);

// The Cartesian axes of `config` with their travel, position_min to position_max (unbounded
// where unset); throws Error(config) if a minimum exceeds its maximum.
Cartesian cartesian_axes(const MachineConfig& config);

// Carriage heights q [mm] (carriage offsets included) of towers A, B, C at their endstops:
// position_endstop_i + sqrt(L_i^2 - R_i^2) + offset_i, with L_i and R_i trims applied. Needs
// position_endstop.
Eigen::Vector3d endstop_carriage_heights(const MachineConfig& config);

// Where G28 leaves the tool [mm]: machine.home_position when set; for a delta with
// position_endstop, where all three carriages are at their endstops (x = y = 0, z =
// position_endstop when the endstops are equal); otherwise the origin.
Eigen::Vector3d home_position(const MachineConfig& config);

// True if G28 homes all three axes whatever axes it names: a delta whose home is known (its
// towers home together, in Klipper as in Marlin).
bool homes_all_axes(const MachineConfig& config);

}  // namespace steadyfeed
