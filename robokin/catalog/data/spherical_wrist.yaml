# Spherical wrist 3R, notes section 2.9.5, Tablica 6, eqs (74)-(77).
# The notes number its rows 4, 5, 6 (it sits on an arm's frame 3); standing alone,
# its rows are 1, 2, 3 here, so link_3 is the notes' frame 6. d6 chosen here.
name: spherical_wrist
convention: dh
description: "Spherical wrist (notes 2.9.5, Tablica 6, eq 77). d6 = 0.1 m chosen here."
links:
  - {alpha: -pi/2, a: 0, d: 0, theta: 0, sigma: 0}
  - {alpha: pi/2, a: 0, d: 0, theta: 0, sigma: 0}
  - {alpha: 0, a: 0, d: 0.1, theta: 0, sigma: 0}
