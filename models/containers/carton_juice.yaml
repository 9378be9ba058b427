# Square 0.55 l juice carton with a screw spout near one corner (off-centre by 20 mm).
# Box-shaped: the graspable width is the flat-to-flat side.
name: carton_juice
role: source
description: square 0.55 l juice carton, 55 x 55 x 190 mm, 21 mm spout near the +x+y corner
empty_mass: 0.030
initial_pouring_angle_deg: 55
graspable:
  p1: [0, 0, 0.040]
  p2: [0, 0, 0.150]
  width: 0.055
mouth:
  circle: {center: [0.014, 0.014, 0.202], radius: 0.0105, segments: 12}
collision:
  - {name: body, box: {size: [0.055, 0.055, 0.190]}, position: [0, 0, 0.095]}
  - {name: spout, cylinder: {radius: 0.014, length: 0.012}, position: [0.014, 0.014, 0.196]}
inner:
  footprint: [[-0.0265, -0.0265], [0.0265, -0.0265], [0.0265, 0.0265], [-0.0265, 0.0265]]
  height: 0.200
  mouth_opening: 0.021
