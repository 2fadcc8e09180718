# Placeholder until planner_cli lands: apps are added below.
