<?xml version="1.0"?>
<!-- Universal Robots UR5e arm without a hand, for decant. Written from Universal Robots' published
     DH parameters (d1 = 0.1625, a2 = -0.425, a3 = -0.3922, d4 = 0.1333, d5 = 0.0997, d6 = 0.0996 m;
     alpha = pi/2, 0, 0, pi/2, -pi/2, 0), joint ranges of +-2 pi and the datasheet's joint speeds
     (180 deg/s) and link masses. Link frames are the DH frames, so the lateral shoulder and
     elbow offsets of the real arm are folded into d4; the collision geometry puts the upper arm
     tube 0.138 m to the side along the joint axes (as on the arm), the forearm in the DH plane.
     tool0 is the tool flange: z points out of it. Collision geometry is primitive only; a
     <collision> named "capsule" with a <cylinder> is a capsule (straight segment = cylinder
     length, hemispherical caps beyond each end). Inertials are solid-cylinder estimates. -->
<robot name="ur5e">
  <!-- base mount -->
  <link name="base_link">
    <!-- no inertial: the root link is fixed to the world (KDL refuses a root inertia) -->
    <collision name="base">
      <origin xyz="0 0 0.045" rpy="0 0 0"/>
      <geometry><cylinder radius="0.075" length="0.09"/></geometry>
    </collision>
  </link>
  <joint name="shoulder_pan_joint" type="revolute">
    <parent link="base_link"/>
    <child link="shoulder_link"/>
    <origin xyz="0 0 0" rpy="0 0 0"/>
    <axis xyz="0 0 1"/>
    <limit lower="-6.28318530718" upper="6.28318530718" effort="150" velocity="3.14159265359"/>
  </joint>
  <!-- shoulder housing around the pan axis and the shoulder-lift motor beside it -->
  <link name="shoulder_link">
    <inertial>
      <origin xyz="0 0 0.1" rpy="0 0 0"/>
      <mass value="3.761"/>
      <inertia ixx="0.01141" ixy="0" ixz="0" iyy="0.01141" iyz="0" izz="0.00677"/>
    </inertial>
    <collision name="capsule">
      <origin xyz="0 0 0.1" rpy="0 0 0"/>
      <geometry><cylinder radius="0.06" length="0.08"/></geometry>
    </collision>
    <collision name="lift_motor">
      <origin xyz="0 -0.07 0.1625" rpy="1.57079632679 0 0"/>
      <geometry><cylinder radius="0.06" length="0.14"/></geometry>
    </collision>
  </link>
  <joint name="shoulder_lift_joint" type="revolute">
    <parent link="shoulder_link"/>
    <child link="upper_arm_link"/>
    <origin xyz="0 0 0.1625" rpy="1.57079632679 0 0"/>
    <axis xyz="0 0 1"/>
    <limit lower="-6.28318530718" upper="6.28318530718" effort="150" velocity="3.14159265359"/>
  </joint>
  <!-- upper arm tube along -x to the elbow (0.425 m), 0.138 m along the joint axis as on the arm; elbow housing -->
  <link name="upper_arm_link">
    <inertial>
      <origin xyz="-0.2125 0 0.138" rpy="0 1.57079632679 0"/>
      <mass value="8.058"/>
      <inertia ixx="0.09474" ixy="0" ixz="0" iyy="0.09474" iyz="0" izz="0.01219"/>
    </inertial>
    <collision name="capsule">
      <origin xyz="-0.2125 0 0.138" rpy="0 1.57079632679 0"/>
      <geometry><cylinder radius="0.055" length="0.29"/></geometry>
    </collision>
    <collision name="elbow">
      <origin xyz="-0.425 0 0.07" rpy="0 0 0"/>
      <geometry><cylinder radius="0.05" length="0.14"/></geometry>
    </collision>
  </link>
  <joint name="elbow_joint" type="revolute">
    <parent link="upper_arm_link"/>
    <child link="forearm_link"/>
    <origin xyz="-0.425 0 0" rpy="0 0 0"/>
    <axis xyz="0 0 1"/>
    <limit lower="-6.28318530718" upper="6.28318530718" effort="150" velocity="3.14159265359"/>
  </joint>
  <!-- forearm tube along -x to wrist 1 (0.3922 m) -->
  <link name="forearm_link">
    <inertial>
      <origin xyz="-0.2 0 0" rpy="0 1.57079632679 0"/>
      <mass value="2.846"/>
      <inertia ixx="0.02886" ixy="0" ixz="0" iyy="0.02886" iyz="0" izz="0.002882"/>
    </inertial>
    <collision name="capsule">
      <origin xyz="-0.2 0 0" rpy="0 1.57079632679 0"/>
      <geometry><cylinder radius="0.045" length="0.28"/></geometry>
    </collision>
  </link>
  <joint name="wrist_1_joint" type="revolute">
    <parent link="forearm_link"/>
    <child link="wrist_1_link"/>
    <origin xyz="-0.3922 0 0" rpy="0 0 0"/>
    <axis xyz="0 0 1"/>
    <limit lower="-6.28318530718" upper="6.28318530718" effort="28" velocity="3.14159265359"/>
  </joint>
  <!-- wrist 1 housing along its axis, up to wrist 2 -->
  <link name="wrist_1_link">
    <inertial>
      <origin xyz="0 0 0.075" rpy="0 0 0"/>
      <mass value="1.37"/>
      <inertia ixx="0.001618" ixy="0" ixz="0" iyy="0.001618" iyz="0" izz="0.001387"/>
    </inertial>
    <collision name="housing">
      <origin xyz="0 0 0.075" rpy="0 0 0"/>
      <geometry><cylinder radius="0.045" length="0.09"/></geometry>
    </collision>
  </link>
  <joint name="wrist_2_joint" type="revolute">
    <parent link="wrist_1_link"/>
    <child link="wrist_2_link"/>
    <origin xyz="0 0 0.1333" rpy="1.57079632679 0 0"/>
    <axis xyz="0 0 1"/>
    <limit lower="-6.28318530718" upper="6.28318530718" effort="28" velocity="3.14159265359"/>
  </joint>
  <!-- wrist 2 housing along its axis, up to wrist 3 -->
  <link name="wrist_2_link">
    <inertial>
      <origin xyz="0 0 0.05" rpy="0 0 0"/>
      <mass value="1.3"/>
      <inertia ixx="0.001536" ixy="0" ixz="0" iyy="0.001536" iyz="0" izz="0.001316"/>
    </inertial>
    <collision name="housing">
      <origin xyz="0 0 0.05" rpy="0 0 0"/>
      <geometry><cylinder radius="0.045" length="0.09"/></geometry>
    </collision>
  </link>
  <joint name="wrist_3_joint" type="revolute">
    <parent link="wrist_2_link"/>
    <child link="wrist_3_link"/>
    <origin xyz="0 0 0.0997" rpy="-1.57079632679 0 0"/>
    <axis xyz="0 0 1"/>
    <limit lower="-6.28318530718" upper="6.28318530718" effort="28" velocity="3.14159265359"/>
  </joint>
  <!-- wrist 3 flange housing; tool0 is its face -->
  <link name="wrist_3_link">
    <inertial>
      <origin xyz="0 0 0.0746" rpy="0 0 0"/>
      <mass value="0.365"/>
      <inertia ixx="0.000222" ixy="0" ixz="0" iyy="0.000222" iyz="0" izz="0.000292"/>
    </inertial>
    <collision name="flange">
      <origin xyz="0 0 0.0746" rpy="0 0 0"/>
      <geometry><cylinder radius="0.04" length="0.05"/></geometry>
    </collision>
  </link>
  <!-- the tool flange face, d6 beyond wrist 3 -->
  <joint name="wrist_3_flange_joint" type="fixed">
    <parent link="wrist_3_link"/>
    <child link="tool0"/>
    <origin xyz="0 0 0.0996" rpy="0 0 0"/>
  </joint>
  <link name="tool0"/>
</robot>
