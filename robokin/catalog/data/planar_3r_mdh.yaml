# The planar 3DOF arm in the notes' ZDH (modified DH) notation, section 2.9.1,
# Tablica 2, closed form eq (68). Row i carries alpha_{i-1}, a_{i-1}.
# Frame 3 sits at joint 3's axis, so the last link length a3 is the tool offset:
# tool0 then coincides with planar_3r's tool0.
name: planar_3r_mdh
convention: mdh
description: "Planar 3R in ZDH (notes 2.9.1, Tablica 2, eq 68); same dimensions as planar_3r."
links:
  - {alpha: 0, a: 0, d: 0, theta: 0, sigma: 0}
  - {alpha: 0, a: 0.5, d: 0, theta: 0, sigma: 0}
  - {alpha: 0, a: 0.4, d: 0, theta: 0, sigma: 0}
tool: {xyz: [0.2, 0, 0], rpy: [0, 0, 0]}
