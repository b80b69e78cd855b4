# The notes' parallel-structure (parallelogram) arm, section 2.9.2, Tablica 3, eq (69).
#
# Two branches leave the base: 1' -> 2' -> 3' and 1''. The loop closes where the
# origins of frames 3' and 1'' coincide (the notes' R(o_3' - o_1'') = 0). Link 4
# (the tool, a fixed row alpha 0, a4, d 0, theta 0) sits rigidly on 3'.
# Active joints: theta_1' and theta_1''; theta_2', theta_3' are passive (solved
# from the loop), so q = (q_1', q_1'') in row order.
#
# Dimensions (the notes give only symbols; values chosen here, a parallelogram):
#   a1' = a3' = 0.2 m  (the short crank driven at the base, and its parallel
#                       partner at the elbow)
#   a2' = a1'' = 0.5 m (the long rod parallel to the upper arm 1'')
#   a4 = 0.6 m         (the forearm beyond the elbow, to the tool)
#
# Reference configuration (q = 0 with the constant theta offsets below): upper
# arm 1'' vertical (theta_1'' = pi/2), crank 1' pointing back (theta_1' = pi), so
# the forearm 3'-4 is horizontal pointing forward and the tool is at
# (a4, a1'') = (0.6, 0.5) m. The passive offsets are the notes' solution there,
# theta_2' = theta_1'' - theta_1' = -pi/2 and theta_3' = pi - theta_2' = 3pi/2
# (written -pi/2, the same angle), so the reference is an exact closed assembly
# with q_2' = q_3' = 0 and the parallelogram solution reads q_2' = q_1'' - q_1',
# q_3' = q_1' - q_1''.
#
# The parallelogram degenerates (crank collinear with the upper arm:
# theta_1'' - theta_1' = 0 or pi, where the two assembly branches meet) at
# q_1'' - q_1' = +-pi/2. The limits keep |q_1'' - q_1'| <= 5pi/12, at least 15 deg
# away from it: q_1'' in [-pi/4, pi/4] (upper arm 45..135 deg),
# q_1' in [-pi/6, pi/6] (forearm -30..30 deg).
name: parallelogram
convention: dh
description: >-
  Parallelogram arm (notes 2.9.2, Tablica 3, eq 69): branches 1'-2'-3' and 1'', loop
  o_3' = o_1'', tool link 4 on 3'. a1' = a3' = 0.2 m, a2' = a1'' = 0.5 m, a4 = 0.6 m
  chosen here; reference q = 0: upper arm vertical, forearm horizontal.
links:
  - {name: "1'", alpha: 0, a: 0.2, d: 0, theta: pi, joint: revolute, limits: [-pi/6, pi/6]}
  - {name: "2'", alpha: 0, a: 0.5, d: 0, theta: -pi/2, joint: revolute, passive: true,
     limits: [-pi/2, pi/2]}
  - {name: "3'", alpha: 0, a: 0.2, d: 0, theta: -pi/2, joint: revolute, passive: true,
     limits: [-pi/2, pi/2]}
  - {name: "1''", parent: base, alpha: 0, a: 0.5, d: 0, theta: pi/2, joint: revolute,
     limits: [-pi/4, pi/4]}
  - {name: "4", parent: "3'", alpha: 0, a: 0.6, d: 0, theta: 0, joint: fixed}
loops:
  - {frames: ["3'", "1''"]}
