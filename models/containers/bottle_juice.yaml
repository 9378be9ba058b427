# 0.3 l glass juice bottle with a wide 36 mm mouth.
name: bottle_juice
role: source
description: 0.3 l glass juice bottle, 60 mm x 180 mm, wide 36 mm mouth
empty_mass: 0.22
initial_pouring_angle_deg: 55
graspable:
  p1: [0, 0, 0.025]
  p2: [0, 0, 0.115]
  width: 0.060
mouth:
  circle: {center: [0, 0, 0.180], radius: 0.018, segments: 16}
collision:
  - {name: body, cylinder: {radius: 0.030, length: 0.130}, position: [0, 0, 0.065]}
  - {name: shoulder, cylinder: {radius: 0.026, length: 0.030}, position: [0, 0, 0.145]}
  - {name: neck, cylinder: {radius: 0.021, length: 0.020}, position: [0, 0, 0.170]}
inner:
  radius: 0.0275
  height: 0.175
  mouth_opening: 0.036
