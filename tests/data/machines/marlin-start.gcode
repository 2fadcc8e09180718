; start G-code of a Marlin delta: the machine's calibration, then homing and a square
M665 L269 R134.4 H295.6 X0.25 Y-0.31 A0.12 B-0.08
M666 X-0.42 Y-0.18 Z0
G28
G1 Z10 F6000
G1 X40 Y0
G1 X40 Y40 E1 F1800
G1 X0 Y40 E2
G1 X0 Y0 E3
