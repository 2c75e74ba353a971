format: cdpr-robot/1
units: SI
defaults: {drum_radius: 0.1, drum_inertia: 5.0e-4, tension_min: 0.1, tension_max: 0.5, torque_max: 0.3}
motion: 2T
gravity: down
platform: {mass: 1}
cables: [{anchor: [0,0]}, {anchor: [5,0]}, {anchor: [5,5]}]
