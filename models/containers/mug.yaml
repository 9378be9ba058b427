# Ceramic coffee mug with a handle on the -x side; the fingers close on the body.
name: mug
role: source
description: ceramic coffee mug with a handle, 78 mm x 95 mm
empty_mass: 0.32
initial_pouring_angle_deg: 45
graspable:
  p1: [0, 0, 0.020]
  p2: [0, 0, 0.085]
  width: 0.078
mouth:
  circle: {center: [0, 0, 0.095], radius: 0.0355, segments: 16}
collision:
  - {name: body, cylinder: {radius: 0.039, length: 0.095}, position: [0, 0, 0.0475]}
  - {name: handle, box: {size: [0.022, 0.012, 0.065]}, position: [-0.049, 0, 0.050]}
inner:
  radius: 0.0345
  height: 0.088
  mouth_opening: 0.071
