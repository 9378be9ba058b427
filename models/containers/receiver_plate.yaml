# Flat dinner plate: a receiver for spreading (sauce on a round surface, like a pizza base).
name: receiver_plate
role: receiver
description: flat dinner plate for spreading, 260 mm diameter, 22 mm tall
empty_mass: 0.55
mouth:
  circle: {center: [0, 0, 0.022], radius: 0.110, segments: 32}
collision:
  - {name: plate, cylinder: {radius: 0.130, length: 0.022}, position: [0, 0, 0.011]}
inner:
  radius: 0.110
  height: 0.015
  mouth_opening: 0.220
