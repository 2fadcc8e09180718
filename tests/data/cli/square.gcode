; A small print: two squares with a retraction and travel between them (planner_cli tests).
G21
G90
M83
G1 X10 Y10 Z0.3 F3000
G1 X30 Y10 E0.8 F1200
G1 X30 Y30 E0.8
G1 X10 Y30 E0.8
G1 X10 Y10.5 E0.78
G1 E-1.0 F2400
G0 X-20 Y-20 F6000
G1 E1.0 F2400
G1 X-5 Y-20 E0.6 F1200
G1 X-5 Y-5 E0.6
G1 X-20 Y-5 E0.6
G1 X-20 Y-19.5 E0.58
