# A storage jar wider than any shipped gripper opens: the benches must refuse it with the reason.
name: jar_wide
role: source
description: 2 l storage jar, 200 mm across
empty_mass: 0.6
graspable:
  p1: [0, 0, 0.03]
  p2: [0, 0, 0.15]
  width: 0.20
mouth:
  circle: {center: [0, 0, 0.18], radius: 0.08, segments: 16}
collision:
  - {name: body, cylinder: {radius: 0.10, length: 0.18}, position: [0, 0, 0.09]}
inner:
  radius: 0.095
  height: 0.17
  mouth_opening: 0.16
