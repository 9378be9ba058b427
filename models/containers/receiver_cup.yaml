# Drinking glass to pour into.
name: receiver_cup
role: receiver
description: drinking glass, 80 mm x 100 mm
empty_mass: 0.20
mouth:
  circle: {center: [0, 0, 0.100], radius: 0.038, segments: 16}
collision:
  - {name: body, cylinder: {radius: 0.040, length: 0.100}, position: [0, 0, 0.050]}
inner:
  radius: 0.037
  height: 0.094
  mouth_opening: 0.076
