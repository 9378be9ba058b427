# Tapered 240 ml paper cup: 56 mm at the bottom, 80 mm at the rim, 94 mm tall.
name: cup_paper
role: source
description: tapered 240 ml paper cup, 56-80 mm diameter, 94 mm tall, very light
empty_mass: 0.010
initial_pouring_angle_deg: 45
graspable:
  p1: [0, 0, 0.030]
  p2: [0, 0, 0.060]
  width: 0.070
mouth:
  circle: {center: [0, 0, 0.094], radius: 0.039, segments: 16}
collision:
  - {name: lower, cylinder: {radius: 0.032, length: 0.047}, position: [0, 0, 0.0235]}
  - {name: upper, cylinder: {radius: 0.040, length: 0.047}, position: [0, 0, 0.0705]}
inner:
  radius: 0.033              # mean of the tapered wall
  height: 0.092
  mouth_opening: 0.078
