#pragma once
// How the speed along a run is chosen: a planning choice of its own header, so that the
// feasibility scan needs no part of the configuration API.

namespace steadyfeed {

// How the speed along a run is chosen.
enum class SpeedPolicy {
  // Each stretch at its requested feed wherever every machine limit allows it, slower only
  // around what needs it (run_speed_plan.hpp); constant through blends.
  profile,
  fixed,         // one speed per run, the run's lowest requested feed; infeasible runs reported
  max_feasible,  // one speed per run: the highest up to that feed the machine limits allow
};

}  // namespace steadyfeed
