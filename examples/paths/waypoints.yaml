# A pick-and-place round through four via points inside the thesis robot's 5 m x 5 m frame.
# The corners are rounded by arcs of 0.5 m tangent to both legs, so the motion need not stop
# at the via points (only at the two ends); without blend_radius it would stop at each corner.
format: cdpr-path/1
name: waypoints
description: blended polyline through four via points
type: polyline
points:                     # m
  - [1.0, 1.0]
  - [4.0, 1.5]
  - [3.5, 4.0]
  - [1.5, 3.5]
  - [1.5, 2.0]
blend_radius: 0.5           # m, one radius for every corner
