# Like the papers' B3: a plastic bottle whose lid has a small round hole, built to make peas
# jam; the hardest jam case (tipping alone stalls, shaking at an angle is needed).
name: bottle_jam_b3
role: source
description: plastic bottle with a 10 mm hole in the lid, jams peas (B3-like, the hard case)
empty_mass: 0.050
initial_pouring_angle_deg: 75
graspable:
  p1: [0, 0, 0.030]
  p2: [0, 0, 0.120]
  width: 0.070
mouth:
  circle: {center: [0, 0, 0.160], radius: 0.005, segments: 12}
collision:
  - {name: body, cylinder: {radius: 0.035, length: 0.145}, position: [0, 0, 0.0725]}
  - {name: lid, cylinder: {radius: 0.030, length: 0.015}, position: [0, 0, 0.1525]}
inner:
  radius: 0.033
  height: 0.155
  mouth_opening: 0.010
