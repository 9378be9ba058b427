# 0.5 l plastic measuring jug: spout on +x, handle on -x; the fingers close on the body.
name: jug_measuring
role: source
description: 0.5 l plastic measuring jug with a spout on +x and a handle on -x, 78 mm x 130 mm
empty_mass: 0.11
initial_pouring_angle_deg: 40
graspable:
  p1: [0, 0, 0.030]
  p2: [0, 0, 0.110]
  width: 0.078
mouth:
  # rim circle of 37 mm radius that swells into a spout reaching 50 mm along +x
  points: [[0.05, 0, 0.13], [0.0443, 0.0144, 0.13], [0.0329, 0.0239, 0.13], [0.0221, 0.0304, 0.13],
           [0.0114, 0.0352, 0.13], [0, 0.037, 0.13], [-0.0114, 0.0352, 0.13], [-0.0217, 0.0299, 0.13],
           [-0.0299, 0.0217, 0.13], [-0.0352, 0.0114, 0.13], [-0.037, 0, 0.13], [-0.0352, -0.0114, 0.13],
           [-0.0299, -0.0217, 0.13], [-0.0217, -0.0299, 0.13], [-0.0114, -0.0352, 0.13], [0, -0.037, 0.13],
           [0.0114, -0.0352, 0.13], [0.0221, -0.0304, 0.13], [0.0329, -0.0239, 0.13], [0.0443, -0.0144, 0.13]]
collision:
  - {name: body, cylinder: {radius: 0.039, length: 0.130}, position: [0, 0, 0.065]}
  - {name: spout, box: {size: [0.015, 0.030, 0.015]}, position: [0.0435, 0, 0.1225]}
  - {name: handle, box: {size: [0.020, 0.015, 0.090]}, position: [-0.052, 0, 0.075]}
inner:
  radius: 0.037
  height: 0.127
  mouth_opening: 0.074
