# A planar four-bar linkage (not a parallelogram), a closed chain for the tests.
#
# Ground O2 -> O4 = 0.6 m (a fixed row), crank 0.2 m (active, full rotation),
# coupler 0.7 m and rocker 0.5 m (both passive). Grashof: 0.2 + 0.7 <= 0.6 + 0.5
# and the shortest link is the crank, so it is a crank-rocker: the crank turns
# fully and the two assembly branches (coupler tip above or below the line
# from the crank tip to O4) never meet.
# The loop closes where the tips of the coupler and of the rocker coincide.
# Reference (q = 0): crank along x, coupler tip at (0.7, sqrt(0.24)) on the
# upper branch; the theta offsets are that assembly rounded to 4 decimals
# (0.77519 and 1.36944 rad), so the solver must first close the reference.
name: fourbar
convention: dh
links:
  - {name: crank, alpha: 0, a: 0.2, d: 0, theta: 0, limits: [-pi, pi]}
  - {name: coupler, alpha: 0, a: 0.7, d: 0, theta: 0.7752, passive: true}
  - {name: ground, parent: base, alpha: 0, a: 0.6, d: 0, theta: 0, joint: fixed}
  - {name: rocker, parent: ground, alpha: 0, a: 0.5, d: 0, theta: 1.3694, passive: true}
loops:
  - {frames: [coupler, rocker]}
