# Like the papers' B4: a plastic bottle whose lid has a small slot (18 mm x 10 mm), built to
# make peas jam; easier than B3 (vertical shaking clears it).
name: bottle_jam_b4
role: source
description: plastic bottle with an 18 x 10 mm slot in the lid, jams peas (B4-like)
empty_mass: 0.045
initial_pouring_angle_deg: 75
graspable:
  p1: [0, 0, 0.030]
  p2: [0, 0, 0.110]
  width: 0.065
mouth:
  ellipse: {center: [0, 0, 0.150], radius_x: 0.009, radius_y: 0.005, segments: 12}
collision:
  - {name: body, cylinder: {radius: 0.0325, length: 0.135}, position: [0, 0, 0.0675]}
  - {name: lid, cylinder: {radius: 0.029, length: 0.015}, position: [0, 0, 0.1425]}
inner:
  radius: 0.0305
  height: 0.145
  mouth_opening: 0.012       # hydraulic diameter 4A/P of the slot (its narrow width is 0.010)
