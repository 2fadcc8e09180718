planner:
  speed: 30
  blend:
    shape: rational
    delta: 0.5
    weight: 3
