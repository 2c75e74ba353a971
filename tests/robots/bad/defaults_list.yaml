format: cdpr-robot/1
units: SI
motion: planar-point
platform: {mass: 0.08}
defaults: [0.1, 5.0e-4]
cables:
  - {name: "1", anchor: [0.0, 0.0]}
  - {name: "2", anchor: [5.0, 0.0]}
  - {name: "3", anchor: [5.0, 5.0]}
  - {name: "4", anchor: [0.0, 5.0]}
