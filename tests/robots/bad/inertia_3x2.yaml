format: cdpr-robot/1
units: SI
defaults: {drum_radius: 0.1, drum_inertia: 5.0e-4, tension_min: 0.1, tension_max: 0.5, torque_max: 0.3}
motion: 3R3T
platform: {mass: 1, inertia: [[0.01, 0], [0, 0.01], [0, 0]]}
cables:
  - {name: a, anchor: [0, 0, 0], attachment: [0.1, 0.1, 0.1]}
  - {name: b, anchor: [1, 0, 0], attachment: [-0.1, 0.1, 0.1]}
  - {name: c, anchor: [1, 1, 0], attachment: [-0.1, -0.1, 0.1]}
  - {name: d, anchor: [0, 1, 0], attachment: [0.1, -0.1, 0.1]}
  - {name: e, anchor: [0, 0, 1], attachment: [0.1, 0.1, -0.1]}
  - {name: f, anchor: [1, 0, 1], attachment: [-0.1, 0.1, -0.1]}
  - {name: g, anchor: [1, 1, 1], attachment: [-0.1, -0.1, -0.1]}
