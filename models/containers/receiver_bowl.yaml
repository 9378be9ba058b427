# Ceramic cereal bowl: an 80 mm foot under a 150 mm rim.
name: receiver_bowl
role: receiver
description: ceramic cereal bowl, 150 mm rim, 65 mm tall
empty_mass: 0.35
mouth:
  circle: {center: [0, 0, 0.065], radius: 0.072, segments: 24}
collision:
  - {name: foot, cylinder: {radius: 0.045, length: 0.020}, position: [0, 0, 0.010]}
  - {name: body, cylinder: {radius: 0.075, length: 0.045}, position: [0, 0, 0.0425]}
inner:
  radius: 0.060              # equivalent radius of the rounded inside
  height: 0.060
  mouth_opening: 0.144
