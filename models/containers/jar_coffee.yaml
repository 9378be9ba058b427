# Glass instant-coffee jar, lid off: a wide 54 mm mouth; the tapping source for powders.
name: jar_coffee
role: source
description: glass coffee jar without its lid, 72 mm x 120 mm, 54 mm mouth
empty_mass: 0.26
initial_pouring_angle_deg: 50
graspable:
  p1: [0, 0, 0.020]
  p2: [0, 0, 0.095]
  width: 0.072
mouth:
  circle: {center: [0, 0, 0.120], radius: 0.027, segments: 16}
collision:
  - {name: body, cylinder: {radius: 0.036, length: 0.108}, position: [0, 0, 0.054]}
  - {name: neck, cylinder: {radius: 0.030, length: 0.012}, position: [0, 0, 0.114]}
inner:
  radius: 0.0335
  height: 0.115
  mouth_opening: 0.054
