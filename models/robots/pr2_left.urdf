<?xml version="1.0"?>
<!-- PR2 left arm with the torso lift fixed, for decant. Written from the PR2's published
     kinematics (shoulder 0.188 m left of the torso lift link, 0.1 m shoulder offset, 0.4 m upper
     arm, 0.321 m forearm, tool frame 0.18 m beyond the wrist roll joint) and joint ranges. The
     two-finger gripper is modelled as a parallel prismatic jaw. Approach axis: x of
     l_gripper_tool_frame (as on the PR2); the fingers open along its y axis. Collision geometry
     is primitive only; a <collision> named "capsule" with a <cylinder> is a capsule (straight
     segment = cylinder length, hemispherical caps beyond each end). Inertials are rough. -->
<robot name="pr2_left">
  <!-- torso body between and behind the shoulders (clear of the arm links) -->
  <link name="torso_lift_link">
    <!-- no inertial: the root link is fixed to the world (KDL refuses a root inertia) -->
    <collision name="torso">
      <origin xyz="-0.15 0 -0.25" rpy="0 0 0"/>
      <geometry><box size="0.3 0.26 0.6"/></geometry>
    </collision>
  </link>
  <joint name="l_shoulder_pan_joint" type="revolute">
    <parent link="torso_lift_link"/>
    <child link="l_shoulder_pan_link"/>
    <origin xyz="0 0.188 0" rpy="0 0 0"/>
    <axis xyz="0 0 1"/>
    <limit lower="-0.7146" upper="2.2854" effort="30" velocity="2.088"/>
  </joint>
  <!-- shoulder housing around the pan axis -->
  <link name="l_shoulder_pan_link">
    <inertial>
      <origin xyz="0 0 -0.05" rpy="0 0 0"/>
      <mass value="25"/>
      <inertia ixx="0.137" ixy="0" ixz="0" iyy="0.137" iyz="0" izz="0.0528"/>
    </inertial>
    <collision name="capsule">
      <origin xyz="0 0 -0.05" rpy="0 0 0"/>
      <geometry><cylinder radius="0.065" length="0.1"/></geometry>
    </collision>
  </link>
  <joint name="l_shoulder_lift_joint" type="revolute">
    <parent link="l_shoulder_pan_link"/>
    <child link="l_shoulder_lift_link"/>
    <origin xyz="0.1 0 0" rpy="0 0 0"/>
    <axis xyz="0 1 0"/>
    <limit lower="-0.5236" upper="1.3963" effort="30" velocity="2.082"/>
  </joint>
  <link name="l_shoulder_lift_link">
    <inertial>
      <origin xyz="0 0 0" rpy="0 0 0"/>
      <mass value="2.7"/>
      <inertia ixx="0.0053" ixy="0" ixz="0" iyy="0.0053" iyz="0" izz="0.0053"/>
    </inertial>
    <collision name="knuckle">
      <origin xyz="0 0 0" rpy="0 0 0"/>
      <geometry><sphere radius="0.07"/></geometry>
    </collision>
  </link>
  <joint name="l_upper_arm_roll_joint" type="revolute">
    <parent link="l_shoulder_lift_link"/>
    <child link="l_upper_arm_roll_link"/>
    <origin xyz="0 0 0" rpy="0 0 0"/>
    <axis xyz="1 0 0"/>
    <limit lower="-0.8" upper="3.9" effort="30" velocity="3.27"/>
  </joint>
  <!-- upper arm: capsule along x -->
  <link name="l_upper_arm_roll_link">
    <inertial>
      <origin xyz="0.19 0 0" rpy="0 0 0"/>
      <mass value="6"/>
      <inertia ixx="0.00907" ixy="0" ixz="0" iyy="0.0358" iyz="0" izz="0.0358"/>
    </inertial>
    <collision name="capsule">
      <origin xyz="0.19 0 0" rpy="0 1.5707963 0"/>
      <geometry><cylinder radius="0.055" length="0.14"/></geometry>
    </collision>
  </link>
  <joint name="l_elbow_flex_joint" type="revolute">
    <parent link="l_upper_arm_roll_link"/>
    <child link="l_elbow_flex_link"/>
    <origin xyz="0.4 0 0" rpy="0 0 0"/>
    <axis xyz="0 1 0"/>
    <limit lower="-2.3213" upper="0" effort="30" velocity="3.3"/>
  </joint>
  <link name="l_elbow_flex_link">
    <inertial>
      <origin xyz="0 0 0" rpy="0 0 0"/>
      <mass value="1.9"/>
      <inertia ixx="0.0027" ixy="0" ixz="0" iyy="0.0027" iyz="0" izz="0.0027"/>
    </inertial>
    <collision name="elbow">
      <origin xyz="0 0 0" rpy="0 0 0"/>
      <geometry><sphere radius="0.06"/></geometry>
    </collision>
  </link>
  <joint name="l_forearm_roll_joint" type="continuous">
    <parent link="l_elbow_flex_link"/>
    <child link="l_forearm_roll_link"/>
    <origin xyz="0 0 0" rpy="0 0 0"/>
    <axis xyz="1 0 0"/>
    <limit effort="30" velocity="3.6"/>
  </joint>
  <!-- forearm: capsule along x -->
  <link name="l_forearm_roll_link">
    <inertial>
      <origin xyz="0.16 0 0" rpy="0 0 0"/>
      <mass value="2.7"/>
      <inertia ixx="0.00273" ixy="0" ixz="0" iyy="0.0113" iyz="0" izz="0.0113"/>
    </inertial>
    <collision name="capsule">
      <origin xyz="0.16 0 0" rpy="0 1.5707963 0"/>
      <geometry><cylinder radius="0.045" length="0.12"/></geometry>
    </collision>
  </link>
  <joint name="l_wrist_flex_joint" type="revolute">
    <parent link="l_forearm_roll_link"/>
    <child link="l_wrist_flex_link"/>
    <origin xyz="0.321 0 0" rpy="0 0 0"/>
    <axis xyz="0 1 0"/>
    <limit lower="-2.18" upper="0" effort="10" velocity="3.078"/>
  </joint>
  <link name="l_wrist_flex_link">
    <inertial>
      <origin xyz="0 0 0" rpy="0 0 0"/>
      <mass value="0.6"/>
      <inertia ixx="0.0003" ixy="0" ixz="0" iyy="0.0003" iyz="0" izz="0.0003"/>
    </inertial>
    <collision name="wrist">
      <origin xyz="0 0 0" rpy="0 0 0"/>
      <geometry><sphere radius="0.04"/></geometry>
    </collision>
  </link>
  <joint name="l_wrist_roll_joint" type="continuous">
    <parent link="l_wrist_flex_link"/>
    <child link="l_wrist_roll_link"/>
    <origin xyz="0 0 0" rpy="0 0 0"/>
    <axis xyz="1 0 0"/>
    <limit effort="10" velocity="3.6"/>
  </joint>
  <link name="l_wrist_roll_link">
    <inertial>
      <origin xyz="0 0 0" rpy="0 0 0"/>
      <mass value="0.1"/>
      <inertia ixx="0.0001" ixy="0" ixz="0" iyy="0.0001" iyz="0" izz="0.0001"/>
    </inertial>
  </link>
  <joint name="l_gripper_palm_joint" type="fixed">
    <parent link="l_wrist_roll_link"/>
    <child link="l_gripper_palm_link"/>
    <origin xyz="0 0 0" rpy="0 0 0"/>
  </joint>
  <!-- palm; the fingers slide along its y axis -->
  <link name="l_gripper_palm_link">
    <inertial>
      <origin xyz="0.1 0 0" rpy="0 0 0"/>
      <mass value="0.6"/>
      <inertia ixx="0.000845" ixy="0" ixz="0" iyy="0.000305" iyz="0" izz="0.0009"/>
    </inertial>
    <collision name="palm">
      <origin xyz="0.1 0 0" rpy="0 0 0"/>
      <geometry><box size="0.06 0.12 0.05"/></geometry>
    </collision>
  </link>
  <!-- driving finger joint: displacement = 0.5 * opening (inner faces touch at 0) -->
  <joint name="l_gripper_l_finger_joint" type="prismatic">
    <parent link="l_gripper_palm_link"/>
    <child link="l_gripper_l_finger_link"/>
    <origin xyz="0.165 0 0" rpy="0 0 0"/>
    <axis xyz="0 1 0"/>
    <limit lower="0" upper="0.045" effort="100" velocity="0.2"/>
  </joint>
  <link name="l_gripper_l_finger_link">
    <inertial>
      <origin xyz="0 0.005 0" rpy="0 0 0"/>
      <mass value="0.1"/>
      <inertia ixx="4.17e-06" ixy="0" ixz="0" iyy="4.42e-05" iyz="0" izz="4.17e-05"/>
    </inertial>
    <collision name="pad">
      <origin xyz="0 0.005 0" rpy="0 0 0"/>
      <geometry><box size="0.07 0.01 0.02"/></geometry>
    </collision>
  </link>
  <!-- follows the l finger, moving the other way -->
  <joint name="l_gripper_r_finger_joint" type="prismatic">
    <parent link="l_gripper_palm_link"/>
    <child link="l_gripper_r_finger_link"/>
    <origin xyz="0.165 0 0" rpy="0 0 0"/>
    <axis xyz="0 -1 0"/>
    <limit lower="0" upper="0.045" effort="100" velocity="0.2"/>
    <mimic joint="l_gripper_l_finger_joint" multiplier="1" offset="0"/>
  </joint>
  <link name="l_gripper_r_finger_link">
    <inertial>
      <origin xyz="0 -0.005 0" rpy="0 0 0"/>
      <mass value="0.1"/>
      <inertia ixx="4.17e-06" ixy="0" ixz="0" iyy="4.42e-05" iyz="0" izz="4.17e-05"/>
    </inertial>
    <collision name="pad">
      <origin xyz="0 -0.005 0" rpy="0 0 0"/>
      <geometry><box size="0.07 0.01 0.02"/></geometry>
    </collision>
  </link>
  <!-- tool frame between the finger pads, 0.18 m beyond the wrist roll joint; x = approach axis, y = opening direction -->
  <joint name="l_gripper_tool_frame_joint" type="fixed">
    <parent link="l_gripper_palm_link"/>
    <child link="l_gripper_tool_frame"/>
    <origin xyz="0.18 0 0" rpy="0 0 0"/>
  </joint>
  <link name="l_gripper_tool_frame">
  </link>
</robot>
