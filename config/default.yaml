# steadyfeed default configuration: a linear delta printer of about 210 mm print diameter.
# planner_cli reads this file when no --config is given; --set KEY=VALUE overrides one key
# (e.g. --set planner.speed=30, --set machine.tower_angles=210,330,90).
# Units are in brackets. Every key is optional: a key left out keeps the value shown here.

# Machine geometry and limits.
machine:
  # Kinematics type [-]: delta (three vertical carriages, towers A, B, C) or cartesian.
  kinematics: delta
  # Carriage arm joint to centre, horizontally, minus the effector joint offset [mm], > 0.
  delta_radius: 105
  # Diagonal rod length, joint to joint [mm], > 0. Each tower's arm (with its trim) must reach
  # the centre steeper than min_arm_angle: delta_radius + trim < (arm_length + trim) times
  # cos(min_arm_angle).
  arm_length: 250
  # Angles of towers A, B, C about the centre, counter-clockwise from +x [deg] (Marlin/Klipper),
  # with their trims not (nearly) on one line.
  tower_angles: [210, 330, 90]
  # Per-tower correction added to delta_radius, towers A, B, C [mm].
  tower_radius_trim: [0, 0, 0]
  # Per-tower correction added to tower_angles, towers A, B, C [deg].
  tower_angle_trim: [0, 0, 0]
  # Per-tower correction added to arm_length, towers A, B, C [mm].
  arm_length_trim: [0, 0, 0]
  # Per-tower constant added to every joint value q_i, towers A, B, C [mm]: it only moves the
  # zero of the joint coordinate for a motion controller that counts from elsewhere. With 0,
  # q_i = z + sqrt(L_i^2 - dx_i^2 - dy_i^2), the carriage positions Klipper's steppers use.
  # Not Klipper's position_endstop (that is machine.position_endstop below).
  carriage_offsets: [0, 0, 0]
  # Lowest allowed carriage height [mm], below carriage_max.
  carriage_min: 0
  # Highest allowed carriage height [mm].
  carriage_max: 550
  # Smallest allowed angle between an arm and the horizontal plane [deg], in [0, 90). A Klipper
  # printer.cfg sets 0: Klipper has no such limit.
  min_arm_angle: 20
  # Carriage speed limit, delta kinematics [mm/s], > 0.
  max_joint_velocity: 300
  # Carriage acceleration limit, delta kinematics [mm/s^2], > 0.
  max_joint_acceleration: 3000
  # Tool acceleration limit, Cartesian kinematics [mm/s^2], > 0.
  max_acceleration: 3000
  # Tool speed limit, Cartesian kinematics [mm/s], > 0.
  max_speed: 300
  # The next six keys are unset by default; planner_cli --machine fills them from a Klipper
  # printer.cfg or Marlin's M665/M666 (README, "Machine files from Klipper and Marlin").
  # Radius about the centre bounding the tool's XY position, delta [mm], > 0 (Klipper's
  # print_radius as Klipper applies it); checked at move end points. Unset: no bound.
  #   print_radius: 95
  # Lowest allowed tool z, delta [mm] (Klipper's minimum_z_position). Unset: no bound.
  #   minimum_z_position: 0
  # Per tower A, B, C: the nozzle's z at x = y = 0 when that tower's carriage is at its endstop
  # [mm] (Klipper's position_endstop; Marlin's M665 H less M851 Z less the M666 adjustment),
  # above minimum_z_position, each carriage there at most carriage_max. A delta's tool
  # then stays at or below the lowest of them, its radius narrows near the top as Klipper's
  # does, and G28 leaves it where all carriages are at their endstops. Unset: no top, G28 goes
  # to the origin.
  #   position_endstop: [300, 300, 300]
  # Tool position after G28 [mm]; unset: as described for position_endstop.
  #   home_position: [0, 0, 300]
  # Travel of axes X, Y, Z, Cartesian kinematics [mm] (Klipper's position_min, position_max),
  # checked at every tick. Unset: no bound.
  #   position_min: [0, 0, 0]
  #   position_max: [200, 200, 200]

