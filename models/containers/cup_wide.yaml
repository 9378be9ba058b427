# Wide plastic drinking cup (like the papers' B1): the easy case for every material.
name: cup_wide
role: source
description: wide plastic drinking cup, 75 mm x 100 mm, the easy case
empty_mass: 0.12
initial_pouring_angle_deg: 45
graspable:
  p1: [0, 0, 0.02]
  p2: [0, 0, 0.09]
  width: 0.075
mouth:
  circle: {center: [0, 0, 0.10], radius: 0.036, segments: 16}
collision:
  - {name: body, cylinder: {radius: 0.0375, length: 0.10}, position: [0, 0, 0.05]}
inner:
  radius: 0.034
  height: 0.095
  mouth_opening: 0.072
