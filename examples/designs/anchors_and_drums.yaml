# A design study on the embedded thesis robot: move the two upper anchors within +-0.5 m and
# choose the drum radius, for the largest acceleration guaranteed from rest, in every one of 8
# directions of the plane, over a 3 x 3 grid of the central task region.
#   cdpr design examples/designs/anchors_and_drums.yaml --log designs.jsonl --workers 2
format: cdpr-design/1
vary:
  defaults.drum_radius: {min: 0.05, max: 0.15}     # m
  cables.3.anchor: {min: [4.5, 4.5], max: [5.5, 5.5]}   # m
  cables.4.anchor: {min: [-0.5, 4.5], max: [0.5, 5.5]}  # m
objective:
  kind: max-accel
  region: {min: [1.5, 1.5], max: [3.5, 3.5], points: 3}   # m
  directions: 8
optimizer: {maxiter: 8, popsize: 4, seed: 1, tol: 0.001}
