output.format=csv
machine: {delta_radius: 100, arm_length: 240, carriage_min: -5}
