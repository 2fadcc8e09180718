planner.blend.tolerance=0.01
planner:
  stepper: taylor
  speed_policy: max_feasible
  reversal_angle: 170
  collinear_angle: 1e-3
  merge_distance: 0
