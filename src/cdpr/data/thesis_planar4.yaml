# The case study of chapter 4 of the thesis (Bianconi, Padova 2016): a planar robot with a point
# platform, 2 degrees of freedom, 4 cables from the corners of a 5 m x 5 m frame, no gravity, no
# friction, massless rigid cables, identical drums.
#
# Platform mass: the thesis does not state it. Sec. 4.5 says that its 1.54 s rest-to-rest
# 5th-order law from (1.5, 4) to (4, 1) m asks "practically the maximum performance" of the robot.
# With the parameters below, the shortest duration of that law which the index guarantees is
# 1.2017 s * sqrt(m / 0.05 kg) (the binding limit is a_max near the start, set by the tension
# limits, so it scales as 1/m). It equals 1.54 s at m = 0.0821 kg; we take m = 0.08 kg, the
# round value just below, for which `cdpr check` gives a shortest guaranteed duration of
# 1.520 s: the 1.54 s law then needs 97.4 % of the guaranteed acceleration at its tightest point.
format: cdpr-robot/1
units: SI
name: thesis-planar-4
description: Thesis ch. 4 case study, planar point platform, 4 cables, 5 m x 5 m frame
motion: planar-point
platform:
  mass: 0.08          # kg (derived, see above)
defaults:
  drum_radius: 0.1    # m
  drum_inertia: 5.0e-4  # kg m^2
  tension_min: 0.1    # N
  tension_max: 0.5    # N
  torque_max: 0.3     # N m
cables:
  - {name: "1", anchor: [0.0, 0.0]}
  - {name: "2", anchor: [5.0, 0.0]}
  - {name: "3", anchor: [5.0, 5.0]}
  - {name: "4", anchor: [0.0, 5.0]}
