machine.tower_angles=[200,320,80]
machine:
  kinematics: cartesian
  max_speed: 200
  tower_radius_trim: [0.1, -0.2, 0]
gcode:
  arc_tolerance: 0.01
  skip_malformed: true
output:
  format: bin
