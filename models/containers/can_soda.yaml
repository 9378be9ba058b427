# 330 ml soda can (like the papers' B54): the opening sits near the rim, 19 mm off the axis
# along +x, so the can must be turned (re-grasped) when the hole faces away from the receiver.
name: can_soda
role: source
description: opened 330 ml soda can, 66 mm x 115 mm, tab opening 19 mm off-axis along +x
empty_mass: 0.015
initial_pouring_angle_deg: 60
graspable:
  p1: [0, 0, 0.020]
  p2: [0, 0, 0.090]
  width: 0.066
mouth:
  # rounded trapezoid, radially 11.5-25.5 mm from the axis, 11-18 mm wide, on the recessed lid
  points: [[0.0115, -0.0025, 0.113], [0.0122, -0.0049, 0.113], [0.0144, -0.0062, 0.113],
           [0.0226, -0.0083, 0.113], [0.0248, -0.0081, 0.113], [0.0255, -0.006, 0.113],
           [0.0255, 0.006, 0.113], [0.0248, 0.0081, 0.113], [0.0226, 0.0083, 0.113],
           [0.0144, 0.0062, 0.113], [0.0122, 0.0049, 0.113], [0.0115, 0.0025, 0.113]]
collision:
  - {name: body, cylinder: {radius: 0.033, length: 0.105}, position: [0, 0, 0.0525]}
  - {name: top, cylinder: {radius: 0.0285, length: 0.010}, position: [0, 0, 0.110]}
inner:
  radius: 0.032
  height: 0.113
  mouth_opening: 0.015       # hydraulic diameter 4A/P of the opening
