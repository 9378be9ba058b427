# Small glass (like the papers' B41): holds about 70 ml, so pour small targets from it.
name: cup_small
role: source
description: small thick-walled glass, 48 mm x 55 mm, about 70 ml
empty_mass: 0.080
initial_pouring_angle_deg: 45
graspable:
  p1: [0, 0, 0.012]
  p2: [0, 0, 0.045]
  width: 0.048
mouth:
  circle: {center: [0, 0, 0.055], radius: 0.022, segments: 16}
collision:
  - {name: body, cylinder: {radius: 0.024, length: 0.055}, position: [0, 0, 0.0275]}
inner:
  radius: 0.021
  height: 0.050
  mouth_opening: 0.044
