# Universal Robots UR5e (no hand in its URDF) with a generated parallel-jaw gripper on tool0.
# The gripper's palm is bolted to tool0; the tool frame (tool_frame) lies 0.105 m beyond the
# flange, between the finger pads (fingertips at 0.12 m). Its z axis points out of the flange
# along the approach direction; the fingers open along its y axis, as on the iiwa14.
# Zero pose: the arm stretched out along -x of base_link, tool flange at (-0.817, -0.233, 0.063).
name: ur5e
urdf: ur5e.urdf
srdf: ur5e.srdf
base_link: base_link
gripper:
  parametric:
    flange: tool0
    stroke: 0.10
    finger_length: 0.06
    finger_width: 0.02
    finger_thickness: 0.01
    palm: [0.08, 0.16, 0.06]
    tool_offset: 0.105
  approach_axis: [0, 0, 1]
  opening_axis: [0, 1, 0]
