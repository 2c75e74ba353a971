# Motor sizing inside a design search: for each drum radius, the smallest motor torque (shared
# by all cables) for which the 1.54 s poly5 law along the thesis path and back along a second
# path is guaranteed; the search looks for the radius that needs the smallest motors.
#   cdpr design examples/designs/motor_sizing.yaml --log sizing.jsonl
format: cdpr-design/1
vary:
  defaults.drum_radius: {min: 0.05, max: 0.2}      # m
objective:
  kind: min-torque
  paths:
    - {start: [1.5, 4], end: [4, 1]}
    - {start: [1, 1], end: [4, 4]}
  law: {name: poly5, duration: 1.8}
  samples: 101
optimizer: {maxiter: 4, popsize: 4, seed: 0, tol: 0.01}
