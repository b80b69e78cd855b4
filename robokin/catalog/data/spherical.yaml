# Spherical (RRP) arm, notes section 2.9.3, Tablica 4, closed form eq (70).
# d2 and the stroke of the prismatic joint 3 are chosen for this catalog.
name: spherical
convention: dh
description: "Spherical RRP arm (notes 2.9.3, Tablica 4, eq 70). d2 = 0.2 m, d3 in [0.3, 0.8] m chosen here."
links:
  - {alpha: -pi/2, a: 0, d: 0, theta: 0, sigma: 0}
  - {alpha: pi/2, a: 0, d: 0.2, theta: 0, sigma: 0}
  - {alpha: 0, a: 0, d: 0, theta: 0, sigma: 1, limits: [0.3, 0.8]}
