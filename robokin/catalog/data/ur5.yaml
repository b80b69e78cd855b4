# Universal Robots UR5 (CB-series), standard DH.
#
# Source of every number: Universal Robots, "DH parameters for calculations of
# kinematics and dynamics" (universal-robots.com support article, UR5 column):
#   d1 = 0.089159, a2 = -0.425, a3 = -0.39225, d4 = 0.10915, d5 = 0.09465,
#   d6 = 0.0823 m; alpha = [pi/2, 0, 0, pi/2, -pi/2, 0]; all theta offsets 0.
# Joint limits: UR5 technical specifications, "working range +-360 deg" on every
# joint. (The ur5_robot.urdf of example-robot-data limits the elbow to +-pi;
# ur5_joint_limited_robot.urdf to +-pi on every joint.)
#
# Base and tool frames, found by analysis of example-robot-data 6.0.0
# ur_description/urdf/ur5_robot.urdf and checked numerically to 1e-9 by
# tests/catalog/test_industrial.py:
# - the URDF's base_link has no rotation to shoulder_pan_joint, and at q = 0 the
#   arm lies along +x of base_link, while the DH table (a2 < 0) lays it along
#   -x0. So DH frame 0 = base_link rotated by pi about z: base rpy [0, 0, pi].
#   That is exactly the URDF's "base" link (base_link-base_fixed_joint, rpy
#   0 0 -pi), the frame the UR controller reports poses in.
# - the URDF's tool0 (wrist_3_link + Ty(0.0823) Rx(-pi/2)) coincides with DH
#   frame 6: tool is the identity.
# - joint zero and sign agree: q(DH) = q(URDF) joint by joint, no theta offsets.
name: ur5
convention: dh
description: "Universal Robots UR5, standard DH from Universal Robots' published table; base/tool match example-robot-data ur5_robot.urdf (base_link, tool0)."
links:
  - {alpha: pi/2, a: 0, d: 0.089159, theta: 0, limits: [-2*pi, 2*pi]}   # shoulder pan
  - {alpha: 0, a: -0.425, d: 0, theta: 0, limits: [-2*pi, 2*pi]}        # shoulder lift
  - {alpha: 0, a: -0.39225, d: 0, theta: 0, limits: [-2*pi, 2*pi]}      # elbow
  - {alpha: pi/2, a: 0, d: 0.10915, theta: 0, limits: [-2*pi, 2*pi]}    # wrist 1
  - {alpha: -pi/2, a: 0, d: 0.09465, theta: 0, limits: [-2*pi, 2*pi]}   # wrist 2
  - {alpha: 0, a: 0, d: 0.0823, theta: 0, limits: [-2*pi, 2*pi]}        # wrist 3 (flange)
base: {xyz: [0, 0, 0], rpy: [0, 0, pi]}
tool: {xyz: [0, 0, 0], rpy: [0, 0, 0]}
