# 0.5 l PET water bottle, cap removed: 21 mm mouth on a narrow neck.
name: bottle_water
role: source
description: 0.5 l PET water bottle, 65 mm x 205 mm, 21 mm mouth
empty_mass: 0.020
initial_pouring_angle_deg: 60
graspable:
  p1: [0, 0, 0.030]
  p2: [0, 0, 0.130]
  width: 0.065
mouth:
  circle: {center: [0, 0, 0.205], radius: 0.0105, segments: 12}
collision:
  - {name: body, cylinder: {radius: 0.0325, length: 0.150}, position: [0, 0, 0.075]}
  - {name: shoulder, cylinder: {radius: 0.024, length: 0.035}, position: [0, 0, 0.1675]}
  - {name: neck, cylinder: {radius: 0.0135, length: 0.020}, position: [0, 0, 0.195]}
inner:
  radius: 0.031
  height: 0.203
  mouth_opening: 0.021
