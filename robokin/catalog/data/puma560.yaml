# Unimation PUMA 560, standard DH.
#
# Source of every number: P. Corke's Robotics Toolbox (roboticstoolbox-python,
# models/DH/Puma560.py; the same table as RTB for MATLAB mdl_puma560), which
# follows P. Corke and B. Armstrong-Helouvry, "A search for consensus among
# model parameters reported for the PUMA 560 robot", ICRA 1994, with Paul's
# sign of the twists (alpha) and d3 = 0.15005 m (close to Lee's and Tarn's data):
#   link 1: d 0,       a 0,      alpha  pi/2
#   link 2: d 0,       a 0.4318, alpha  0
#   link 3: d 0.15005, a 0.0203, alpha -pi/2
#   link 4: d 0.4318,  a 0,      alpha  pi/2
#   link 5: d 0,       a 0,      alpha -pi/2
#   link 6: d 0,       a 0,      alpha  0
# all theta offsets 0 (the toolbox's qz = 0 is the "L-shaped" pose).
# Joint limits (the toolbox's qlim, after Wang & Chen, IEEE T-RA 7(4), 1991), deg:
#   [-160, 160], [-45, 225], [-225, 45], [-110, 170], [-100, 100], [-266, 266].
# Base: the toolbox's "0.672 m from mounting surface to shoulder axis" is put
# in the base pose, so base_link is the mounting surface and frame 0 sits on
# the shoulder axis (the classic table keeps d1 = 0). Tool: none (tool0 = frame 6,
# the wrist centre, as in the toolbox).
# No PUMA URDF ships with example-robot-data, so the check of this table is
# against the toolbox's published pose at qz (tests/catalog/test_industrial.py).
name: puma560
convention: dh
description: "Unimation PUMA 560, standard DH from Corke's Robotics Toolbox (Corke & Armstrong-Helouvry 1994, Paul's twists); base 0.672 m below the shoulder axis."
links:
  - {alpha: pi/2, a: 0, d: 0, theta: 0, limits: [-160*pi/180, 160*pi/180]}
  - {alpha: 0, a: 0.4318, d: 0, theta: 0, limits: [-45*pi/180, 225*pi/180]}
  - {alpha: -pi/2, a: 0.0203, d: 0.15005, theta: 0, limits: [-225*pi/180, 45*pi/180]}
  - {alpha: pi/2, a: 0, d: 0.4318, theta: 0, limits: [-110*pi/180, 170*pi/180]}
  - {alpha: -pi/2, a: 0, d: 0, theta: 0, limits: [-100*pi/180, 100*pi/180]}
  - {alpha: 0, a: 0, d: 0, theta: 0, limits: [-266*pi/180, 266*pi/180]}
base: {xyz: [0, 0, 0.672], rpy: [0, 0, 0]}
tool: {xyz: [0, 0, 0], rpy: [0, 0, 0]}
