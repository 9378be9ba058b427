# A receiver for the refusal test (the source is what is refused).
name: tray_deep
role: receiver
description: deep baking tray, 300 x 200 x 60 mm
empty_mass: 0.5
mouth:
  points: [[-0.15, -0.1, 0.06], [0.15, -0.1, 0.06], [0.15, 0.1, 0.06], [-0.15, 0.1, 0.06]]
collision:
  - {name: floor, box: {size: [0.30, 0.20, 0.005]}, position: [0, 0, 0.0025]}
inner:
  footprint: [[-0.145, -0.095], [0.145, -0.095], [0.145, 0.095], [-0.145, 0.095]]
  height: 0.055
  mouth_opening: 0.19
