# Franka Emika Panda, modified (Craig) DH: row i carries alpha_{i-1}, a_{i-1}.
#
# Source of every number: Franka Control Interface documentation, "Robot and
# interface specifications" > "Denavit-Hartenberg parameters" (frankaemika.github.io
# docs/control_parameters.html), which uses Craig's convention:
#   Joint 1: a 0,       d 0.333, alpha 0
#   Joint 2: a 0,       d 0,     alpha -pi/2
#   Joint 3: a 0,       d 0.316, alpha  pi/2
#   Joint 4: a 0.0825,  d 0,     alpha  pi/2
#   Joint 5: a -0.0825, d 0.384, alpha -pi/2
#   Joint 6: a 0,       d 0,     alpha  pi/2
#   Joint 7: a 0.088,   d 0,     alpha  pi/2
#   Flange:  a 0,       d 0.107, alpha 0, theta 0 (a fixed row here)
# all theta offsets 0 (theta_i = q_i).
# Joint limits: same page, "Limits in the Cartesian space / joint space" table,
# q_max = [2.8973, 1.7628, 2.8973, -0.0698, 2.8973, 3.7525, 2.8973] rad,
# q_min = [-2.8973, -1.7628, -2.8973, -3.0718, -2.8973, -0.0175, -2.8973] rad.
#
# Base and tool frames (example-robot-data 6.0.0 panda_description/urdf/panda.urdf,
# checked to 1e-9 by tests/catalog/test_industrial.py): DH frame 0 is panda_link0
# (the URDF root), frames 1..7 are panda_link1..7 (each URDF joint origin is the
# row's Rx(alpha) Tx(a) Tz(d)), and the flange row's frame 8 is panda_link8. So
# base and tool are the identity, and q(DH) = q(URDF) for joints 1..7 (the
# URDF's two finger joints are not part of this table).
name: panda
convention: mdh
description: "Franka Emika Panda, modified DH from Franka's published table (flange d = 0.107 m as a fixed row); link_8 = panda_link8 of example-robot-data panda.urdf."
links:
  - {alpha: 0, a: 0, d: 0.333, theta: 0, limits: [-2.8973, 2.8973]}
  - {alpha: -pi/2, a: 0, d: 0, theta: 0, limits: [-1.7628, 1.7628]}
  - {alpha: pi/2, a: 0, d: 0.316, theta: 0, limits: [-2.8973, 2.8973]}
  - {alpha: pi/2, a: 0.0825, d: 0, theta: 0, limits: [-3.0718, -0.0698]}
  - {alpha: -pi/2, a: -0.0825, d: 0.384, theta: 0, limits: [-2.8973, 2.8973]}
  - {alpha: pi/2, a: 0, d: 0, theta: 0, limits: [-0.0175, 3.7525]}
  - {alpha: pi/2, a: 0.088, d: 0, theta: 0, limits: [-2.8973, 2.8973]}
  - {alpha: 0, a: 0, d: 0.107, theta: 0, joint: fixed}                  # flange
base: {xyz: [0, 0, 0], rpy: [0, 0, 0]}
tool: {xyz: [0, 0, 0], rpy: [0, 0, 0]}
