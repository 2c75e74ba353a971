format: cdpr-robot/1
units: SI
motion: planar-point
platform: {mass: 0.08}
defaults: {drum_radius: 0.1, drum_inertia: -5.0e-4, tension_min: 0.1, tension_max: 0.5, torque_max: 0.3}
cables:
  - {name: "1", anchor: [0.0, 0.0]}
  - {name: "2", anchor: [5.0, 0.0]}
  - {name: "3", anchor: [5.0, 5.0]}
  - {name: "4", anchor: [0.0, 5.0]}
