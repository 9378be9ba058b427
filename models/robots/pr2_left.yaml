# PR2 left arm, torso lift fixed (torso_lift_link is the base).
# Approach axis: x, as on the PR2. The tool frame l_gripper_tool_frame is 0.18 m beyond the
# wrist roll joint along x, between the fingertips; the fingers open along its y axis.
# (The iiwa14's tool frame approaches along z instead.)
name: pr2_left
urdf: pr2_left.urdf
base_link: torso_lift_link
tip_link: l_gripper_tool_frame
gripper:
  joint: l_gripper_l_finger_joint
  opening: [0.0, 0.09]
  joint_per_opening: 0.5
  finger_links: [l_gripper_l_finger_link, l_gripper_r_finger_link]
  approach_axis: [1, 0, 0]
  opening_axis: [0, 1, 0]
# The PR2's arms are passively counterbalanced by springs: its motors (30 N m at the shoulder lift)
# do not carry the arm's own weight, and the physics simulator applies it outside their limits.
counterbalanced: true
allowed_pairs:
  - [l_gripper_l_finger_link, l_gripper_r_finger_link]
