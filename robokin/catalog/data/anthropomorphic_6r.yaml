# Anthropomorphic arm with a spherical wrist (6R), notes section 2.9.7, Tablica 8,
# eqs (80)-(83). a2, d4, d6 are chosen for this catalog.
name: anthropomorphic_6r
convention: dh
description: "Anthropomorphic 6R with spherical wrist (notes 2.9.7, Tablica 8, eq 83). a2 = 0.4, d4 = 0.4, d6 = 0.1 m chosen here."
links:
  - {alpha: pi/2, a: 0, d: 0, theta: 0, sigma: 0}
  - {alpha: 0, a: 0.4, d: 0, theta: 0, sigma: 0}
  - {alpha: pi/2, a: 0, d: 0, theta: 0, sigma: 0}
  - {alpha: -pi/2, a: 0, d: 0.4, theta: 0, sigma: 0}
  - {alpha: pi/2, a: 0, d: 0, theta: 0, sigma: 0}
  - {alpha: 0, a: 0, d: 0.1, theta: 0, sigma: 0}
