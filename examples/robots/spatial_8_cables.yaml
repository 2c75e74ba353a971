# An IPAnema-like spatial robot: a rigid platform moved in 6 DOF by 8 cables from the corners of
# a 4 m x 3 m x 2 m box frame. Each cable goes to the platform corner on the opposite side in y
# (the cables cross in pairs over the platform), which is what makes the set of cable wrenches
# positively span the 6-D wrench space at the frame centre (wrench closure); with every cable
# going straight to the nearest platform corner the structure matrix is singular at the centre.
#
# Platform: a 0.3 m x 0.3 m x 0.2 m box, 8 kg (an aluminium plate with a tool), inertia about its
# centre of mass. Drums: radius 40 mm behind a gearbox; drum_inertia is the rotor and drum inertia
# reflected to the drum axis. Cable tensions 20..400 N (a Dyneema cable of about 2.5 mm with a
# safety factor), motor torque limit 14 N m at the drum, so at rest the torque limit allows
# 350 N and the drum inertia and the torque limits matter in the index.
#
# At the frame centre (0, 0, 1) the guaranteed-acceleration index is feasible along x, y and z
# (see examples/06_spatial_8_cables.py).
format: cdpr-robot/1
units: SI
name: spatial-8-cables
description: IPAnema-like 8-cable spatial robot with crossed cables, 4 m x 3 m x 2 m frame
motion: spatial-rigid
platform:
  mass: 8.0                    # kg
  inertia: [0.12, 0.12, 0.18]  # kg m^2, principal moments Ixx, Iyy, Izz about the CoM
gravity: [0.0, 0.0, -9.81]     # m/s^2
frame: {min: [-2.0, -1.5, 0.0], max: [2.0, 1.5, 2.0]}   # m
defaults:
  drum_radius: 0.04            # m
  drum_inertia: 5.0e-3         # kg m^2 (reflected through the gearbox)
  tension_min: 20.0            # N
  tension_max: 400.0           # N
  torque_max: 14.0             # N m
cables:
  # upper anchors (z = 2 m) to the upper platform corners, crossed in y
  - {name: "1", anchor: [-2.0, -1.5, 2.0], attachment: [-0.15,  0.15,  0.1]}
  - {name: "2", anchor: [ 2.0, -1.5, 2.0], attachment: [ 0.15,  0.15,  0.1]}
  - {name: "3", anchor: [ 2.0,  1.5, 2.0], attachment: [ 0.15, -0.15,  0.1]}
  - {name: "4", anchor: [-2.0,  1.5, 2.0], attachment: [-0.15, -0.15,  0.1]}
  # lower anchors (z = 0 m) to the lower platform corners, crossed in y
  - {name: "5", anchor: [-2.0, -1.5, 0.0], attachment: [-0.15,  0.15, -0.1]}
  - {name: "6", anchor: [ 2.0, -1.5, 0.0], attachment: [ 0.15,  0.15, -0.1]}
  - {name: "7", anchor: [ 2.0,  1.5, 0.0], attachment: [ 0.15, -0.15, -0.1]}
  - {name: "8", anchor: [-2.0,  1.5, 0.0], attachment: [-0.15, -0.15, -0.1]}
