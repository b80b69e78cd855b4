# Anthropomorphic (elbow) 3R arm, notes section 2.9.4, Tablica 5, eqs (71)-(73).
# a2, a3 are chosen for this catalog; full joint range.
name: anthropomorphic_3r
convention: dh
description: "Anthropomorphic 3R (notes 2.9.4, Tablica 5, eq 73). a2 = 0.4, a3 = 0.35 m chosen here."
links:
  - {alpha: pi/2, a: 0, d: 0, theta: 0, sigma: 0}
  - {alpha: 0, a: 0.4, d: 0, theta: 0, sigma: 0}
  - {alpha: 0, a: 0.35, d: 0, theta: 0, sigma: 0}
