# Steel food can (like the papers' B58) opened with a church-key punch: a small triangular
# hole 23.5 mm off the axis at 225 deg (towards -x, -y).
name: can_punched
role: source
description: steel can, 75 mm x 80 mm, triangular punched hole 23.5 mm off-axis at 225 deg
empty_mass: 0.055
initial_pouring_angle_deg: 70
graspable:
  p1: [0, 0, 0.015]
  p2: [0, 0, 0.065]
  width: 0.075
mouth:
  points: [[-0.0191, -0.0085, 0.080], [-0.0223, -0.0223, 0.080], [-0.0085, -0.0191, 0.080]]
collision:
  - {name: body, cylinder: {radius: 0.0375, length: 0.080}, position: [0, 0, 0.040]}
inner:
  radius: 0.0365
  height: 0.078
  mouth_opening: 0.0083      # hydraulic diameter 4A/P of the triangle (15 mm base, 12 mm tall)
