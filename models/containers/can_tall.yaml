# 500 ml tall can (like the papers' B56): oval opening 21 mm off the axis along +y.
name: can_tall
role: source
description: opened 500 ml tall can, 66 mm x 168 mm, oval opening 21 mm off-axis along +y
empty_mass: 0.017
initial_pouring_angle_deg: 60
graspable:
  p1: [0, 0, 0.030]
  p2: [0, 0, 0.130]
  width: 0.066
mouth:
  ellipse: {center: [0, 0.021, 0.166], radius_x: 0.0085, radius_y: 0.0065, segments: 12}
collision:
  - {name: body, cylinder: {radius: 0.033, length: 0.158}, position: [0, 0, 0.079]}
  - {name: top, cylinder: {radius: 0.0285, length: 0.010}, position: [0, 0, 0.163]}
inner:
  radius: 0.032
  height: 0.166
  mouth_opening: 0.015       # hydraulic diameter 4A/P of the oval
