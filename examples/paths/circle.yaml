# A full circle of radius 1.5 m around the centre (2.5, 2.5) of the thesis robot's 5 m x 5 m
# frame, counter-clockwise from the point (4, 2.5). The path does not depend on a robot; any
# planar robot whose frame contains it can follow it (`cdpr check --path` refuses one that
# would leave the frame). At a path speed v the platform needs the centripetal acceleration
# v^2 / 1.5 m towards the centre.
format: cdpr-path/1
name: circle
description: circle of radius 1.5 m around the frame centre
type: arc
center: [2.5, 2.5]          # m
radius: 1.5                 # m
start_angle: 0.0            # rad
end_angle: 6.283185307179586  # rad (2 pi): counter-clockwise, once round
