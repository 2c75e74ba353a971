# A parameter sweep (cdpr sweep run examples/sweeps/mass_and_torque.yaml --out session/results.jsonl):
# how the platform mass and the motors' torque limit change what the thesis robot guarantees
# along the thesis path. 5 x 4 = 20 cases; on a cluster, job I of N runs --shard I/N.
format: cdpr-sweep/1
# robot: my_robot.yaml             # relative to this file; the embedded thesis robot when omitted
vary:
  platform.mass: {from: 0.04, to: 0.12, num: 5}     # kg
  defaults.torque_max: [0.05, 0.1, 0.2, 0.3]       # N m
path: {start: [1.5, 4], end: [4, 1]}                # m
# path: {file: ../paths/circle.yaml}                # or a path file, relative to this file
law: {name: poly5, duration: 1.54}                  # s: checked against the index
compute: [index, check, optimal, map]
points: 201
map: {resolution: 40, require_accel: 2.0}           # cells per side; m/s^2
