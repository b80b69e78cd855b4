# Planar 3DOF arm, notes section 2.9.1, Tablica 1 (standard DH), closed form eq (67).
# The notes give only symbols a_1..a_3; the values are chosen for this catalog
# (a3 < |a1 - a2| + ... so that the dexterous workspace is a proper annulus).
name: planar_3r
convention: dh
description: "Planar 3R (notes 2.9.1, Tablica 1, eq 67). a1 = 0.5, a2 = 0.4, a3 = 0.2 m chosen here."
links:
  - {alpha: 0, a: 0.5, d: 0, theta: 0, sigma: 0}
  - {alpha: 0, a: 0.4, d: 0, theta: 0, sigma: 0}
  - {alpha: 0, a: 0.2, d: 0, theta: 0, sigma: 0}
