# Tall 1 l PET bottle: 0.25 m, taller than every receiver, so the mouth has to be lowered
# while pouring (seed 001 Setup 2).
name: bottle_tall
role: source
description: tall 1 l PET bottle, 72 mm x 250 mm, 22 mm mouth, taller than the receivers
empty_mass: 0.040
initial_pouring_angle_deg: 60
graspable:
  p1: [0, 0, 0.040]
  p2: [0, 0, 0.160]
  width: 0.072
mouth:
  circle: {center: [0, 0, 0.250], radius: 0.011, segments: 12}
collision:
  - {name: body, cylinder: {radius: 0.036, length: 0.180}, position: [0, 0, 0.090]}
  - {name: shoulder, cylinder: {radius: 0.027, length: 0.045}, position: [0, 0, 0.2025]}
  - {name: neck, cylinder: {radius: 0.014, length: 0.025}, position: [0, 0, 0.2375]}
inner:
  radius: 0.0345
  height: 0.248
  mouth_opening: 0.022