# Path building and stepping.
planner:
  # Servo tick period: one joint setpoint per period [s], > 0.
  servo_period: 0.001
  # Speed of extrusion moves [mm/s], > 0. Left unset (as here), each G-code move runs at its
  # own F (mm/min in the file, times M220), capped by the machine limits, and point lists and
  # demos run at 40 mm/s. When set (--set planner.speed=30), it replaces the F of every
  # extrusion move; travels keep theirs.
  # speed: 40
  # Tangential acceleration of speed changes until the file sets one with M204 [mm/s^2], > 0.
  # M204 values (read as gcode.m204 says) replace it,
  # capped at machine.max_acceleration (Cartesian) or machine.max_joint_acceleration (delta).
  acceleration: 1000
  # Jerk limit of speed changes [mm/s^3], > 0. Left unset (as here), speeds change at constant
  # acceleration (trapezoids: the acceleration steps at the start and end of every change).
  # When set (--set planner.max_jerk=50000), every change of speed_policy: profile is an
  # S-curve: the acceleration rises and falls at this rate, from and back to zero, with no
  # step; each change takes about acceleration / max_jerk seconds longer. This is not Marlin's
  # "jerk" (a speed change allowed instantly at a corner) nor its junction deviation; Klipper
  # has no jerk limit.
  # max_jerk: 50000
  # Vertices planned at once on a long run [count]: speed_policy: profile plans a run longer
  # than this (a vase-mode spiral, say) through a window of about this many vertices that moves
  # along it, treating the window's far end as a place where the tool may have to stop and
  # streaming only what no later vertex can change; memory then stays the same however long the
  # run. 0 plans every run whole; else at least 16.
  window_vertices: 1024
  # Speed of non-extruding moves until the file sets an F [mm/s], > 0.
  travel_speed: 150
  # Stepping method [-]: exact (arc-length table, no drift) or taylor (second-order step).
  stepper: exact
  # Speed choice along each run [-]:
  #   profile: every stretch at its requested feed wherever the machine limits allow it,
  #     slowing only before what needs it and speeding up after it, at constant speed through
  #     every blend; no tick exceeds a limit;
  #   fixed: one speed per run, the lowest feed the run asks for, even where it breaks a limit
  #     (reported; refused with --strict);
  #   max_feasible: one speed per run, the highest up to that feed that the limits allow.
  speed_policy: profile
  # Speed floor of fixed and max_feasible: a corner that needs a lower speed becomes an exact
  # stop [mm/s], >= 0. The profile policy slows down for such a corner instead.
  min_corner_speed: 1
  # Turn angle above which a corner is a reversal, stopped without a blend [deg], in (0, 180].
  reversal_angle: 175
  # Turn angle below which consecutive edges count as collinear, not blended [deg], in [0, 180),
  # below reversal_angle.
  collinear_angle: 0.01
  # Consecutive points closer than this are merged [mm], >= 0.
  merge_distance: 1e-9
  # Corner blending.
  blend:
    # Corner blend curve [-]: parabola (quadratic Bezier), rational (rational quadratic Bezier),
    # circular (arc tangent to both edges) or g2 (quartic with zero curvature at both ends: no
    # acceleration step where it meets the lines).
    shape: parabola
    # Size of each blend, give one of the two (setting one clears the other):
    #   delta: distance from the corner along each edge where the blend starts [mm], > 0;
    #   tolerance: largest distance between the blend and the corner point [mm], > 0.
    tolerance: 0.05
    # Middle weight of a rational blend [-], 0 to 1e6 (1 is a parabola; larger hugs the corner).
    weight: 2

# G-code reading.
gcode:
  # Largest chord error when G2/G3 arcs are split into lines [mm], > 0.
  arc_tolerance: 0.002
  # Skip malformed lines with a warning instead of failing [-]: true or false.
  skip_malformed: false
  # Whose letters M204 follows [-]: marlin (Marlin 2.1: P or S sets extrusion moves, T or S
  # travels, R retractions) or klipper (Klipper: S, else min(P, T) when both are given, sets
  # every move; P or T alone, and R, change nothing, with a warning). Slicers write Marlin's
  # "M204 P800", which a Klipper printer refuses, running on at its max_accel. --machine with
  # a Klipper printer.cfg sets klipper.
  m204: marlin

# Setpoint output.
output:
  # Setpoint stream format [-]: csv (text, one line per tick) or bin (packed doubles).
  format: csv
  # Write -o FILE with O_DIRECT, past the page cache, where the file system allows it [-]: true
  # or false. A long program's CSV runs to gigabytes, and copying those into the cache costs a
  # core-second per 500 MB on a small machine; false writes through the cache as usual.
  direct_io: true
