# Franka Emika Panda (no hand in its URDF) with a generated parallel-jaw gripper on panda_link8.
# The palm takes its default size (see docs/model_formats.md): [0.04, 0.12, 0.08] m, so the
# tool frame (tool_frame, 0.125 m beyond the flange) sits in the middle of the 0.09 m finger
# pads, 0.045 m from the palm face: a 75 mm cup held there clears the palm. Its z axis points
# out of the flange along the approach direction; the fingers open along its y axis.
# Zero pose: the arm points straight up, the flange 0.926 m above panda_link0, facing down.
name: panda
urdf: panda.urdf
srdf: panda.srdf
base_link: panda_link0
tip_link: tool_frame
gripper:
  parametric:
    flange: panda_link8
    stroke: 0.10
    finger_length: 0.09
    finger_width: 0.02
    finger_thickness: 0.01
    tool_offset: 0.125
