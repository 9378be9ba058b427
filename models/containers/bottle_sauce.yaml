# Squeeze bottle with a thin conical nozzle (the papers' spreading source): held upside down.
name: bottle_sauce
role: source
description: plastic squeeze bottle with a 6 mm nozzle for spreading sauce, 56 mm x 175 mm
empty_mass: 0.045
initial_pouring_angle_deg: 90
graspable:
  p1: [0, 0, 0.030]
  p2: [0, 0, 0.120]
  width: 0.056
mouth:
  circle: {center: [0, 0, 0.175], radius: 0.003, segments: 8}
collision:
  - {name: body, cylinder: {radius: 0.028, length: 0.140}, position: [0, 0, 0.070]}
  - {name: cap, cylinder: {radius: 0.018, length: 0.015}, position: [0, 0, 0.1475]}
  - {name: nozzle, cylinder: {radius: 0.006, length: 0.020}, position: [0, 0, 0.165]}
inner:
  radius: 0.026
  height: 0.170
  mouth_opening: 0.006
