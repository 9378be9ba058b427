<?xml version="1.0"?>
<!-- KUKA LBR iiwa 14 R820 with a generic parallel-jaw gripper, for decant.
     Written from the published dimensions (base to joint 2 0.36 m, joint 2 to joint 4 0.42 m,
     joint 4 to joint 6 0.40 m, joint 6 to flange 0.126 m) and the datasheet axis ranges and
     speeds. Zero pose: the arm points straight up (flange at z = 1.306 m, tool frame at 1.411 m).
     Collision geometry is primitive only; a <collision> named "capsule" with a <cylinder>
     is a capsule (straight segment = cylinder length, hemispherical caps of the radius beyond
     each end). Inertials are rough estimates. -->
<robot name="iiwa14">
  <!-- base: mounting plate and base housing -->
  <link name="iiwa_link_0">
    <!-- no inertial: the root link is fixed to the world (KDL refuses a root inertia) -->
    <collision name="base">
      <origin xyz="0 0 0.075" rpy="0 0 0"/>
      <geometry><cylinder radius="0.1" length="0.15"/></geometry>
    </collision>
  </link>
  <joint name="iiwa_joint_1" type="revolute">
    <parent link="iiwa_link_0"/>
    <child link="iiwa_link_1"/>
    <origin xyz="0 0 0.1575" rpy="0 0 0"/>
    <axis xyz="0 0 1"/>
    <limit lower="-2.9671" upper="2.9671" effort="320" velocity="1.4835"/>
  </joint>
  <link name="iiwa_link_1">
    <inertial>
      <origin xyz="0 0 0.1425" rpy="0 0 0"/>
      <mass value="4"/>
      <inertia ixx="0.0274" ixy="0" ixz="0" iyy="0.0274" iyz="0" izz="0.0098"/>
    </inertial>
    <collision name="capsule">
      <origin xyz="0 0 0.1425" rpy="0 0 0"/>
      <geometry><cylinder radius="0.07" length="0.12"/></geometry>
    </collision>
  </link>
  <joint name="iiwa_joint_2" type="revolute">
    <parent link="iiwa_link_1"/>
    <child link="iiwa_link_2"/>
    <origin xyz="0 0 0.2025" rpy="0 0 0"/>
    <axis xyz="0 1 0"/>
    <limit lower="-2.0944" upper="2.0944" effort="320" velocity="1.4835"/>
  </joint>
  <link name="iiwa_link_2">
    <inertial>
      <origin xyz="0 0 0.09" rpy="0 0 0"/>
      <mass value="4"/>
      <inertia ixx="0.0349" ixy="0" ixz="0" iyy="0.0349" iyz="0" izz="0.0098"/>
    </inertial>
    <collision name="capsule">
      <origin xyz="0 0 0.09" rpy="0 0 0"/>
      <geometry><cylinder radius="0.07" length="0.16"/></geometry>
    </collision>
  </link>
  <joint name="iiwa_joint_3" type="revolute">
    <parent link="iiwa_link_2"/>
    <child link="iiwa_link_3"/>
    <origin xyz="0 0 0.21" rpy="0 0 0"/>
    <axis xyz="0 0 1"/>
    <limit lower="-2.9671" upper="2.9671" effort="176" velocity="1.7453"/>
  </joint>
  <link name="iiwa_link_3">
    <inertial>
      <origin xyz="0 0 0.085" rpy="0 0 0"/>
      <mass value="3"/>
      <inertia ixx="0.0379" ixy="0" ixz="0" iyy="0.0379" iyz="0" izz="0.00735"/>
    </inertial>
    <collision name="capsule">
      <origin xyz="0 0 0.085" rpy="0 0 0"/>
      <geometry><cylinder radius="0.07" length="0.23"/></geometry>
    </collision>
  </link>
  <joint name="iiwa_joint_4" type="revolute">
    <parent link="iiwa_link_3"/>
    <child link="iiwa_link_4"/>
    <origin xyz="0 0 0.21" rpy="0 0 0"/>
    <axis xyz="0 -1 0"/>
    <limit lower="-2.0944" upper="2.0944" effort="176" velocity="1.309"/>
  </joint>
  <link name="iiwa_link_4">
    <inertial>
      <origin xyz="0 0 0.065" rpy="0 0 0"/>
      <mass value="2.7"/>
      <inertia ixx="0.0218" ixy="0" ixz="0" iyy="0.0218" iyz="0" izz="0.0057"/>
    </inertial>
    <collision name="capsule">
      <origin xyz="0 0 0.065" rpy="0 0 0"/>
      <geometry><cylinder radius="0.065" length="0.16"/></geometry>
    </collision>
  </link>
  <joint name="iiwa_joint_5" type="revolute">
    <parent link="iiwa_link_4"/>
    <child link="iiwa_link_5"/>
    <origin xyz="0 0 0.2" rpy="0 0 0"/>
    <axis xyz="0 0 1"/>
    <limit lower="-2.9671" upper="2.9671" effort="110" velocity="2.2689"/>
  </joint>
  <link name="iiwa_link_5">
    <inertial>
      <origin xyz="0 0 0.025" rpy="0 0 0"/>
      <mass value="1.7"/>
      <inertia ixx="0.0104" ixy="0" ixz="0" iyy="0.0104" iyz="0" izz="0.00306"/>
    </inertial>
    <collision name="capsule">
      <origin xyz="0 0 0.025" rpy="0 0 0"/>
      <geometry><cylinder radius="0.06" length="0.13"/></geometry>
    </collision>
  </link>
  <joint name="iiwa_joint_6" type="revolute">
    <parent link="iiwa_link_5"/>
    <child link="iiwa_link_6"/>
    <origin xyz="0 0 0.2" rpy="0 0 0"/>
    <axis xyz="0 1 0"/>
    <limit lower="-2.0944" upper="2.0944" effort="40" velocity="2.3562"/>
  </joint>
  <link name="iiwa_link_6">
    <inertial>
      <origin xyz="0 0 -0.005" rpy="0 0 0"/>
      <mass value="1.8"/>
      <inertia ixx="0.005" ixy="0" ixz="0" iyy="0.005" iyz="0" izz="0.00324"/>
    </inertial>
    <collision name="capsule">
      <origin xyz="0 0 -0.005" rpy="0 0 0"/>
      <geometry><cylinder radius="0.06" length="0.03"/></geometry>
    </collision>
  </link>
  <joint name="iiwa_joint_7" type="revolute">
    <parent link="iiwa_link_6"/>
    <child link="iiwa_link_7"/>
    <origin xyz="0 0 0.081" rpy="0 0 0"/>
    <axis xyz="0 0 1"/>
    <limit lower="-3.0543" upper="3.0543" effort="40" velocity="2.3562"/>
  </joint>
  <link name="iiwa_link_7">
    <inertial>
      <origin xyz="0 0 -0.001" rpy="0 0 0"/>
      <mass value="0.3"/>
      <inertia ixx="0.000252" ixy="0" ixz="0" iyy="0.000252" iyz="0" izz="0.000184"/>
    </inertial>
    <collision name="capsule">
      <origin xyz="0 0 -0.001" rpy="0 0 0"/>
      <geometry><cylinder radius="0.035" length="0.01"/></geometry>
    </collision>
  </link>
  <!-- the media flange; the gripper body is bolted to it -->
  <joint name="iiwa_flange_joint" type="fixed">
    <parent link="iiwa_link_7"/>
    <child link="gripper_base"/>
    <origin xyz="0 0 0.045" rpy="0 0 0"/>
  </joint>
  <!-- gripper body; the fingers slide along its y axis -->
  <link name="gripper_base">
    <inertial>
      <origin xyz="0 0 0.03" rpy="0 0 0"/>
      <mass value="0.6"/>
      <inertia ixx="0.00146" ixy="0" ixz="0" iyy="0.0005" iyz="0" izz="0.0016"/>
    </inertial>
    <collision name="body">
      <origin xyz="0 0 0.03" rpy="0 0 0"/>
      <geometry><box size="0.08 0.16 0.06"/></geometry>
    </collision>
  </link>
  <!-- driving finger joint: displacement = 0.5 * opening (inner faces touch at 0) -->
  <joint name="finger_left_joint" type="prismatic">
    <parent link="gripper_base"/>
    <child link="finger_left"/>
    <origin xyz="0 0 0.06" rpy="0 0 0"/>
    <axis xyz="0 1 0"/>
    <limit lower="0" upper="0.05" effort="100" velocity="0.1"/>
  </joint>
  <link name="finger_left">
    <inertial>
      <origin xyz="0 0.005 0.03" rpy="0 0 0"/>
      <mass value="0.05"/>
      <inertia ixx="1.54e-05" ixy="0" ixz="0" iyy="1.67e-05" iyz="0" izz="2.08e-06"/>
    </inertial>
    <collision name="pad">
      <origin xyz="0 0.005 0.03" rpy="0 0 0"/>
      <geometry><box size="0.02 0.01 0.06"/></geometry>
    </collision>
  </link>
  <!-- follows the left finger, moving the other way -->
  <joint name="finger_right_joint" type="prismatic">
    <parent link="gripper_base"/>
    <child link="finger_right"/>
    <origin xyz="0 0 0.06" rpy="0 0 0"/>
    <axis xyz="0 -1 0"/>
    <limit lower="0" upper="0.05" effort="100" velocity="0.1"/>
    <mimic joint="finger_left_joint" multiplier="1" offset="0"/>
  </joint>
  <link name="finger_right">
    <inertial>
      <origin xyz="0 -0.005 0.03" rpy="0 0 0"/>
      <mass value="0.05"/>
      <inertia ixx="1.54e-05" ixy="0" ixz="0" iyy="1.67e-05" iyz="0" izz="2.08e-06"/>
    </inertial>
    <collision name="pad">
      <origin xyz="0 -0.005 0.03" rpy="0 0 0"/>
      <geometry><box size="0.02 0.01 0.06"/></geometry>
    </collision>
  </link>
  <!-- tool frame between the finger pads, 0.105 m beyond the flange; z = approach axis, y = opening direction -->
  <joint name="tool_frame_joint" type="fixed">
    <parent link="gripper_base"/>
    <child link="tool_frame"/>
    <origin xyz="0 0 0.105" rpy="0 0 0"/>
  </joint>
  <link name="tool_frame">
  </link>
</robot>
