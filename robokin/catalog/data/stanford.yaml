# Stanford arm, notes section 2.9.6, Tablica 7, closed form eqs (78)-(79).
# d2 = 0.154 m and d6 = 0.263 m as in Corke's Robotics Toolbox model of the
# Stanford arm (after Paul, 1981); the stroke of the prismatic joint 3 is chosen here.
name: stanford
convention: dh
description: "Stanford arm (notes 2.9.6, Tablica 7, eq 79). d2 = 0.154, d6 = 0.263 m (Corke/Paul); d3 in [0.3, 1.0] m."
links:
  - {alpha: -pi/2, a: 0, d: 0, theta: 0, sigma: 0}
  - {alpha: pi/2, a: 0, d: 0.154, theta: 0, sigma: 0}
  - {alpha: 0, a: 0, d: 0, theta: 0, sigma: 1, limits: [0.3, 1.0]}
  - {alpha: -pi/2, a: 0, d: 0, theta: 0, sigma: 0}
  - {alpha: pi/2, a: 0, d: 0, theta: 0, sigma: 0}
  - {alpha: 0, a: 0, d: 0.263, theta: 0, sigma: 0}
