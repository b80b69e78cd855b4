# Planar 2R arm, the notes' workspace example (section 2.10.1, Rys. 36-37).
# The notes give only symbols a_1, a_2; the values are chosen for this catalog.
name: planar_2r
convention: dh
description: "Planar 2R (notes 2.10.1). a1 = 0.5 m, a2 = 0.3 m chosen here; full joint range."
links:
  - {alpha: 0, a: 0.5, d: 0, theta: 0, joint: revolute}
  - {alpha: 0, a: 0.3, d: 0, theta: 0, joint: revolute}
