# A planar rigid platform in a vertical 4 m x 4 m frame: a 0.4 m x 0.2 m bar of 2 kg moved in
# x, y and its angle by 4 cables from the frame corners. Each cable goes to the platform corner
# on the other side in x (the cables cross in pairs over the platform): with every cable going
# straight to the nearest corner the platform can hold hardly any moment, and it loses its
# tensions as soon as it turns; crossed, it turns by more than +-0.5 rad around the centre with
# the cables taut. Drums of 50 mm radius; tensions 2..150 N, motor torque limit 8 N m.
format: cdpr-robot/1
units: SI
name: planar-rigid-4
description: Planar rigid bar, 4 crossed cables, vertical 4 m x 4 m frame
motion: planar-rigid
platform:
  mass: 2.0            # kg
  inertia: 0.05        # kg m^2, about the CoM, normal to the plane
gravity: [0.0, -9.81]  # m/s^2
defaults:
  drum_radius: 0.05    # m
  drum_inertia: 2.0e-4 # kg m^2
  tension_min: 2.0     # N
  tension_max: 150.0   # N
  torque_max: 8.0      # N m
cables:
  - {name: "1", anchor: [0.0, 0.0], attachment: [ 0.2, -0.1]}
  - {name: "2", anchor: [4.0, 0.0], attachment: [-0.2, -0.1]}
  - {name: "3", anchor: [4.0, 4.0], attachment: [-0.2,  0.1]}
  - {name: "4", anchor: [0.0, 4.0], attachment: [ 0.2,  0.1]}
